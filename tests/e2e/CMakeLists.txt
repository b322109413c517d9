# End-to-end runs of the `stereobench` program on synthetic sequences.
stereobench_add_test(e2e_test SOURCES run_test.cc LIBS stereobench::core yaml-cpp)
add_dependencies(e2e_test stereobench)
get_property(all_plugins GLOBAL PROPERTY STEREOBENCH_PLUGINS)
if(all_plugins)
  add_dependencies(e2e_test ${all_plugins})
endif()
target_compile_definitions(e2e_test PRIVATE
  SB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SB_BINARY_DIR="${CMAKE_BINARY_DIR}")
