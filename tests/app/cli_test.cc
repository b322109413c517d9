// The command line of `stereobench` (and `stereobench-viewer`), run as processes: every command
// answers --help on stdout with exit 0, `help CMD` prints the same, --version, the top-level
// usage lists every command, unknown and repeated options are refused with exit 2, and
// --name=VALUE is --name VALUE.
#include "stereobench/datasets/native_format.h"
#include "tests/common/run_command.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
using Result = ::stereobench::test::CommandResult;

// Every command of the top-level usage.
const std::vector<std::string> kCommands = {"plugins", "validate", "run",   "bench",
                                            "eval",    "compare",  "live",  "dataset",
                                            "render",  "view",     "export"};

// stdout and stderr together.
Result Stereobench(const std::string& args) {
  return ::stereobench::test::RunCommand(std::string(STEREOBENCH_BINARY) + " " + args);
}

// stdout alone.
Result StereobenchStdout(const std::string& args) {
  return ::stereobench::test::RunCommand("(" + std::string(STEREOBENCH_BINARY) + " " + args +
                                         " 2>/dev/null)");
}

class TempFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = fs::temp_directory_path().string() + "/sb_app_cli_XXXXXX";
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    return path;
  }
  std::string dir_;
};

TEST(AppCli, EveryCommandAnswersHelpOnStdoutWithExit0) {
  for (const std::string& command : kCommands) {
    for (const char* flag : {"--help", "-h"}) {
      const Result r = StereobenchStdout(command + " " + flag);
      EXPECT_EQ(r.exit_code, 0) << command << " " << flag << ": " << r.output;
      EXPECT_EQ(r.output.rfind("usage: ", 0), 0u) << command << " " << flag << ": " << r.output;
    }
  }
  // The subcommand too, and --help after other words.
  const Result synth = StereobenchStdout("dataset synth --help");
  EXPECT_EQ(synth.exit_code, 0) << synth.output;
  EXPECT_NE(synth.output.find("usage: stereobench dataset synth"), std::string::npos)
      << synth.output;
  const Result late = StereobenchStdout("run p.yaml --dataset synthetic:straight --help");
  EXPECT_EQ(late.exit_code, 0) << late.output;
  EXPECT_NE(late.output.find("usage: stereobench run"), std::string::npos) << late.output;
}

TEST(AppCli, HelpCommandPrintsTheCommandsUsage) {
  for (const std::string& command : kCommands) {
    const Result help = StereobenchStdout("help " + command);
    const Result flag = StereobenchStdout(command + " --help");
    EXPECT_EQ(help.exit_code, 0) << command << ": " << help.output;
    EXPECT_EQ(help.output, flag.output) << command;
  }
  // A subcommand's usage.
  const Result synth = StereobenchStdout("help dataset synth");
  EXPECT_EQ(synth.exit_code, 0) << synth.output;
  EXPECT_EQ(synth.output, StereobenchStdout("dataset synth --help").output);
  EXPECT_NE(synth.output.find("usage: stereobench dataset synth"), std::string::npos);
  const Result unknown = Stereobench("help frobnicate");
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("unknown command 'frobnicate'"), std::string::npos)
      << unknown.output;
}

TEST(AppCli, TopLevelUsageListsEveryCommand) {
  for (const char* args : {"--help", "help", "-h"}) {
    const Result r = StereobenchStdout(args);
    EXPECT_EQ(r.exit_code, 0) << args << ": " << r.output;
    for (const std::string& command : kCommands) {
      EXPECT_NE(r.output.find("\n  " + command + " "), std::string::npos)
          << command << " missing from `stereobench " << args << "`:\n"
          << r.output;
    }
  }
  // Without a command: the usage on stderr, exit 2.
  const Result none = StereobenchStdout("");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_EQ(none.output, "");
  const Result unknown = Stereobench("frobnicate");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.output.find("stereobench: unknown command 'frobnicate'"), std::string::npos)
      << unknown.output;
  const Result option = Stereobench("--frobnicate");
  EXPECT_EQ(option.exit_code, 2);
  EXPECT_NE(option.output.find("unknown option '--frobnicate'"), std::string::npos)
      << option.output;
}

