find_package(Ceres REQUIRED)
stereobench_add_plugin(sb_estimator_sliding_window_ba SOURCES sliding_window_ba.cc
  LIBS Ceres::ceres)
