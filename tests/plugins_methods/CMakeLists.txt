# Tests of the method plugins (detectors, stereo matchers, descriptor tracker, PnP and ICP
# estimators), each loaded through the real plugin loader.
set(methods_test_plugins sb_detector_orb sb_detector_fast sb_detector_akaze sb_detector_sift
  sb_detector_brisk sb_stereo_row_descriptor sb_stereo_epipolar_predicted sb_tracker_descriptor
  sb_estimator_pnp_ransac sb_stereo_block_matching sb_estimator_sliding_window_ba)
set(methods_test_sources detectors_test.cc stereo_test.cc paper_stereo_test.cc tracker_test.cc
  pnp_ransac_test.cc sliding_window_ba_test.cc)
if(TARGET sb_estimator_icp_map)
  list(APPEND methods_test_plugins sb_estimator_icp_map)
  list(APPEND methods_test_sources icp_map_test.cc)
endif()
stereobench_add_test(plugins_methods_test SOURCES ${methods_test_sources}
  LIBS stereobench::core stereobench::datasets opencv_imgproc)
add_dependencies(plugins_methods_test ${methods_test_plugins})
target_compile_definitions(plugins_methods_test PRIVATE
  SB_METHODS_TEST_BUILD_DIR="${CMAKE_BINARY_DIR}")
