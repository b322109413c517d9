// `stereobench validate` end to end: the real binary, the real loader, and a test-only fusion
// plugin in its own folder.
#include "tests/common/run_command.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace {

using Result = ::stereobench::test::CommandResult;

Result Validate(const std::string& args) {
  return ::stereobench::test::RunCommand(std::string(STEREOBENCH_BINARY) + " validate " + args);
}

const std::string kPlugins = std::string(" --plugin-path ") + CONFIG_TEST_PLUGIN_DIR + " ";
const std::string kFixtures = std::string(CONFIG_FIXTURE_DIR) + "/";

TEST(ValidateCommandTest, ValidFileIsOk) {
  const Result r = Validate(kPlugins + kFixtures + "cli_ok.yaml");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(kFixtures + "cli_ok.yaml: ok (encoder-only)"), std::string::npos)
      << r.output;
}

TEST(ValidateCommandTest, AnyBadFileGivesExitCode2AndEveryDiagnostic) {
  const Result r = Validate(kPlugins + kFixtures + "cli_ok.yaml " + kFixtures + "cli_bad.yaml " +
                            kFixtures + "malformed.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("cli_ok.yaml: ok (encoder-only)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(kFixtures +
                          "cli_bad.yaml:2:45: fusion.gain: expected a number in [0, 1], got 2.5"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find(kFixtures + "malformed.yaml:3:12: malformed YAML"), std::string::npos)
      << r.output;
}

TEST(ValidateCommandTest, UnknownOptionAndNoFileGiveExitCode2) {
  Result r = Validate("--frobnicate " + kFixtures + "cli_ok.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown option '--frobnicate'"), std::string::npos) << r.output;
  r = Validate("");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("no pipeline file given"), std::string::npos) << r.output;
}

// Validates a pipeline written to a temporary file; returns the result and the seconds it took.
std::pair<Result, double> ValidateText(const std::string& name, const std::string& text) {
  const std::string path =
      ::testing::TempDir() + "/sb_validate_" + std::to_string(::getpid()) + "_" + name + ".yaml";
  std::ofstream(path) << text;
  const auto start = std::chrono::steady_clock::now();
  Result r = Validate(kPlugins + path);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::remove(path.c_str());
  return {r, seconds};
}

// A megabyte-long plugin name is refused as too long: no edit distance against every installed
// name (the "did you mean" hint: 84 s and 6 GB for 50 MB), and the name is not echoed back.
TEST(ValidateCommandTest, HugePluginNameIsRefusedFastWithAShortMessage) {
  const auto [small, small_s] =
      ValidateText("small", "name: n\nfusion: { plugin: config_test_fusoin }\n");
  EXPECT_EQ(small.exit_code, 2) << small.output;
  EXPECT_NE(small.output.find("did you mean 'config_test_fusion'?"), std::string::npos)
      << small.output;

  const std::string huge(1 << 20, 'q');
  const auto [r, seconds] = ValidateText("huge", "name: n\nfusion: { plugin: " + huge + " }\n");
  EXPECT_EQ(r.exit_code, 2) << r.output.substr(0, 1000);
  EXPECT_NE(r.output.find("fusion.plugin: expected the name of a fusion plugin (installed: "),
            std::string::npos)
      << r.output.substr(0, 1000);
  EXPECT_NE(r.output.find("got a name of 1048576 bytes, longer than 256"), std::string::npos)
      << r.output.substr(0, 1000);
  EXPECT_LT(r.output.size(), 2000u) << r.output.substr(0, 1000);
  // No suggestion is computed for it (the edit distance was the 84 s): no "did you mean". Its
  // time is not asserted here (a timed unit test fails on a loaded machine); 0.37 s against 1.12 s
  // for 1 MB when it was written.
  EXPECT_EQ(r.output.find("did you mean"), std::string::npos) << r.output.substr(0, 1000);
  (void)seconds;
  (void)small_s;

  // The same for a parameter name (YAML keys stop at 1024 characters) and a parameter value:
  // cut, with their size.
  const auto [key, key_s] = ValidateText(
      "key", "name: n\nfusion: { plugin: config_test_fusion, " + huge.substr(0, 1000) + ": 1 }\n");
  EXPECT_EQ(key.exit_code, 2);
  EXPECT_NE(key.output.find("expected a parameter, got a name of 1000 bytes, longer than 256"),
            std::string::npos)
      << key.output.substr(0, 1000);
  EXPECT_NE(key.output.find("... (1000 bytes)"), std::string::npos) << key.output.substr(0, 1000);
  EXPECT_LT(key.output.size(), 2000u) << key.output.substr(0, 1000);
  const auto [value, value_s] = ValidateText(
      "value", "name: n\nfusion: { plugin: config_test_fusion, gain: " + huge + " }\n");
  EXPECT_EQ(value.exit_code, 2);
  EXPECT_NE(value.output.find("fusion.gain: expected a number in [0, 1], got 'qqqq"),
            std::string::npos)
      << value.output.substr(0, 1000);
  EXPECT_NE(value.output.find("... (1048576 bytes)"), std::string::npos)
      << value.output.substr(0, 1000);
  EXPECT_LT(value.output.size(), 2000u) << value.output.substr(0, 1000);
}

