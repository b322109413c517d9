# End-to-end runs of the `stereobench` program on synthetic sequences.
stereobench_add_test(e2e_test SOURCES run_test.cc LIBS stereobench::core yaml-cpp)
add_dependencies(e2e_test stereobench)
get_property(all_plugins GLOBAL PROPERTY STEREOBENCH_PLUGINS)
if(all_plugins)
  add_dependencies(e2e_test ${all_plugins})
endif()
# Plugins with faults, in a folder of their own (passed with --plugin-path).
stereobench_add_plugin(sb_test_nan_estimator NO_INSTALL OUTPUT_DIR ${CMAKE_BINARY_DIR}/tests/plugins/faulty
  SOURCES plugins/faulty_plugins.cc DEFINES SB_FAULTY_ESTIMATOR)
stereobench_add_plugin(sb_test_nan_fusion NO_INSTALL OUTPUT_DIR ${CMAKE_BINARY_DIR}/tests/plugins/faulty
  SOURCES plugins/faulty_plugins.cc)
stereobench_add_plugin(sb_test_faulty_detector NO_INSTALL OUTPUT_DIR ${CMAKE_BINARY_DIR}/tests/plugins/faulty
  SOURCES plugins/faulty_plugins.cc DEFINES SB_FAULTY_DETECTOR)
add_dependencies(e2e_test sb_test_nan_estimator sb_test_nan_fusion sb_test_faulty_detector)
target_compile_definitions(e2e_test PRIVATE
  SB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SB_BINARY_DIR="${CMAKE_BINARY_DIR}")
# Trajectory conventions, 6-DoF estimates and pipeline needs on the real data.
stereobench_add_test(e2e_conventions_test SOURCES conventions_test.cc LIBS stereobench::core yaml-cpp)
add_dependencies(e2e_conventions_test stereobench)
if(all_plugins)
  add_dependencies(e2e_conventions_test ${all_plugins})
endif()
target_compile_definitions(e2e_conventions_test PRIVATE
  SB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SB_BINARY_DIR="${CMAKE_BINARY_DIR}")
# What run, live and export write and where (issue #21): inputs and users' files kept, reruns that
# never mix two runs, failed writes (the map included) that fail the run, the manifest last.
stereobench_add_test(e2e_output_safety_test SOURCES output_safety_test.cc LIBS stereobench::core
  yaml-cpp)
add_dependencies(e2e_output_safety_test stereobench)
if(all_plugins)
  add_dependencies(e2e_output_safety_test ${all_plugins})
endif()
if(TARGET stereobench-viewer)
  add_dependencies(e2e_output_safety_test stereobench-viewer)
endif()
target_compile_definitions(e2e_output_safety_test PRIVATE
  SB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SB_BINARY_DIR="${CMAKE_BINARY_DIR}")
# The vision-only stereo-vo pipeline and its fused variant on the KITTI 06 clip (issue #16).
stereobench_add_test(e2e_stereo_vo_test SOURCES stereo_vo_test.cc LIBS stereobench::core yaml-cpp)
add_dependencies(e2e_stereo_vo_test stereobench)
if(all_plugins)
  add_dependencies(e2e_stereo_vo_test ${all_plugins})
endif()
target_compile_definitions(e2e_stereo_vo_test PRIVATE
  SB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SB_BINARY_DIR="${CMAKE_BINARY_DIR}")
