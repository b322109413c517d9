# EuRoC MAV source: rectification (calib3d), sensor.yaml (yaml-cpp), simulated encoders (datasets).
stereobench_add_plugin(sb_source_euroc SOURCES euroc_source.cc
  LIBS stereobench::datasets opencv_imgcodecs opencv_imgproc opencv_calib3d yaml-cpp Threads::Threads)
