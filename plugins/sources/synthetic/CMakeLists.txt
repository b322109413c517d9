# `synthetic` source: renders a scenario of the synthetic generator into the cache on first use,
# then replays it like `native`.
stereobench_add_plugin(sb_sources_synthetic SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/synthetic_source.cc
  LIBS stereobench_datasets)
