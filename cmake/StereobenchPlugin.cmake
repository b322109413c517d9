# stereobench_add_plugin(): builds a stereobench plugin. Used inside the stereobench tree
# (cmake/StereobenchHelpers.cmake includes this file) and by plugins built outside it: installed
# with stereobench, find_package(stereobench) includes it.
#
#   find_package(stereobench 0.1 REQUIRED)
#   stereobench_add_plugin(sb_detector_my_corners SOURCES my_corners.cc LIBS opencv_imgproc)
#
# stereobench_add_plugin(NAME SOURCES a.cc ... [LIBS libs] [DEFINES defs] [OUTPUT_DIR dir]
#                        [INSTALL_DIR dir] [NO_INSTALL] [ALLOW_UNDEFINED])
#
# NAME becomes a CMake MODULE library libNAME.so (the loader scans a folder for lib*.so) that
#  - links the core API, stereobench::core (its headers, Eigen and OpenCV core/imgproc), plus LIBS;
#  - is compiled as C++17 like the host (the standard is part of the build fingerprint the loader
#    compares, as are the compiler and its version: build with the host's compiler);
#  - hides every symbol but the entry point STEREOBENCH_REGISTER_PLUGIN exports;
#  - must resolve every symbol at link time (-Wl,--no-undefined; ALLOW_UNDEFINED lifts it), so that
#    a missing library is a link error, not a refusal at load time;
#  - lands in OUTPUT_DIR (default: STEREOBENCH_PLUGIN_BUILD_DIR when set, else CMake's default
#    folder), which `stereobench ... --plugin-path DIR` or STEREOBENCH_PLUGIN_PATH can name;
#  - installs into INSTALL_DIR, by default lib/stereobench/plugins under the install prefix: the
#    folder a stereobench installed in the same prefix finds by itself (outside the tree,
#    STEREOBENCH_PLUGIN_DIR names the folder of the stereobench that was found). NO_INSTALL: none.
# Never add -march=native: it changes Eigen's layout across the plugin boundary.
include_guard(GLOBAL)
include(GNUInstallDirs)

function(stereobench_add_plugin name)
  cmake_parse_arguments(ARG "NO_INSTALL;ALLOW_UNDEFINED" "OUTPUT_DIR;INSTALL_DIR"
    "SOURCES;LIBS;DEFINES" ${ARGN})
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR
      "stereobench_add_plugin(${name}): unknown arguments ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "stereobench_add_plugin(${name}): no SOURCES")
  endif()
  if(NOT TARGET stereobench::core)
    message(FATAL_ERROR "stereobench_add_plugin(${name}): no target stereobench::core: "
      "call find_package(stereobench) first")
  endif()
  if(DEFINED STEREOBENCH_CXX_COMPILER_ID AND NOT
     (CMAKE_CXX_COMPILER_ID STREQUAL STEREOBENCH_CXX_COMPILER_ID AND
      CMAKE_CXX_COMPILER_VERSION STREQUAL STEREOBENCH_CXX_COMPILER_VERSION))
    message(WARNING "stereobench_add_plugin(${name}): stereobench was built with "
      "${STEREOBENCH_CXX_COMPILER_ID} ${STEREOBENCH_CXX_COMPILER_VERSION}, this project uses "
      "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}: the loader will refuse the plugin "
      "(build fingerprint)")
  endif()
  add_library(${name} MODULE ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE stereobench::core ${ARG_LIBS})
  if(ARG_DEFINES)
    target_compile_definitions(${name} PRIVATE ${ARG_DEFINES})
  endif()
  if(NOT ARG_OUTPUT_DIR AND DEFINED STEREOBENCH_PLUGIN_BUILD_DIR)
    set(ARG_OUTPUT_DIR ${STEREOBENCH_PLUGIN_BUILD_DIR})
  endif()
  if(ARG_OUTPUT_DIR)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ARG_OUTPUT_DIR})
  endif()
  set_target_properties(${name} PROPERTIES
    PREFIX "lib"
    SUFFIX ".so"
    CXX_STANDARD 17
    CXX_STANDARD_REQUIRED ON
    CXX_EXTENSIONS OFF
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    # lib/stereobench/plugins/libNAME.so -> lib/, where the core library is.
    INSTALL_RPATH "$ORIGIN/../..")
  # STEREOBENCH_PLUGIN_ALLOW_UNDEFINED: set by the tree under clang's sanitizers, whose runtime is
  # linked into executables only.
  if(NOT ARG_ALLOW_UNDEFINED AND NOT STEREOBENCH_PLUGIN_ALLOW_UNDEFINED)
    target_link_options(${name} PRIVATE -Wl,--no-undefined)
  endif()
  # Inside the stereobench tree: its warnings, sanitizers and plugins/common/ headers.
  if(COMMAND stereobench_tree_plugin_defaults)
    stereobench_tree_plugin_defaults(${name})
  endif()
  if(NOT ARG_NO_INSTALL)
    if(NOT ARG_INSTALL_DIR)
      set(ARG_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/stereobench/plugins)
    endif()
    install(TARGETS ${name} LIBRARY DESTINATION ${ARG_INSTALL_DIR})
    set_property(GLOBAL APPEND PROPERTY STEREOBENCH_PLUGINS ${name})
  endif()
endfunction()
