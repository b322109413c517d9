// Issue 20: renders framed on the trajectory and the bulk of the map (a few far points no longer
// shrink the path to a few pixels), a ground grid with its cell size, points coloured by height.
#include "stereobench/error.h"
#include "stereobench/viewer/render.h"
#include "viewer_fixture.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

namespace stereobench::viewer {
namespace {

using testing::Near;
using testing::Pose;
using testing::Rgb;
using testing::ScopedNoDisplay;
using testing::TempDir;

// A 10 m path through a 100-point map 4 m wide, and one point triangulated 900 m away (KITTI 06's
// top view spanned 940 m for a 60 m path).
RunData RunWithAnOutlier() {
  RunData run;
  for (int i = 0; i <= 10; ++i) run.estimated.push_back(Pose(i, i, 0, 0));
  for (int k = 0; k < 100; ++k) {
    run.map_points.push_back(
        testing::Point(0.1 * k, (k % 2 ? 2.0 : -2.0), 0.01 * k, PointOrigin::kStereoMatched));
  }
  run.map_points.push_back(testing::Point(900, 200, 0, PointOrigin::kStereoMatched));
  run.has_map_points = true;
  return run;
}

TEST(Framing, BoundsFollowTheBulkOfTheMapAndTheWholeTrajectory) {
  RunData run = RunWithAnOutlier();
  run.estimated.push_back(Pose(11, 30, -5, 0));  // the path itself is never cut
  const SceneBounds b = ComputeSceneBounds(run);
  EXPECT_EQ(b.max[0], 30.0);
  EXPECT_EQ(b.min[1], -5.0);
  EXPECT_LT(b.max[1], 3.0);  // not 200: the outlier is left out
  EXPECT_GE(b.max[1], 2.0);  // the map's bulk is in
  // Below kRobustMinPoints every point counts (camera_test's small scenes).
  RunData small;
  small.estimated = run.estimated;
  small.map_points = {testing::Point(900, 200, 0, PointOrigin::kTracked)};
  EXPECT_EQ(ComputeSceneBounds(small).max[0], 900.0);
}

TEST(Framing, GridStepIsARoundEighthOfTheExtent) {
  SceneBounds b;
  b.empty = false;
  b.max = {60, 10, 1};
  EXPECT_DOUBLE_EQ(GridStepM(b), 10.0);  // 7.5 -> 10
  b.max = {10, 2, 1};
  EXPECT_DOUBLE_EQ(GridStepM(b), 1.0);  // 1.25 -> 1
  b.max = {0.56, 0.1, 0};
  EXPECT_DOUBLE_EQ(GridStepM(b), 0.05);  // 0.07 -> 0.05
  EXPECT_EQ(ParsePointColoring("height"), PointColoring::kHeight);
  EXPECT_THROW(ParsePointColoring("rainbow"), Error);
}

class FramingRender : public ::testing::Test {
 protected:
  ScopedNoDisplay no_display_;
  TempDir dir_;
};

TEST_F(FramingRender, TopViewFramesThePathAndDrawsTheGrid) {
  const RunData run = RunWithAnOutlier();
  RenderOptions options;
  options.layout = ViewLayout::kTop;
  options.width_px = 400;
  options.height_px = 300;
  options.legend = false;
  const std::string png = dir_ / "top.png";
  const RenderResult result = RenderRunToPng(run, options, png);
  const cv::Mat image = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  const ViewCamera& camera = result.cameras.at(0);
  // The 10 m path spans most of the width (with the outlier in the bounds it was 4 px).
  const auto a = ProjectToPixel(camera, 400, 300, {0, 0, 0});
  const auto b = ProjectToPixel(camera, 400, 300, {10, 0, 0});
  EXPECT_GT(b[0] - a[0], 300);
  // Grid lines every GridStepM (1 m here) at the lowest height, grey where nothing else is.
  const double step = GridStepM(ComputeSceneBounds(run));
  ASSERT_DOUBLE_EQ(step, 1.0);
  const auto on_line = ProjectToPixel(camera, 400, 300, {4.0, -1.5, 0.0});
  const auto off_line = ProjectToPixel(camera, 400, 300, {4.5, -1.5, 0.0});
  const std::array<uint8_t, 3> grey = {219, 219, 219};
  bool found = false;
  for (int dc = -1; dc <= 1; ++dc) {
    found = found || Near(Rgb(image, int(on_line[0]) + dc, int(on_line[1])), grey, 8);
  }
  EXPECT_TRUE(found);
  EXPECT_TRUE(Near(Rgb(image, int(off_line[0]), int(off_line[1])), {255, 255, 255}));
  // Without the grid, the same pixel is background.
  options.grid = false;
  RenderRunToPng(run, options, png);
  const cv::Mat plain = cv::imread(png, cv::IMREAD_COLOR);
  for (int dc = -1; dc <= 1; ++dc) {
    EXPECT_TRUE(Near(Rgb(plain, int(on_line[0]) + dc, int(on_line[1])), {255, 255, 255}));
  }
}

TEST_F(FramingRender, PointsColouredByHeight) {
  RunData run;
  for (int i = 0; i <= 10; ++i) run.estimated.push_back(Pose(i, i, 0, 0));
  run.map_points = {testing::Point(3, -2.5, 0, PointOrigin::kStereoMatched),
                    testing::Point(7, -2.5, 2, PointOrigin::kStereoMatched)};
  run.has_map_points = true;
  RenderOptions options;
  options.layout = ViewLayout::kTop;
  options.width_px = 400;
  options.height_px = 300;
  options.point_size_px = 9;
  options.legend = false;
  options.grid = false;
  options.coloring = PointColoring::kHeight;
  const std::string png = dir_ / "height.png";
  const RenderResult result = RenderRunToPng(run, options, png);
  const cv::Mat image = cv::imread(png, cv::IMREAD_COLOR);
  const auto low = ProjectToPixel(result.cameras[0], 400, 300, run.map_points[0].world_p);
  const auto high = ProjectToPixel(result.cameras[0], 400, 300, run.map_points[1].world_p);
  // viridis at 0 (dark purple) and at 1 (yellow), not the source colour.
  EXPECT_TRUE(Near(Rgb(image, int(low[0]), int(low[1])), {68, 1, 84}, 4));
  EXPECT_TRUE(Near(Rgb(image, int(high[0]), int(high[1])), {253, 231, 37}, 4));
}

}  // namespace
}  // namespace stereobench::viewer
