# Pipeline YAML loading, dataset specs and `stereobench validate`.
stereobench_add_test(core_config_test
  SOURCES pipeline_config_test.cc dataset_spec_test.cc validate_command_test.cc
          run_program_test.cc
  LIBS stereobench::core yaml-cpp)
target_include_directories(core_config_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# A fusion plugin for the validate command's tests, kept out of the installed plugin folder.
set(config_test_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/plugins)
stereobench_add_plugin(sb_test_config_fusion SOURCES config_test_fusion.cc NO_INSTALL
  OUTPUT_DIR ${config_test_plugin_dir})
# The exit-code tests run real sources (kitti, synthetic) through `stereobench run`.
add_dependencies(core_config_test stereobench sb_test_config_fusion sb_source_kitti
  sb_sources_synthetic)
target_compile_definitions(core_config_test PRIVATE
  CONFIG_FIXTURE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  CONFIG_TEST_PLUGIN_DIR="${config_test_plugin_dir}"
  STEREOBENCH_BINARY="$<TARGET_FILE:stereobench>")
