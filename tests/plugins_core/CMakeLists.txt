# Tests of the first slice's plugins, loaded through the real plugin loader.
stereobench_add_test(plugins_core
  SOURCES detector_test.cc stereo_test.cc tracker_test.cc estimator_test.cc fusion_test.cc registry_test.cc
  LIBS stereobench::core opencv_imgproc)
target_compile_definitions(plugins_core PRIVATE
  STEREOBENCH_DEFAULT_BUILD_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(plugins_core sb_detector_shi_tomasi sb_stereo_block_matching
  sb_tracker_lk_pyramid sb_estimator_rigid_3d3d sb_estimator_mean_shift
  sb_fusion_dead_reckoning sb_fusion_ekf)
