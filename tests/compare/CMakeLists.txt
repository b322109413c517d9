# `stereobench compare`: experiment YAML, the crash-isolated run scheduler and the report.
set(compare_test_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/plugins)
# A fusion plugin that crashes or hangs on request, kept out of the installed plugin folder.
stereobench_add_plugin(sb_test_compare_fusion SOURCES compare_test_fusion.cc NO_INSTALL
  OUTPUT_DIR ${compare_test_plugin_dir})
# Allocates N MB: runs out of a child's RLIMIT_AS on purpose.
add_executable(compare_alloc_helper alloc_helper.cc)
stereobench_target_defaults(compare_alloc_helper)
set_target_properties(compare_alloc_helper PROPERTIES RUNTIME_OUTPUT_DIRECTORY
  ${CMAKE_BINARY_DIR}/tests/bin)

stereobench_add_test(compare_test
  SOURCES experiment_config_test.cc scheduler_test.cc compare_command_test.cc
          report_outputs_test.cc
  LIBS stereobench::core stereobench::reports nlohmann_json::nlohmann_json opencv_imgcodecs)
add_dependencies(compare_test stereobench sb_test_compare_fusion compare_alloc_helper)
get_property(all_plugins GLOBAL PROPERTY STEREOBENCH_PLUGINS)
if(all_plugins)
  add_dependencies(compare_test ${all_plugins})
endif()
target_compile_definitions(compare_test PRIVATE
  SB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SB_BINARY_DIR="${CMAKE_BINARY_DIR}"
  COMPARE_FIXTURE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  COMPARE_TEST_PLUGIN_DIR="${compare_test_plugin_dir}"
  COMPARE_ALLOC_HELPER="$<TARGET_FILE:compare_alloc_helper>"
  STEREOBENCH_BINARY="$<TARGET_FILE:stereobench>")

# `compare --executor slurm`: unit tests, and end to end on the one-node cluster of
# .ci/slurm-cluster.sh (skipped without one, failed when STEREOBENCH_REQUIRE_SLURM=1).
# Serial: the cluster's tasks take CPUs that ctest -j does not count, and the other tests' time
# limits (the crash runs' 6 s) were missed on the loaded 2-core machine beside them.
stereobench_add_test(slurm_test
  SOURCES slurm_executor_test.cc
  LIBS stereobench::core
  TEST_PROPERTIES RUN_SERIAL TRUE)
add_dependencies(slurm_test stereobench sb_test_compare_fusion)
if(all_plugins)
  add_dependencies(slurm_test ${all_plugins})
endif()
target_compile_definitions(slurm_test PRIVATE
  SB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SB_BINARY_DIR="${CMAKE_BINARY_DIR}"
  COMPARE_TEST_PLUGIN_DIR="${compare_test_plugin_dir}"
  STEREOBENCH_BINARY="$<TARGET_FILE:stereobench>")
