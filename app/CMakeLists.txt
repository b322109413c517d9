# The programs: `stereobench` (one cmd_*.cc per command, main.cc dispatches) and
# `stereobench-viewer` (viewer/main.cc). This is the top layer: it may use core, datasets, reports
# and viewer; no library includes anything from here (tests/layers checks it).
#
# Command lines are parsed with CLI11 (header-only, Debian libcli11-dev).
find_package(CLI11 CONFIG REQUIRED)

# The git revision is stamped at build time into one small generated file.
add_custom_target(stereobench_git_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/git_revision.h
          -P ${PROJECT_SOURCE_DIR}/cmake/GitRevision.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/git_revision.h)

# CLI11 is compiled once, in cli.cc (its header costs seconds per file); both programs use it.
add_library(stereobench_cli OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/cli.cc)
stereobench_target_defaults(stereobench_cli)
target_link_libraries(stereobench_cli PRIVATE CLI11::CLI11)

# The main program never links VTK or PCL: render, view and export run stereobench-viewer as a
# child process (cmd_viewer.cc), so that a crash in VTK cannot take a run or a compare down.
file(GLOB STEREOBENCH_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cc)
add_executable(stereobench ${CMAKE_CURRENT_SOURCE_DIR}/main.cc ${STEREOBENCH_APP_SOURCES}
  $<TARGET_OBJECTS:stereobench_cli>)
add_dependencies(stereobench stereobench_git_revision)
# The generated header is not a real output of the custom target, so list it explicitly.
set_source_files_properties(${CMAKE_BINARY_DIR}/generated/git_revision.h PROPERTIES GENERATED TRUE)
stereobench_target_defaults(stereobench)
# Each command file keeps its usage text as kUsage in an unnamed namespace: they cannot share a
# unity source (CMAKE_UNITY_BUILD=ON, .ci/sanitize.sh), and they are small.
set_target_properties(stereobench PROPERTIES UNITY_BUILD OFF)
target_include_directories(stereobench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(stereobench PRIVATE stereobench_core stereobench_datasets stereobench_reports
  yaml-cpp nlohmann_json::nlohmann_json opencv_imgcodecs Threads::Threads)
target_compile_definitions(stereobench PRIVATE STEREOBENCH_VERSION="${PROJECT_VERSION}")
install(TARGETS stereobench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The viewer's program, next to stereobench in bin/ (cmd_viewer.cc finds it there).
if(TARGET stereobench_viewer)
  add_executable(stereobench-viewer ${CMAKE_CURRENT_SOURCE_DIR}/viewer/main.cc
    $<TARGET_OBJECTS:stereobench_cli>)
  stereobench_target_defaults(stereobench-viewer)
  target_include_directories(stereobench-viewer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(stereobench-viewer PRIVATE stereobench_viewer)
  set_target_properties(stereobench-viewer PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  install(TARGETS stereobench-viewer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
