# `native` source: replays a sequence recorded in stereobench's native format (datasets/README.md).
stereobench_add_plugin(sb_sources_native SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/native_source.cc
  LIBS stereobench_datasets)
