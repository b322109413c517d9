// `stereobench validate` end to end: the real binary, the real loader, and a test-only fusion
// plugin in its own folder.
#include "tests/common/run_command.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <sys/wait.h>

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

}  // namespace
