# The installed CMake package: find_package(stereobench) gives stereobench::core and
# stereobench_add_plugin() to plugins built outside the tree (tests/install/example_plugin,
# checked by .ci/install-check.sh). The targets are exported by core/CMakeLists.txt
# (install(TARGETS ... EXPORT stereobench-targets)).
include(CMakePackageConfigHelpers)
set(STEREOBENCH_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/stereobench)
set(STEREOBENCH_PLUGIN_INSTALL_SUBDIR ${CMAKE_INSTALL_LIBDIR}/stereobench/plugins)
install(EXPORT stereobench-targets NAMESPACE stereobench::
  DESTINATION ${STEREOBENCH_CMAKE_INSTALL_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/stereobench-config.cmake.in
  ${CMAKE_BINARY_DIR}/cmake/stereobench-config.cmake
  INSTALL_DESTINATION ${STEREOBENCH_CMAKE_INSTALL_DIR}
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_BINDIR STEREOBENCH_PLUGIN_INSTALL_SUBDIR)
# 0.x: a new minor version may change the plugin API (the loader checks the ABI anyway).
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/stereobench-config-version.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/stereobench-config.cmake
  ${CMAKE_BINARY_DIR}/cmake/stereobench-config-version.cmake
  ${CMAKE_CURRENT_LIST_DIR}/StereobenchPlugin.cmake
  DESTINATION ${STEREOBENCH_CMAKE_INSTALL_DIR})
