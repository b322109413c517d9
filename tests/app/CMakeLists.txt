# The command line of both programs, run as processes: --help, help CMD, --version, unknown and
# repeated options, --name=VALUE, and `dataset synth`.
stereobench_add_test(app_cli_test
  SOURCES cli_test.cc
  LIBS stereobench_datasets stereobench::core nlohmann_json::nlohmann_json)
add_dependencies(app_cli_test stereobench)
if(TARGET stereobench-viewer)
  add_dependencies(app_cli_test stereobench-viewer)
endif()
target_compile_definitions(app_cli_test PRIVATE
  STEREOBENCH_BINARY="$<TARGET_FILE:stereobench>"
  STEREOBENCH_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  STEREOBENCH_VERSION="${PROJECT_VERSION}")
