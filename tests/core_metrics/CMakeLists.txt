# Metrics (ATE, RPE, KITTI drift, paper axis table), trajectory I/O, the `stereobench eval`
# command, and the host's KeySet.
stereobench_add_test(core_metrics_test
  SOURCES metrics_test.cc trajectory_io_test.cc eval_command_test.cc key_set_test.cc
          kinematics_test.cc
  LIBS stereobench::core)
target_compile_definitions(core_metrics_test PRIVATE
  STEREOBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  STEREOBENCH_DEFAULT_BUILD_DIR="${CMAKE_BINARY_DIR}")
# The eval tests run the real command.
add_dependencies(core_metrics_test stereobench)
