# KITTI odometry source; links the datasets library for the simulated encoders.
stereobench_add_plugin(sb_source_kitti SOURCES kitti_source.cc
  LIBS stereobench::datasets opencv_imgcodecs)
