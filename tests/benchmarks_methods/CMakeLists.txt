# Google Benchmark programs for the method plugins: per-frame cost of each plugin at 640x480 and
# 1241x376 on synthetic textured images. Built, not registered with ctest (timings are not tests).
if(NOT STEREOBENCH_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)
add_executable(methods_benchmark methods_benchmark.cc)
stereobench_target_defaults(methods_benchmark)
target_include_directories(methods_benchmark PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../plugins_methods)
target_link_libraries(methods_benchmark PRIVATE stereobench::core opencv_imgproc
  benchmark::benchmark)
target_compile_definitions(methods_benchmark PRIVATE SB_METHODS_TEST_BUILD_DIR="${CMAKE_BINARY_DIR}")
set_target_properties(methods_benchmark PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/benchmarks)
add_dependencies(methods_benchmark sb_detector_orb sb_detector_fast sb_detector_akaze
  sb_detector_sift sb_detector_brisk sb_stereo_row_descriptor sb_stereo_epipolar_predicted
  sb_tracker_descriptor sb_estimator_pnp_ransac)
if(TARGET sb_estimator_icp_map)
  add_dependencies(methods_benchmark sb_estimator_icp_map)
  target_compile_definitions(methods_benchmark PRIVATE SB_METHODS_HAVE_ICP_MAP=1)
endif()
