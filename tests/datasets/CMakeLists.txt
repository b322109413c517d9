# Tests of the datasets library (native format, synthetic generator) and of the `native` and
# `synthetic` source plugins, loaded through the real loader.
stereobench_add_test(datasets_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_util.cc
          ${CMAKE_CURRENT_SOURCE_DIR}/native_format_test.cc
          ${CMAKE_CURRENT_SOURCE_DIR}/synthetic_test.cc
          ${CMAKE_CURRENT_SOURCE_DIR}/source_plugins_test.cc
          ${CMAKE_CURRENT_SOURCE_DIR}/completeness_test.cc
          ${CMAKE_CURRENT_SOURCE_DIR}/road_bend_test.cc
  LIBS stereobench_datasets stereobench::core opencv_imgcodecs opencv_imgproc opencv_features2d opencv_video Threads::Threads)
target_compile_definitions(datasets_test PRIVATE
  STEREOBENCH_TEST_BUILD_DIR="${CMAKE_BINARY_DIR}")
# The completeness tests kill a real `stereobench dataset synth`.
add_dependencies(datasets_test sb_sources_native sb_sources_synthetic stereobench)

# What the source plugins share: rectification and the file sequence (datasets library), and
# core's YamlReader, through which they read their YAML files.
stereobench_add_test(datasets_source_toolbox_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/rectification_test.cc
          ${CMAKE_CURRENT_SOURCE_DIR}/file_sequence_test.cc
          ${CMAKE_CURRENT_SOURCE_DIR}/yaml_reader_test.cc
  LIBS stereobench_datasets stereobench::core opencv_calib3d opencv_imgproc)
