# Tests of the `live` source without hardware: the packet parsers, a pseudo-terminal and UDP on
# loopback for the encoders, image sequences and an MJPG video for the camera, and end-to-end
# recordings (clean end, SIGINT, SIGKILL) replayed through `stereobench run`.
find_package(Threads REQUIRED)
set(live_test_defs
  STEREOBENCH_TEST_BUILD_DIR="${CMAKE_BINARY_DIR}"
  STEREOBENCH_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The plugin's helpers (packet parsers, capture thread, encoder reader) compiled into the tests:
# they are internal to the plugin, which exports only its entry point.
set(live_plugin_dir ${PROJECT_SOURCE_DIR}/plugins/sources/live)
stereobench_add_test(live_protocol_test
  SOURCES odometry_protocol_test.cc ${live_plugin_dir}/odometry_protocol.cc
  LIBS stereobench::core)

stereobench_add_test(live_io_test
  SOURCES live_io_test.cc ${live_plugin_dir}/camera_capture.cc ${live_plugin_dir}/odometry_reader.cc
          ${live_plugin_dir}/odometry_protocol.cc
  LIBS stereobench::core stereobench::datasets opencv_videoio opencv_imgcodecs opencv_imgproc
       Threads::Threads util)

# The plugin through the real loader.
stereobench_add_test(live_source_test SOURCES live_source_test.cc ${live_plugin_dir}/odometry_protocol.cc
  LIBS stereobench::core stereobench::datasets opencv_imgcodecs Threads::Threads util)
add_dependencies(live_source_test sb_source_live)

# `stereobench live` and `stereobench run` as processes (clean end, SIGINT, SIGKILL).
stereobench_add_test(live_e2e_test SOURCES live_e2e_test.cc ${live_plugin_dir}/odometry_protocol.cc
  LIBS stereobench::core stereobench::datasets Threads::Threads util)
add_dependencies(live_e2e_test stereobench sb_source_live)
get_property(all_plugins GLOBAL PROPERTY STEREOBENCH_PLUGINS)
if(all_plugins)
  add_dependencies(live_e2e_test ${all_plugins})
endif()

foreach(t live_io_test live_source_test live_e2e_test)
  target_compile_definitions(${t} PRIVATE ${live_test_defs})
endforeach()
foreach(t live_protocol_test live_io_test live_source_test live_e2e_test)
  target_include_directories(${t} PRIVATE ${live_plugin_dir})
endforeach()
