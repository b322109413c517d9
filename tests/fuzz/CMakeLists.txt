# libFuzzer targets for every parser of outside input (see .ci/fuzz.sh, which builds and runs
# them). Built only with -DSTEREOBENCH_FUZZ=ON and clang, in a build dir of their own:
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DSTEREOBENCH_FUZZ=ON \
#     -DSTEREOBENCH_BUILD_VIEWER=OFF -DSTEREOBENCH_BUILD_BENCHMARKS=OFF
#   cmake --build build-fuzz --target stereobench_fuzz
# The project's libraries then carry -fsanitize=address,undefined,fuzzer-no-link (see
# stereobench_target_defaults); the targets link -fsanitize=fuzzer. Each lands in
# BUILD/tests/fuzz/<name> and has its seed corpus in tests/fuzz/corpus/<name>/.
option(STEREOBENCH_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(NOT STEREOBENCH_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "STEREOBENCH_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

add_custom_target(stereobench_fuzz)

# stereobench_add_fuzzer(NAME SOURCES a.cc ... [LIBS libs])
function(stereobench_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  stereobench_target_defaults(${name})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                             ${CMAKE_CURRENT_SOURCE_DIR}/../core_config
                                             ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE stereobench::core ${ARG_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  add_dependencies(stereobench_fuzz ${name})
endfunction()

stereobench_add_fuzzer(pipeline_fuzz SOURCES pipeline_fuzz.cc)
stereobench_add_fuzzer(experiment_fuzz SOURCES experiment_fuzz.cc)
stereobench_add_fuzzer(dataset_spec_fuzz SOURCES dataset_spec_fuzz.cc)
stereobench_add_fuzzer(trajectory_fuzz SOURCES trajectory_fuzz.cc)
stereobench_add_fuzzer(text_table_fuzz SOURCES text_table_fuzz.cc)
stereobench_add_fuzzer(native_yaml_fuzz SOURCES native_yaml_fuzz.cc LIBS stereobench::datasets)
stereobench_add_fuzzer(native_reader_fuzz SOURCES native_reader_fuzz.cc
  LIBS stereobench::datasets opencv_imgcodecs)
stereobench_add_fuzzer(odometry_protocol_fuzz SOURCES odometry_protocol_fuzz.cc
  ${PROJECT_SOURCE_DIR}/plugins/sources/live/odometry_protocol.cc)
target_include_directories(odometry_protocol_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/plugins/sources/live)
# The source plugins' readers live in the plugins: their .cc is compiled into the target (its
# registration entry point included), with the plugin's own libraries.
stereobench_add_fuzzer(kitti_source_fuzz
  SOURCES kitti_source_fuzz.cc ${PROJECT_SOURCE_DIR}/plugins/sources/kitti/kitti_source.cc
  LIBS stereobench::datasets opencv_imgcodecs Threads::Threads)
stereobench_add_fuzzer(euroc_source_fuzz
  SOURCES euroc_source_fuzz.cc ${PROJECT_SOURCE_DIR}/plugins/sources/euroc/euroc_source.cc
  LIBS stereobench::datasets opencv_imgcodecs)
# ROS 1 bags (datasets/rosbag_*.cc): the container, its chunks and every message decoder.
stereobench_add_fuzzer(rosbag_reader_fuzz SOURCES rosbag_reader_fuzz.cc
  LIBS stereobench::datasets opencv_imgproc)
