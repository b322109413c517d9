// The stereobench-viewer command, run as a child process the way users run it.
#include "stereobench/viewer/display.h"
#include "viewer_fixture.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <regex>

namespace stereobench::viewer {
namespace {

using testing::Pose;
using testing::RunCommand;
using testing::TempDir;

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    viewer_ = testing::BuildDir() + "/bin/stereobench-viewer";
    ASSERT_TRUE(std::filesystem::exists(viewer_)) << viewer_;
    run_dir_ = dir_ / "run";
    std::vector<TumPose> estimated, truth;
    for (int i = 0; i <= 20; ++i) {
      estimated.push_back(Pose(0.1 * i, 0.5 * i, 0.02 * i, 0));
      truth.push_back(Pose(0.1 * i, 0.5 * i, 0, 0));
    }
    testing::WriteRun(run_dir_, estimated, truth,
                      {testing::Point(2, 3, 1, PointOrigin::kStereoMatched),
                       testing::Point(5, -3, 1, PointOrigin::kBlockMatched),
                       testing::Point(8, 3, 2, PointOrigin::kTracked)});
  }
  std::string viewer_;
  TempDir dir_;
  std::string run_dir_;
};

TEST_F(Cli, ViewWithoutDisplayFailsNamingDisplay) {
  const auto result = RunCommand("env -u DISPLAY " + viewer_ + " view " + run_dir_);
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("needs an X display: DISPLAY is not set"), std::string::npos)
      << result.output;
  const auto dead = RunCommand("env DISPLAY=:4711 " + viewer_ + " view " + run_dir_);
  EXPECT_EQ(dead.exit_code, 2) << dead.output;
  EXPECT_NE(dead.output.find("DISPLAY=':4711' cannot be opened"), std::string::npos) << dead.output;
}

TEST_F(Cli, ViewOpensAWindowWhereADisplayExists) {
  XvfbServer server;  // stands in for a desktop's X server
  const auto result = RunCommand("env DISPLAY=" + server.display_name() + " " + viewer_ + " view " +
                                 run_dir_ + " --width 320 --height 240 --close-after 0.2");
  EXPECT_EQ(result.exit_code, 0) << result.output;
}

TEST_F(Cli, RenderWithoutDisplayUsesAndStopsAPrivateXvfb) {
  const std::string png = dir_ / "render/r.png";
  const auto result = RunCommand("env -u DISPLAY " + viewer_ + " render " + run_dir_ + " --out " +
                                 png + " --view top --width 200 --height 150 --point-size 5");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const cv::Mat image = cv::imread(png, cv::IMREAD_COLOR);
  EXPECT_EQ(image.cols, 200);
  EXPECT_EQ(image.rows, 150);
  std::smatch match;
  ASSERT_TRUE(
      std::regex_search(result.output, match, std::regex("Xvfb on :[0-9]+ \\(pid ([0-9]+)")))
      << result.output;
  EXPECT_FALSE(testing::ProcessExists(std::stoi(match[1]))) << "Xvfb left behind";
  EXPECT_NE(result.output.find("wrote " + png + " (200x150)"), std::string::npos) << result.output;
}

TEST_F(Cli, ExportWritesPlyAndPcd) {
  const auto result = RunCommand(viewer_ + " export " + run_dir_ + " --out-dir " + (dir_ / "x"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "x/map.ply"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "x/map.pcd"));
  EXPECT_NE(result.output.find("(3 points)"), std::string::npos) << result.output;
}

TEST_F(Cli, BadArgumentsAreConfigErrors) {
  const auto no_out = RunCommand(viewer_ + " render " + run_dir_);
  EXPECT_EQ(no_out.exit_code, 2);
  EXPECT_NE(no_out.output.find("--out FILE.png is required"), std::string::npos) << no_out.output;
  const auto bad_view =
      RunCommand(viewer_ + " render " + run_dir_ + " --out " + (dir_ / "a.png") + " --view side");
  EXPECT_EQ(bad_view.exit_code, 2);
  EXPECT_NE(bad_view.output.find("oblique, top, both"), std::string::npos) << bad_view.output;
  const auto unknown = RunCommand(viewer_ + " export " + run_dir_ + " --bogus 1");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.output.find("unknown option '--bogus'"), std::string::npos) << unknown.output;
  const auto missing = RunCommand(viewer_ + " export " + (dir_ / "nope"));
  EXPECT_EQ(missing.exit_code, 3);  // kInput
}

}  // namespace
}  // namespace stereobench::viewer
