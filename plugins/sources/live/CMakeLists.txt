# `live` source: stereo camera through cv::VideoCapture (devices, files, image sequences, streams)
# and wheel encoders over a serial port or UDP, with optional recording in the native format.
find_package(Threads REQUIRED)
stereobench_add_plugin(sb_source_live
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/live_source.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/camera_capture.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/odometry_reader.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/odometry_protocol.cc
  LIBS stereobench_datasets opencv_videoio opencv_imgproc Threads::Threads)
