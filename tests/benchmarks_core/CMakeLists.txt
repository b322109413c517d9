# Google Benchmark programs for the first slice's plugins (built, not registered with ctest):
#   build/benchmarks/bench_plugins_core [--benchmark_filter=BlockMatching]
if(NOT STEREOBENCH_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)
add_executable(bench_plugins_core plugins_core_bench.cc)
stereobench_target_defaults(bench_plugins_core)
target_include_directories(bench_plugins_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../plugins_core)
target_link_libraries(bench_plugins_core PRIVATE stereobench::core opencv_imgproc
  benchmark::benchmark)
set_target_properties(bench_plugins_core PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/benchmarks)
target_compile_definitions(bench_plugins_core PRIVATE
  STEREOBENCH_DEFAULT_BUILD_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(bench_plugins_core sb_detector_shi_tomasi sb_stereo_block_matching
  sb_tracker_lk_pyramid sb_estimator_rigid_3d3d sb_estimator_mean_shift
  sb_fusion_dead_reckoning sb_fusion_ekf)
