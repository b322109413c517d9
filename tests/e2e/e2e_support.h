// For the end-to-end tests: running the real `stereobench` program in the source tree, fresh
// output folders under the build tree, and the real data in ../shared/data. SB_SOURCE_DIR and
// SB_BINARY_DIR come from tests/e2e/CMakeLists.txt.
#ifndef STEREOBENCH_TESTS_E2E_E2E_SUPPORT_H_
#define STEREOBENCH_TESTS_E2E_E2E_SUPPORT_H_

#include "tests/common/run_command.h"

#include <cstdlib>
#include <filesystem>
#include <string>

namespace stereobench {
namespace e2e {

using Result = ::stereobench::test::CommandResult;

// Runs the shell command `script` in the source tree with the synthetic cache inside the build
// tree; returns its exit code and its combined output.
inline Result Shell(const std::string& script) {
  return ::stereobench::test::RunCommand(
      "cd " SB_SOURCE_DIR " && export STEREOBENCH_CACHE_DIR=" SB_BINARY_DIR "/cache && " + script);
}

// Runs `stereobench ARGS` (see Shell).
inline Result Stereobench(const std::string& args) {
  return Shell(SB_BINARY_DIR "/bin/stereobench " + args);
}

// A fresh, missing folder SB_BINARY_DIR/tests/e2e_out/NAME.
inline std::string FreshOutDir(const std::string& name) {
  const std::string dir = std::string(SB_BINARY_DIR) + "/tests/e2e_out/" + name;
  std::filesystem::remove_all(dir);
  return dir;
}

// The real-data folder: STEREOBENCH_DATA, else shared/data beside the repository.
inline std::string DataDir() {
  const char* env = std::getenv("STEREOBENCH_DATA");
  return env != nullptr ? env : std::string(SB_SOURCE_DIR) + "/../shared/data";
}

// STEREOBENCH_REQUIRE_DATA=1: a test whose real data is missing fails instead of skipping.
inline bool RequireData() {
  const char* require = std::getenv("STEREOBENCH_REQUIRE_DATA");
  return require != nullptr && std::string(require) == "1";
}

}  // namespace e2e
}  // namespace stereobench

#endif  // STEREOBENCH_TESTS_E2E_E2E_SUPPORT_H_
