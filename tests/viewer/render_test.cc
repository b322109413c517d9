// Off-screen renders with DISPLAY unset: each render starts and stops its own Xvfb.
#include "stereobench/viewer/render.h"

#include "stereobench/error.h"
#include "viewer_fixture.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>

namespace stereobench::viewer {
namespace {

using testing::ChildrenNamed;
using testing::Near;
using testing::Pose;
using testing::ProcessExists;
using testing::Rgb;
using testing::ScopedNoDisplay;
using testing::TempDir;

constexpr std::array<uint8_t, 3> kWhite = {255, 255, 255};

// Estimate along x at y = 0, truth 1 m to the left, and one point of each origin placed away
// from the lines, the legend (top left of the first panel) and the labels (bottom left).
RunData KnownRun() {
  RunData run;
  run.run_dir = "known";
  for (int i = 0; i <= 10; ++i) {
    run.estimated.push_back(Pose(i, i, 0, 0));
    run.ground_truth.push_back(Pose(i, i, 1, 0));
  }
  run.has_ground_truth = true;
  run.map_points = {testing::Point(3, -2.5, 1, PointOrigin::kStereoMatched),
                    testing::Point(7, -2.5, 1, PointOrigin::kBlockMatched),
                    testing::Point(8, 2.5, 1, PointOrigin::kTracked)};
  run.has_map_points = true;
  return run;
}

// Distance (px) from `p` to segment a-b.
double SegmentDistance(std::array<double, 2> p, std::array<double, 2> a, std::array<double, 2> b) {
  const double dx = b[0] - a[0], dy = b[1] - a[1];
  const double t =
      std::clamp(((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
  return std::hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
}

class Render : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(ChildrenNamed("Xvfb").empty()); }
  ScopedNoDisplay no_display_;
  TempDir dir_;
};

TEST_F(Render, PointsLandWhereTheCameraProjectsThem) {
  const RunData run = KnownRun();
  RenderOptions options;
  options.width_px = 320;
  options.height_px = 240;
  options.point_size_px = 9;
  const std::string png = dir_ / "out/both.png";
  const RenderResult result = RenderRunToPng(run, options, png);

  ASSERT_GT(result.xvfb_pid, 0) << "DISPLAY is unset: a private Xvfb must have been used";
  EXPECT_FALSE(ProcessExists(result.xvfb_pid)) << "Xvfb left behind";
  EXPECT_TRUE(ChildrenNamed("Xvfb").empty());
  EXPECT_EQ(std::getenv("DISPLAY"), nullptr);
  EXPECT_FALSE(std::filesystem::exists(png + ".tmp." + std::to_string(::getpid())));

  const cv::Mat image = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty()) << png;
  EXPECT_EQ(image.cols, 640);
  EXPECT_EQ(image.rows, 240);
  EXPECT_EQ(result.image_width_px, 640);
  ASSERT_EQ(result.cameras.size(), 2u);
  EXPECT_FALSE(result.cameras[0].parallel);  // oblique left
  EXPECT_TRUE(result.cameras[1].parallel);   // top right
  for (const auto& [col, row] :
       std::vector<std::pair<int, int>>{{639, 0}, {639, 239}, {319, 239}}) {
    EXPECT_TRUE(Near(Rgb(image, col, row), kWhite)) << "corner " << col << "," << row;
  }

  for (int panel = 0; panel < 2; ++panel) {
    const ViewCamera& camera = result.cameras[panel];
    const auto line_a = ProjectToPixel(camera, 320, 240, {0, 0, 0});
    const auto line_b = ProjectToPixel(camera, 320, 240, {10, 0, 0});
    for (const MapPoint& point : run.map_points) {
      const auto px = ProjectToPixel(camera, 320, 240, point.world_p);
      // The fixture must keep points clear of the estimated line drawn over them.
      ASSERT_GT(SegmentDistance(px, line_a, line_b), 8.0) << "fixture: point under the line";
      const int col = static_cast<int>(px[0]) + panel * 320;
      const int row = static_cast<int>(px[1]);
      const auto rgb = Rgb(image, col, row);
      EXPECT_TRUE(Near(rgb, PointOriginColor(point.origin)))
          << "panel " << panel << " origin " << PointOriginName(point.origin) << " at " << col
          << "," << row << ": got " << rgb[0] << "," << rgb[1] << "," << rgb[2];
    }
  }
}

TEST_F(Render, TopViewShowsTheTrajectoryExtent) {
  const RunData run = KnownRun();
  RenderOptions options;
  options.layout = ViewLayout::kTop;
  options.width_px = 400;
  options.height_px = 300;
  options.line_width_px = 3;
  const std::string png = dir_ / "top.png";
  const RenderResult result = RenderRunToPng(run, options, png);
  const cv::Mat image = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_EQ(image.cols, 400);
  ASSERT_EQ(image.rows, 300);
  ASSERT_EQ(result.cameras.size(), 1u);
  const ViewCamera& camera = result.cameras[0];

  const auto start = ProjectToPixel(camera, 400, 300, {0, 0, 0});
  const auto end = ProjectToPixel(camera, 400, 300, {10, 0, 0});
  const int row = static_cast<int>(start[1]);
  int first = -1, last = -1;
  for (int col = 0; col < image.cols; ++col) {
    if (Near(Rgb(image, col, row), EstimatedTrajectoryColor(), 10)) {
      if (first < 0) first = col;
      last = col;
    }
  }
  ASSERT_GE(first, 0) << "no estimated trajectory on row " << row;
  EXPECT_NEAR(first, start[0], 3.0);
  EXPECT_NEAR(last, end[0], 3.0);
  // 10 m of trajectory span most of the 400 px (the camera is fitted to the scene bounds).
  EXPECT_GT(last - first, 300);
  // The truth runs 1 m to the left (+y), i.e. above in the top view.
  const auto truth_mid = ProjectToPixel(camera, 400, 300, {5, 1, 0});
  EXPECT_LT(truth_mid[1], start[1] - 10);
  EXPECT_TRUE(Near(Rgb(image, int(truth_mid[0]), int(truth_mid[1])), TrueTrajectoryColor(), 10));
  // The legend is drawn (top-left): a swatch of each origin's colour is there.
  for (int o = 0; o < kNumPointOrigins; ++o) {
    bool found = false;
    for (int r = 0; r < 90 && !found; ++r) {
      for (int c = 0; c < 140 && !found; ++c) {
        found = Near(Rgb(image, c, r), PointOriginColor(static_cast<PointOrigin>(o)));
      }
    }
    EXPECT_TRUE(found) << "no legend entry for " << PointOriginName(static_cast<PointOrigin>(o));
  }
}

TEST_F(Render, ObliqueOnlyIsOnePanel) {
  RenderOptions options;
  options.layout = ViewLayout::kOblique;
  options.width_px = 200;
  options.height_px = 100;
  const RenderResult result = RenderRunToPng(KnownRun(), options, dir_ / "o.png");
  const cv::Mat image = cv::imread(dir_ / "o.png", cv::IMREAD_COLOR);
  EXPECT_EQ(image.cols, 200);
  EXPECT_EQ(image.rows, 100);
  ASSERT_EQ(result.cameras.size(), 1u);
  EXPECT_FALSE(result.cameras[0].parallel);
}

TEST_F(Render, UsableDisplayIsUsedAsIs) {
  XvfbServer desktop;  // stands in for a user's X server
  ScopedNoDisplay display(desktop.display_name().c_str());
  RenderOptions options;
  options.layout = ViewLayout::kTop;
  options.width_px = 64;
  options.height_px = 48;
  const RenderResult result = RenderRunToPng(KnownRun(), options, dir_ / "d.png");
  EXPECT_EQ(result.xvfb_pid, 0);
  EXPECT_EQ(result.display_name, desktop.display_name());
  EXPECT_EQ(ChildrenNamed("Xvfb"), std::vector<int>{desktop.pid()});
  EXPECT_EQ(cv::imread(dir_ / "d.png", cv::IMREAD_COLOR).cols, 64);
}

TEST_F(Render, FailureAfterXvfbStartedStillStopsIt) {
  // The output path is a directory: rendering succeeds, the final rename fails.
  const std::string blocked = dir_ / "blocked.png";
  std::filesystem::create_directories(blocked + "/inside");
  RenderOptions options;
  options.width_px = 64;
  options.height_px = 64;
  try {
    RenderRunToPng(KnownRun(), options, blocked);
    ADD_FAILURE() << "rendered over a directory";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kIo);
    EXPECT_NE(std::string(e.what()).find("blocked.png"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(ChildrenNamed("Xvfb").empty()) << "Xvfb left behind after an error";
  EXPECT_EQ(std::getenv("DISPLAY"), nullptr);
  EXPECT_FALSE(std::filesystem::exists(blocked + ".tmp." + std::to_string(::getpid())));
}

TEST_F(Render, NothingToDrawAndMissingXvfbAreClearErrors) {
  RunData empty;
  empty.run_dir = "empty_run";
  try {
    RenderRunToPng(empty, RenderOptions{}, dir_ / "e.png");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInput);
    EXPECT_NE(std::string(e.what()).find("nothing to draw"), std::string::npos) << e.what();
  }
  RenderOptions options;
  options.xvfb.executable = "/nonexistent/Xvfb";
  try {
    RenderRunToPng(KnownRun(), options, dir_ / "x.png");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("install xvfb"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ / "x.png"));
}

}  // namespace
}  // namespace stereobench::viewer
