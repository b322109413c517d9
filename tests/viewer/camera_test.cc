// Camera fitting and projection: no rendering, no display needed.
#include "stereobench/error.h"
#include "stereobench/viewer/render.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace stereobench::viewer {
namespace {

SceneBounds Bounds(std::array<double, 3> min, std::array<double, 3> max) {
  SceneBounds bounds;
  bounds.min = min;
  bounds.max = max;
  bounds.empty = false;
  return bounds;
}

std::vector<std::array<double, 3>> Corners(const SceneBounds& b) {
  std::vector<std::array<double, 3>> corners;
  for (int i = 0; i < 8; ++i) {
    corners.push_back({(i & 1) ? b.max[0] : b.min[0], (i & 2) ? b.max[1] : b.min[1],
                       (i & 4) ? b.max[2] : b.min[2]});
  }
  return corners;
}

TEST(Camera, BoundsCoverPointsAndBothTrajectories) {
  RunData run;
  run.estimated = {TumPose{0, {0, 0, 0}, {0, 0, 0, 1}}, TumPose{1, {5, 1, 0}, {0, 0, 0, 1}}};
  run.ground_truth = {TumPose{0, {-2, 0, 0}, {0, 0, 0, 1}}};
  MapPoint high;
  high.world_p = {1, -3, 4};
  run.map_points = {high};
  const SceneBounds bounds = ComputeSceneBounds(run);
  ASSERT_FALSE(bounds.empty);
  EXPECT_EQ(bounds.min, (std::array<double, 3>{-2, -3, 0}));
  EXPECT_EQ(bounds.max, (std::array<double, 3>{5, 1, 4}));
  EXPECT_TRUE(ComputeSceneBounds(RunData{}).empty);
}

TEST(Camera, TopViewHasXRightYUpAndFitsTheLongerSide) {
  const int width = 400, height = 200;
  const SceneBounds bounds = Bounds({0, -1, 0}, {10, 1, 0.5});
  const ViewCamera camera = FitViewCamera(ViewKind::kTop, bounds, double(width) / height);
  EXPECT_TRUE(camera.parallel);
  const auto origin = ProjectToPixel(camera, width, height, {0, 0, 0});
  const auto far_x = ProjectToPixel(camera, width, height, {10, 0, 0});
  const auto plus_y = ProjectToPixel(camera, width, height, {0, 1, 0});
  EXPECT_GT(far_x[0], origin[0]);  // +x to the right
  EXPECT_NEAR(far_x[1], origin[1], 1e-6);
  EXPECT_LT(plus_y[1], origin[1]);  // +y up (rows count down)
  EXPECT_NEAR(plus_y[0], origin[0], 1e-6);
  // The scene's centre is the image centre, and its 10 m fill the width up to the margin.
  const auto center = ProjectToPixel(camera, width, height, {5, 0, 0.25});
  EXPECT_NEAR(center[0], width / 2.0, 1e-6);
  EXPECT_NEAR(center[1], height / 2.0, 1e-6);
  const double span_px = far_x[0] - origin[0];
  EXPECT_LT(span_px, width);
  EXPECT_GT(span_px, 0.85 * width);
  // Orthographic: height does not change where a point lands.
  const auto raised = ProjectToPixel(camera, width, height, {10, 0, 0.5});
  EXPECT_NEAR(raised[0], far_x[0], 1e-6);
}

TEST(Camera, EveryViewKeepsAllBoundCornersInside) {
  const SceneBounds bounds = Bounds({-3, -8, 0}, {25, 4, 3});
  for (const double aspect : {0.5, 1.0, 4.0 / 3.0, 3.0}) {
    const int height = 300;
    const int width = static_cast<int>(height * aspect);
    for (const ViewKind view : {ViewKind::kOblique, ViewKind::kTop}) {
      const ViewCamera camera = FitViewCamera(view, bounds, double(width) / height);
      double min_col = 1e9, max_col = -1e9, min_row = 1e9, max_row = -1e9;
      for (const auto& corner : Corners(bounds)) {
        const auto px = ProjectToPixel(camera, width, height, corner);
        min_col = std::min(min_col, px[0]);
        max_col = std::max(max_col, px[0]);
        min_row = std::min(min_row, px[1]);
        max_row = std::max(max_row, px[1]);
      }
      SCOPED_TRACE(::testing::Message() << "aspect " << aspect << " view " << int(view));
      EXPECT_GE(min_col, 0.0);
      EXPECT_LE(max_col, width);
      EXPECT_GE(min_row, 0.0);
      EXPECT_LE(max_row, height);
      // Not absurdly small either: the scene spans at least a third of the panel one way.
      EXPECT_GT(std::max((max_col - min_col) / width, (max_row - min_row) / height), 1.0 / 3.0);
    }
  }
}

TEST(Camera, ObliqueLooksFromBehindAndAbove) {
  const SceneBounds bounds = Bounds({0, -2, 0}, {10, 2, 2});
  const ViewCamera camera = FitViewCamera(ViewKind::kOblique, bounds, 4.0 / 3.0);
  EXPECT_FALSE(camera.parallel);
  EXPECT_LT(camera.position[0], 0.0);  // behind the start (-x)
  EXPECT_GT(camera.position[2], 2.0);  // above the scene
  // Higher points appear higher in the image.
  const auto low = ProjectToPixel(camera, 640, 480, {5, 0, 0});
  const auto high = ProjectToPixel(camera, 640, 480, {5, 0, 2});
  EXPECT_LT(high[1], low[1]);
}

TEST(Camera, DegenerateBoundsStillFrame) {
  const SceneBounds point = Bounds({1, 2, 3}, {1, 2, 3});
  for (const ViewKind view : {ViewKind::kOblique, ViewKind::kTop}) {
    const ViewCamera camera = FitViewCamera(view, point, 1.0);
    const auto px = ProjectToPixel(camera, 100, 100, {1, 2, 3});
    EXPECT_NEAR(px[0], 50.0, 1e-6);
    EXPECT_NEAR(px[1], 50.0, 1e-6);
  }
}

TEST(Camera, LayoutsAndOptionValidation) {
  EXPECT_EQ(ParseViewLayout("Both"), ViewLayout::kBoth);
  EXPECT_EQ(PanelsOf(ParseViewLayout("top")), std::vector<ViewKind>{ViewKind::kTop});
  EXPECT_EQ(PanelsOf(ViewLayout::kBoth).size(), 2u);
  EXPECT_THROW(ParseViewLayout("side"), Error);
  RenderOptions options;
  EXPECT_NO_THROW(ValidateRenderOptions(options));
  options.width_px = 8;
  try {
    ValidateRenderOptions(options);
    ADD_FAILURE() << "width 8 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("width_px = 8"), std::string::npos) << e.what();
  }
  options = RenderOptions{};
  options.point_size_px = 0;
  EXPECT_THROW(ValidateRenderOptions(options), Error);
}

}  // namespace
}  // namespace stereobench::viewer
