# The synthetic sequence generator, the native recorded format (reader and writer), and what the
# source plugins share: rectification, the image-file sequence, the simulated encoders.
file(GLOB STEREOBENCH_DATASETS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(stereobench_datasets SHARED ${STEREOBENCH_DATASETS_SOURCES})
add_library(stereobench::datasets ALIAS stereobench_datasets)
# The bag writer has its own record codes and field builder beside the reader's (rosbag_ros1.cc):
# it stays out of unity builds (CMAKE_UNITY_BUILD=ON, .ci/sanitize.sh) rather than share names.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/rosbag_writer.cc PROPERTIES
  SKIP_UNITY_BUILD_INCLUSION ON)
stereobench_target_defaults(stereobench_datasets)
target_include_directories(stereobench_datasets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(stereobench_datasets PUBLIC stereobench::core
  PRIVATE yaml-cpp opencv_imgcodecs opencv_imgproc opencv_calib3d Threads::Threads)
# ROS bags (rosbag_*.cc): ROS 2's sqlite3 storage, ROS 1's bz2 and lz4 chunks.
find_package(SQLite3 REQUIRED)
find_package(BZip2 REQUIRED)
find_library(STEREOBENCH_LZ4_LIBRARY NAMES lz4 REQUIRED)
target_link_libraries(stereobench_datasets PRIVATE SQLite::SQLite3 BZip2::BZip2
  ${STEREOBENCH_LZ4_LIBRARY})
install(TARGETS stereobench_datasets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# Rendering speed of the generator (Google Benchmark): build/benchmarks/synthetic_benchmark.
if(STEREOBENCH_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(synthetic_benchmark ${CMAKE_CURRENT_SOURCE_DIR}/bench/synthetic_benchmark.cc)
    stereobench_target_defaults(synthetic_benchmark)
    target_link_libraries(synthetic_benchmark PRIVATE stereobench_datasets benchmark::benchmark)
    set_target_properties(synthetic_benchmark PROPERTIES
      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/benchmarks)
  endif()
endif()
