# The core library: the plugin API (include/stereobench/*.h, the only headers a plugin includes),
# the host side (include/stereobench/host/*.h: loader, pipelines, runner, metrics). It links
# neither PCL nor VTK. The `stereobench` program is built in app/.
file(GLOB STEREOBENCH_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(stereobench_core SHARED ${STEREOBENCH_CORE_SOURCES})
add_library(stereobench::core ALIAS stereobench_core)
stereobench_target_defaults(stereobench_core)
target_include_directories(stereobench_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Plugins see Eigen and OpenCV core through the API headers; yaml-cpp stays private.
target_link_libraries(stereobench_core
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS} Threads::Threads opencv_imgcodecs)
target_compile_definitions(stereobench_core PRIVATE
  STEREOBENCH_PLUGIN_INSTALL_DIR="${STEREOBENCH_PLUGIN_INSTALL_DIR}"
  STEREOBENCH_VERSION="${PROJECT_VERSION}")
set_target_properties(stereobench_core PROPERTIES OUTPUT_NAME stereobench_core
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

# The core library is exported as stereobench::core (cmake/StereobenchPackage.cmake).
set_target_properties(stereobench_core PROPERTIES EXPORT_NAME core)
install(TARGETS stereobench_core EXPORT stereobench-targets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/stereobench DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
