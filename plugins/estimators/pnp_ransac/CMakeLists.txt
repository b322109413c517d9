find_package(Ceres REQUIRED)
stereobench_add_plugin(sb_estimator_pnp_ransac SOURCES pnp_ransac_estimator.cc
  LIBS Ceres::ceres opencv_calib3d)
