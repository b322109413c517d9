# Tests of the source plugins (kitti, euroc) and of the simulated encoders, plus a load-rate
# benchmark. Real data comes from STEREOBENCH_DATA or ../shared/data beside the repository.
set(sources_test_defs
  STEREOBENCH_TEST_BUILD_DIR="${CMAKE_BINARY_DIR}"
  STEREOBENCH_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

stereobench_add_test(sources_kitti_test SOURCES kitti_source_test.cc
  LIBS stereobench::core opencv_imgcodecs)
stereobench_add_test(sources_euroc_test SOURCES euroc_source_test.cc
  LIBS stereobench::core stereobench::datasets opencv_imgcodecs opencv_calib3d)
stereobench_add_test(sources_encoders_test SOURCES simulated_encoders_test.cc
  LIBS stereobench::core stereobench::datasets)
# ROS bags written by python3-rosbag (and an own ROS 2 writer) from a synthetic run and the
# KITTI clip, read through the rosbag source: same trajectories as the originals.
stereobench_add_test(sources_rosbag_test SOURCES rosbag_source_test.cc
  LIBS stereobench::core stereobench::datasets opencv_imgproc)
add_dependencies(sources_rosbag_test sb_source_rosbag sb_sources_native sb_source_kitti stereobench)
# `dataset import` (synthetic, KITTI, EuRoC, a python3-rosbag bag) and `dataset export` (kitti,
# euroc, rosbag; the bag read by python3-rosbag): same trajectories as the originals.
stereobench_add_test(sources_dataset_convert_test SOURCES dataset_convert_test.cc
  LIBS stereobench::core stereobench::datasets opencv_imgcodecs)
add_dependencies(sources_dataset_convert_test stereobench sb_source_rosbag sb_sources_native
  sb_source_kitti sb_source_euroc sb_sources_synthetic)
foreach(t sources_kitti_test sources_euroc_test sources_encoders_test sources_rosbag_test
    sources_dataset_convert_test)
  target_compile_definitions(${t} PRIVATE ${sources_test_defs})
endforeach()
add_dependencies(sources_kitti_test sb_source_kitti)
add_dependencies(sources_euroc_test sb_source_euroc)

# Frames per second of Next() on the real sequences (no timing asserts in tests).
if(STEREOBENCH_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(sources_load_rate_benchmark source_load_rate_benchmark.cc)
    stereobench_target_defaults(sources_load_rate_benchmark)
    target_link_libraries(sources_load_rate_benchmark PRIVATE stereobench::core opencv_imgcodecs
      benchmark::benchmark)
    target_compile_definitions(sources_load_rate_benchmark PRIVATE ${sources_test_defs})
    add_dependencies(sources_load_rate_benchmark sb_source_kitti sb_source_euroc)
    set_target_properties(sources_load_rate_benchmark PROPERTIES
      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/benchmarks)
  endif()
endif()
