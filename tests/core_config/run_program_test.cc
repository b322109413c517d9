// `stereobench run` end to end with the test fusion plugin and real sources: its exit codes when a
// plugin reports an error (README: 2 bad pipeline, option or spec, 3 bad input data, 4 a plugin
// that cannot load or fails: an Error a source or a constructor throws keeps its code when it is
// kInput or kConfig, with the plugin named), and the manifest's text.
#include "tests/common/run_command.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using Result = ::stereobench::test::CommandResult;

class RunProgram : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = fs::temp_directory_path().string() + "/sb_run_program_XXXXXX";
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = fs::path(dir_) / name;
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
    return path.string();
  }

  // `stereobench run` of a pipeline with the test fusion plugin, its cache in the test's folder.
  Result Run(const std::string& fusion, const std::string& dataset) {
    const std::string pipeline =
        Write("p.yaml", "name: exit-codes\nfusion: { plugin: config_test_fusion" + fusion + " }\n");
    return ::stereobench::test::RunCommand("STEREOBENCH_CACHE_DIR='" + dir_ + "/cache' " +
                                           std::string(STEREOBENCH_BINARY) + " run " + pipeline +
                                           " --dataset '" + dataset + "' --out " + dir_ +
                                           "/run --quiet --plugin-path " + CONFIG_TEST_PLUGIN_DIR);
  }

  std::string dir_;
};

TEST_F(RunProgram, MissingKittiCalibrationIsBadInputExit3) {
  // A KITTI sequence folder without its calib.txt.
  Write("sequences/06/times.txt", "0.0\n0.1\n");
  fs::create_directories(dir_ + "/sequences/06/image_0");
  fs::create_directories(dir_ + "/sequences/06/image_1");
  const Result r = Run("", "kitti:" + dir_ + "/sequences/06");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("source plugin 'kitti' before the first frame: " + dir_ +
                          "/sequences/06/calib.txt: cannot open"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("at frame -1"), std::string::npos) << r.output;
}

TEST_F(RunProgram, UnknownSyntheticScenarioIsABadSpecExit2) {
  const Result r = Run("", "synthetic:maze?seed=2");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("source plugin 'synthetic' before the first frame: scenario: unknown "
                          "scenario 'maze', expected one of straight, lab-wall, loop, corridor"),
            std::string::npos)
      << r.output;
}

TEST_F(RunProgram, ConstructorParameterErrorIsABadPipelineExit2) {
  // gain 0 is inside the declared range [0, 1]: only the constructor refuses it.
  const std::string dataset = "synthetic:straight?frames=4&width=64&height=48";
  const Result r = Run(", gain: 0", dataset);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("fusion plugin 'config_test_fusion' ("), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(") failed to start: config_test_fusion.gain: expected a gain > 0 (the "
                          "constructor refuses 0), got 0"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir_ + "/run/manifest.yaml"));
  // The same pipeline with an accepted gain runs.
  const Result ok = Run(", gain: 0.5", dataset);
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
}

// True when `text` is well-formed UTF-8 (no stray or cut sequence, overlong form, surrogate or
// code point past U+10FFFF), as strict YAML parsers require.
bool IsUtf8(const std::string& text) {
  for (size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    size_t n = c < 0x80                 ? 1
               : c >= 0xC2 && c <= 0xDF ? 2
               : c >= 0xE0 && c <= 0xEF ? 3
               : c >= 0xF0 && c <= 0xF4 ? 4
                                        : 0;
    if (n == 0 || i + n > text.size()) return false;
    const unsigned char c1 = n > 1 ? static_cast<unsigned char>(text[i + 1]) : 0x80;
    if ((c == 0xE0 && c1 < 0xA0) || (c == 0xED && c1 > 0x9F) || (c == 0xF0 && c1 < 0x90) ||
        (c == 0xF4 && c1 > 0x8F)) {
      return false;
    }
    for (size_t k = 1; k < n; ++k) {
      if ((static_cast<unsigned char>(text[i + k]) & 0xC0) != 0x80) return false;
    }
    i += n;
  }
  return true;
}

// Latin-1 and cut UTF-8 in a pipeline's description and file name went raw into manifest.yaml.
TEST_F(RunProgram, ManifestEscapesTextThatIsNotUtf8) {
  const std::string pipeline = Write("p-\xff.yaml",
                                     "name: latin1\n"
                                     "description: caf\xe9 cr\xe8me, cut \xe2\x82, ok \xc3\xa9\n"
                                     "fusion: { plugin: config_test_fusion }\n");
  const Result r = ::stereobench::test::RunCommand(
      "STEREOBENCH_CACHE_DIR='" + dir_ + "/cache' " + std::string(STEREOBENCH_BINARY) + " run '" +
      pipeline + "' --dataset 'synthetic:straight?frames=4&width=64&height=48' --out " + dir_ +
      "/run --quiet --plugin-path " + CONFIG_TEST_PLUGIN_DIR);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(dir_ + "/run/manifest.yaml", std::ios::binary);
  const std::string manifest((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
  ASSERT_FALSE(manifest.empty());
  EXPECT_TRUE(IsUtf8(manifest)) << manifest;
  const std::string fffd = "\xef\xbf\xbd";
  EXPECT_NE(manifest.find("caf" + fffd + " cr" + fffd + "me, cut " + fffd + fffd + ", ok \xc3\xa9"),
            std::string::npos)
      << manifest;
  EXPECT_NE(manifest.find("p-" + fffd + ".yaml"), std::string::npos) << manifest;
}

}  // namespace