TEST(AppCli, VersionNamesVersionAndGitRevision) {
  const Result r = StereobenchStdout("--version");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(
      std::regex_match(r.output, std::regex("stereobench " STEREOBENCH_VERSION
                                            " \\(git ([0-9a-f]{12}(-dirty)?|unknown)\\)\n")))
      << r.output;
}

TEST(AppCli, UnknownOptionIsNamedWithExit2) {
  for (const std::string command :
       {"plugins", "validate", "run", "bench", "eval", "compare", "live"}) {
    const Result r = Stereobench(command + " --frobnicate 1");
    EXPECT_EQ(r.exit_code, 2) << command << ": " << r.output;
    EXPECT_NE(r.output.find("stereobench " + command + ": unknown option '--frobnicate'"),
              std::string::npos)
        << command << ": " << r.output;
  }
  // eval said "--frobnicate: missing value" when nothing followed.
  const Result eval = Stereobench("eval --gt a.tum --est b.tum --frobnicate");
  EXPECT_EQ(eval.exit_code, 2) << eval.output;
  EXPECT_NE(eval.output.find("stereobench eval: unknown option '--frobnicate'"), std::string::npos)
      << eval.output;
  const Result synth = Stereobench("dataset synth --scenario loop --out x --no_such_option 1");
  EXPECT_EQ(synth.exit_code, 2) << synth.output;
  EXPECT_NE(synth.output.find("unknown option '--no_such_option' (generator options: frames,"),
            std::string::npos)
      << synth.output;
  // A word where none is expected.
  const Result extra = Stereobench("run a.yaml b.yaml --dataset synthetic:straight --out x");
  EXPECT_EQ(extra.exit_code, 2) << extra.output;
  EXPECT_NE(extra.output.find("stereobench run: unexpected argument 'b.yaml'"), std::string::npos)
      << extra.output;
}

TEST(AppCli, MissingValueIsNamed) {
  const Result r = Stereobench("eval --est b.tum --gt");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("stereobench eval: --gt: expected a value"), std::string::npos)
      << r.output;
}

TEST(AppCli, RepeatedSingleValuedOptionIsRefused) {
  // eval took the last --est silently.
  const Result eval = Stereobench("eval --gt a.tum --est A --est B");
  EXPECT_EQ(eval.exit_code, 2) << eval.output;
  EXPECT_NE(eval.output.find("stereobench eval: --est: given 2 times; give it once"),
            std::string::npos)
      << eval.output;
  const Result run = Stereobench("run p.yaml --dataset synthetic:straight --out a --out=b");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("stereobench run: --out: given 2 times"), std::string::npos)
      << run.output;
  const Result synth = Stereobench("dataset synth --scenario loop --frames 3 --frames 4 --out x");
  EXPECT_EQ(synth.exit_code, 2) << synth.output;
  EXPECT_NE(synth.output.find("--frames: given 2 times"), std::string::npos) << synth.output;
}

TEST_F(TempFolder, PluginPathWithEqualsSignIsThePluginPath) {
  const std::string extra = dir_ + "/extra-plugins";
  fs::create_directories(extra);
  for (const std::string& flag : {"--plugin-path " + extra, "--plugin-path=" + extra}) {
    const Result r = StereobenchStdout("plugins --json " + flag);
    ASSERT_EQ(r.exit_code, 0) << flag << ": " << r.output;
    const nlohmann::json j = nlohmann::json::parse(r.output);
    ASSERT_FALSE(j["search_path"].empty()) << r.output;
    EXPECT_EQ(j["search_path"][0], extra) << flag << ": " << r.output;
    EXPECT_FALSE(j["plugins"].empty());
  }
  // Repeatable: both folders, in the order given.
  const Result two =
      StereobenchStdout("plugins --json --plugin-path=" + extra + " --plugin-path " + dir_);
  const nlohmann::json j = nlohmann::json::parse(two.output);
  EXPECT_EQ(j["search_path"][0], extra) << two.output;
  EXPECT_EQ(j["search_path"][1], dir_) << two.output;
}