// What a plugin's constructor refuses and its schema cannot say, `validate` reports at the key
// (the plugins' static Validate through StereobenchPluginInfo::validate), so that it no longer
// passes a pipeline that `run` then refuses. One case per kind of check, on the project's
// plugins (found next to the binary).
TEST(ValidateCommandTest, ReportsThePluginsOwnChecksAtTheirKeys) {
  struct Case {
    const char* name;
    const char* stage;     // the pipeline's line 3
    const char* expected;  // after "PATH:"
  };
  const Case cases[] = {
      {"even_window", "stereo: { plugin: block_matching, window_px: 10 }",
       "3:46: stereo.window_px: expected an odd integer, got 10"},
      {"bm_min_max", "stereo: { plugin: block_matching, min_disparity_px: 9, max_disparity_px: 8 }",
       "3:53: stereo.min_disparity_px: expected at most max_disparity_px = 8, got 9"},
      {"row_min_max",
       "stereo: { plugin: row_descriptor, min_disparity_px: 9, max_disparity_px: 8 }",
       "3:53: stereo.min_disparity_px: expected at most max_disparity_px = 8, got 9"},
  };
  for (const Case& c : cases) {
    const auto [r, seconds] =
        ValidateText(c.name, std::string("name: n\ndetector: { plugin: orb }\n") + c.stage +
                                 "\nfusion: { plugin: dead_reckoning }\n");
    (void)seconds;
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(std::string(".yaml:") + c.expected), std::string::npos)
        << c.name << ": " << r.output;
  }
  // A detector's check, and a fusion's (on an enum).
  auto [shi, shi_s] =
      ValidateText("shi_tomasi",
                   "name: n\ndetector: { plugin: shi_tomasi, window_px: 4, grid_cols: 3 }\n"
                   "fusion: { plugin: ekf, planar: false, state: pose_velocity }\n");
  (void)shi_s;
  EXPECT_EQ(shi.exit_code, 2) << shi.output;
  EXPECT_NE(shi.output.find(".yaml:2:44: detector.window_px: expected an odd integer, got 4"),
            std::string::npos)
      << shi.output;
  EXPECT_NE(shi.output.find(".yaml:2:58: detector.grid_cols: grid_cols and grid_rows must both "
                            "be 0 (no grid) or both > 0, got 3 x 0"),
            std::string::npos)
      << shi.output;
  EXPECT_NE(shi.output.find(".yaml:3:46: fusion.state: pose_velocity (x, y, theta, v, omega) is "
                            "the planar filter's"),
            std::string::npos)
      << shi.output;
  // The same stages with valid values pass: the checks refuse only what they should.
  auto [ok, ok_s] = ValidateText(
      "ok",
      "name: n\ndetector: { plugin: shi_tomasi, window_px: 5, grid_cols: 3, grid_rows: 2 }\n"
      "stereo: { plugin: block_matching, window_px: 11 }\n"
      "fusion: { plugin: ekf, planar: true, state: pose_velocity }\n");
  (void)ok_s;
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
}

}  // namespace
