# `rosbag` source: ROS 1 bags and ROS 2 sqlite3 bags (datasets/include/stereobench/datasets/rosbag.h,
# docs/rosbag.md).
stereobench_add_plugin(sb_source_rosbag SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/rosbag_source.cc
  LIBS stereobench_datasets)