TEST_F(TempFolder, ValuesWithEqualsSignInEveryForm) {
  const std::string poses =
      "0 0 0 0 0 0 0 1\n0.1 1 0 0 0 0 0 1\n0.2 2 0 0 0 0 0 1\n0.3 3 0 0 0 0 0 1\n";
  const std::string gt = Write("gt.tum", poses);
  const Result spaced = StereobenchStdout("eval --gt " + gt + " --est " + gt + " --json");
  const Result joined = StereobenchStdout("eval --gt=" + gt + " --est=" + gt + " --json");
  ASSERT_EQ(spaced.exit_code, 0) << spaced.output;
  EXPECT_EQ(joined.exit_code, 0) << joined.output;
  EXPECT_EQ(joined.output, spaced.output);
  // eval --json is JSON (nlohmann/json), with a path that needs escaping.
  const std::string odd = Write("q\"uote\\d.tum", poses);
  const Result quoted =
      StereobenchStdout("eval --gt '" + odd + "' --est '" + odd + "' --json --kitti-lengths 1");
  ASSERT_EQ(quoted.exit_code, 0) << quoted.output;
  const nlohmann::json j = nlohmann::json::parse(quoted.output);
  EXPECT_EQ(j["gt"]["path"], odd);
  EXPECT_EQ(j["kitti"]["lengths_m"], nlohmann::json::array({1}));
  EXPECT_LT(j["ate"]["translation_m"]["rmse"].get<double>(), 1e-9) << quoted.output;
}

TEST_F(TempFolder, DatasetSynthWritesASequence) {
  const std::string out = dir_ + "/seq";
  const Result r = Stereobench("dataset synth --scenario corridor --seed 4 --out " + out +
                               " --frames 3 --width=96 --height 64 --image_noise_sigma 0");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  stereobench::datasets::NativeReader reader(out);
  EXPECT_EQ(reader.frames().size(), 3u);
  EXPECT_EQ(reader.calibration().rectified.width, 96);
  EXPECT_EQ(reader.metadata().at("parameters.image_noise_sigma"), "0");
  EXPECT_EQ(reader.metadata().at("seed"), "4");
  // Errors: message and exit code 2.
  const Result maze = Stereobench("dataset synth --scenario maze --out " + dir_ + "/x");
  EXPECT_EQ(maze.exit_code, 2) << maze.output;
  EXPECT_NE(maze.output.find("unknown scenario 'maze'"), std::string::npos) << maze.output;
  EXPECT_EQ(Stereobench("dataset synth --scenario loop").exit_code, 2);  // no --out
  const Result again = Stereobench("dataset synth --scenario corridor --out " + out);
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.output.find("holds a sequence already"), std::string::npos) << again.output;
  EXPECT_FALSE(fs::exists(dir_ + "/x"));
  const Result sub = Stereobench("dataset frobnicate");
  EXPECT_EQ(sub.exit_code, 2);
  EXPECT_NE(
      sub.output.find("unknown subcommand 'frobnicate' (expected synth, info, import, export)"),
      std::string::npos)
      << sub.output;
}

TEST(AppCli, ViewerProgramAnswersHelp) {
  const std::string viewer = std::string(STEREOBENCH_BIN_DIR) + "/stereobench-viewer";
  if (!fs::exists(viewer)) GTEST_SKIP() << viewer << " not built (STEREOBENCH_BUILD_VIEWER=OFF)";
  for (const char* command : {"render", "view", "export"}) {
    const Result own =
        ::stereobench::test::RunCommand("(" + viewer + " " + command + " --help 2>/dev/null)");
    EXPECT_EQ(own.exit_code, 0) << command << ": " << own.output;
    // The same text as `stereobench COMMAND --help`, which answers without the viewer.
    EXPECT_EQ(own.output, StereobenchStdout(std::string(command) + " --help").output) << command;
  }
  const Result top = ::stereobench::test::RunCommand("(" + viewer + " --help 2>/dev/null)");
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.output.find("usage: stereobench-viewer"), std::string::npos) << top.output;
}

}  // namespace
