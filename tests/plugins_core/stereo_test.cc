// block_matching: a known sub-pixel disparity, the uniqueness check (a half-pixel disparity, a
// repeated pattern), textureless and out-of-image rejections, features already matched left
// alone, the predicted-disparity window.
#include "stereobench/error.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

namespace stereobench {
namespace {

using test::Make;

constexpr double kDisparity = 12.25;

struct Pair {
  StereoCalibration calib;
  StereoFrame frame;
};

// Right image = left shifted by -kDisparity: right(x) = left(x + d), so x_right = x_left - d.
// Lanczos interpolation: a bilinear warp low-passes the right image by a shift-dependent amount
// (a 0.5 px bilinear shift averages two pixels), which alone biases any matcher by ~0.05 px.
Pair MakePair(int width = 480, int height = 200) {
  Pair p;
  p.frame.left = test::Texture(width, height, 7);
  p.frame.right = test::Shifted(p.frame.left, -kDisparity, 0, cv::INTER_LANCZOS4);
  p.frame.calibration = &p.calib;
  return p;
}

FeatureSet GridFeatures(int x0, int x1, int y0, int y1, int step) {
  FeatureSet fs;
  int64_t id = 0;
  for (int y = y0; y <= y1; y += step) {
    for (int x = x0; x <= x1; x += step) {
      Feature f;
      f.id = id++;
      // Off-grid left positions: the matcher must keep the sub-pixel part of the left feature.
      f.left = cv::Point2f(x + 0.3f, y + 0.2f);
      fs.features.push_back(f);
    }
  }
  return fs;
}

struct CostCase {
  std::string cost;
  double max_error_px;  // worst feature
};

void PrintTo(const CostCase& c, std::ostream* os) { *os << c.cost; }

// SAD (the default, with its equiangular fit) and SSD stay within 0.1 px on every feature; NCC's
// normalisation amplifies the texture's local noise (about 0.15 px worst case), and census costs
// are Hamming counts in steps of one bit, so their sub-pixel fit is coarse (about 0.4 px worst).
// All four are unbiased on average.
class BlockMatchingCost : public ::testing::TestWithParam<CostCase> {};

TEST_P(BlockMatchingCost, RecoversKnownSubpixelDisparity) {
  Pair pair = MakePair();
  ParamValues p;
  p.Set("cost", GetParam().cost);
  auto bm = Make<StereoMatcher>("block_matching", p);
  FeatureSet fs = GridFeatures(40, 460, 20, 180, 20);
  StereoInput in;
  in.frame = &pair.frame;
  bm->Match(in, &fs);
  int matched = 0;
  double max_err = 0, sum_err = 0;
  for (const Feature& f : fs.features) {
    if (!f.has_right) continue;
    ++matched;
    EXPECT_EQ(f.origin, FeatureOrigin::kBlockMatched);
    max_err = std::max(max_err, std::abs(f.disparity_px - kDisparity));
    sum_err += f.disparity_px - kDisparity;
    EXPECT_NEAR(f.right.x, f.left.x - f.disparity_px, 1e-4);
    EXPECT_FLOAT_EQ(f.right.y, f.left.y);
  }
  ASSERT_GE(matched, static_cast<int>(0.95 * fs.size())) << GetParam().cost;
  EXPECT_LT(max_err, GetParam().max_error_px) << GetParam().cost;
  EXPECT_LT(std::abs(sum_err / matched), 0.03) << GetParam().cost << ": mean error";
}

INSTANTIATE_TEST_SUITE_P(Costs, BlockMatchingCost,
                         ::testing::Values(CostCase{"sad", 0.1}, CostCase{"ssd", 0.1},
                                           CostCase{"ncc", 0.2}, CostCase{"census", 0.5}),
                         [](const auto& info) { return info.param.cost; });

TEST(BlockMatching, RejectsTexturelessWindow) {
  Pair pair = MakePair();
  pair.frame.left(cv::Rect(200, 80, 40, 40)).setTo(128);
  pair.frame.right = test::Shifted(pair.frame.left, -kDisparity, 0, cv::INTER_LANCZOS4);
  auto bm = Make<StereoMatcher>("block_matching");
  FeatureSet fs;
  Feature flat;
  flat.left = cv::Point2f(220, 100);
  Feature textured;
  textured.left = cv::Point2f(300, 100);
  fs.features = {flat, textured};
  StereoInput in;
  in.frame = &pair.frame;
  bm->Match(in, &fs);
  EXPECT_FALSE(fs.features[0].has_right);
  EXPECT_TRUE(fs.features[1].has_right);
}

TEST(BlockMatching, RejectsMatchesOutsideTheRightImage) {
  // Near the left edge the true match x - 12.25 falls outside the right image (or closer to its
  // edge than the half window): whatever block is cheapest there is wrong and must be refused.
  Pair pair = MakePair();
  auto bm = Make<StereoMatcher>("block_matching");
  FeatureSet fs;
  for (int y = 10; y < 190; y += 6) {
    for (int x = 6; x <= 16; x += 2) {
      Feature f;
      f.left = cv::Point2f(x, y);
      fs.features.push_back(f);
    }
  }
  StereoInput in;
  in.frame = &pair.frame;
  bm->Match(in, &fs);
  for (const Feature& f : fs.features)
    EXPECT_FALSE(f.has_right) << f.left << " d=" << f.disparity_px;
}

TEST(BlockMatching, LeavesMatchedFeaturesUnchanged) {
  Pair pair = MakePair();
  auto bm = Make<StereoMatcher>("block_matching");
  FeatureSet fs = GridFeatures(100, 200, 50, 50, 50);
  fs.features[0].has_right = true;
  fs.features[0].right = cv::Point2f(1, 2);
  fs.features[0].disparity_px = 99;
  fs.features[0].origin = FeatureOrigin::kStereoMatched;
  StereoInput in;
  in.frame = &pair.frame;
  bm->Match(in, &fs);
  EXPECT_EQ(fs.features[0].right, cv::Point2f(1, 2));
  EXPECT_EQ(fs.features[0].disparity_px, 99);
  EXPECT_EQ(fs.features[0].origin, FeatureOrigin::kStereoMatched);
  EXPECT_TRUE(fs.features[1].has_right);
  EXPECT_EQ(fs.features[1].origin, FeatureOrigin::kBlockMatched);
}

TEST(BlockMatching, UsesPredictedDisparityWindow) {
  Pair pair = MakePair();
  auto bm = Make<StereoMatcher>("block_matching");
  FeatureSet fs = GridFeatures(60, 400, 40, 160, 40);
  // A right prediction keeps the match; a wrong one (search 40 +- 8) excludes the true disparity.
  for (size_t i = 0; i < fs.size(); ++i) fs.features[i].predicted_disparity_px = i % 2 ? 40 : 12;
  StereoInput in;
  in.frame = &pair.frame;
  bm->Match(in, &fs);
  for (size_t i = 0; i < fs.size(); ++i) {
    const Feature& f = fs.features[i];
    if (i % 2) {
      EXPECT_FALSE(f.has_right) << f.left << " d=" << f.disparity_px;
    } else {
      ASSERT_TRUE(f.has_right) << f.left;
      EXPECT_NEAR(f.disparity_px, kDisparity, 0.1);
    }
  }
}

// Half-pixel disparity: the blocks one pixel either side of the true match cost about the same,
// so the best cost's neighbour is nearly as good as the best. The uniqueness check compares the
// best with the candidates more than a pixel away only; with the neighbours it would refuse
// these features.
TEST(BlockMatching, UniquenessIgnoresTheBestsNeighbours) {
  Pair pair = MakePair();
  pair.frame.right = test::Shifted(pair.frame.left, -12.5, 0, cv::INTER_LANCZOS4);
  FeatureSet fs = GridFeatures(40, 460, 20, 180, 20);
  StereoInput in;
  in.frame = &pair.frame;
  Make<StereoMatcher>("block_matching")->Match(in, &fs);
  int matched = 0;
  for (const Feature& f : fs.features) {
    if (!f.has_right) continue;
    ++matched;
    EXPECT_NEAR(f.disparity_px, 12.5, 0.15) << f.left;
  }
  EXPECT_GE(matched, static_cast<int>(0.95 * fs.size()));
}

// A texture that repeats every 20 px, and a right image that is the left one shifted by exactly
// 12 px: every disparity 12 + 20 m fits perfectly (cost 0). The uniqueness check (best < 0.9 x the
// best cost more than a pixel away) must refuse every feature; without it (ratio 1, no left-right
// check) the first of the equal minima along the row is taken: the leftmost right block, the
// largest such disparity inside the range (112 of the default 1..128).
TEST(BlockMatching, RepeatedPatternIsRefusedOrTakesTheFirstEqualMinimum) {
  const int period = 20;
  const cv::Mat tile = test::Texture(period, 200, 9, 0.8);
  Pair pair;
  pair.frame.left.create(200, 480, CV_8UC1);
  for (int x = 0; x < pair.frame.left.cols; x += period) {
    tile.copyTo(pair.frame.left(cv::Rect(x, 0, period, 200)));
  }
  pair.frame.right.create(200, 480, CV_8UC1);
  pair.frame.left.colRange(12, 480).copyTo(pair.frame.right.colRange(0, 468));
  pair.frame.left.colRange(0, 12).copyTo(pair.frame.right.colRange(468, 480));  // (periodic)
  pair.frame.calibration = &pair.calib;
  StereoInput in;
  in.frame = &pair.frame;
  const FeatureSet grid = GridFeatures(150, 450, 30, 170, 35);

  FeatureSet unique = grid;
  Make<StereoMatcher>("block_matching")->Match(in, &unique);
  for (const Feature& f : unique.features) {
    EXPECT_FALSE(f.has_right) << f.left << " d=" << f.disparity_px;
  }

  ParamValues no_checks;
  no_checks.Set("uniqueness_ratio", 1.0);
  no_checks.Set("lr_check", false);
  FeatureSet first = grid;
  Make<StereoMatcher>("block_matching", no_checks)->Match(in, &first);
  for (const Feature& f : first.features) {
    ASSERT_TRUE(f.has_right) << f.left;
    // The block sits at the rounded left pixel; the sub-pixel fit moves it by under half a pixel.
    EXPECT_NEAR(f.disparity_px, 112 + (f.left.x - std::lround(f.left.x)), 0.5) << f.left;
  }
}

TEST(BlockMatching, RejectsInconsistentRange) {
  ParamValues p;
  p.Set("min_disparity_px", int64_t{50});
  p.Set("max_disparity_px", int64_t{10});
  EXPECT_THROW(Make<StereoMatcher>("block_matching", p), std::exception);
}

}  // namespace
}  // namespace stereobench

namespace stereobench {
namespace {

using test::Make;
using test::Registry;

// The constructor refuses what the exported check reports (plugin.h): a plugin created without
// the pipeline loader (a test, another host) cannot run with an even window either.
TEST(BlockMatching, ConstructorAndValidateEntryRefuseAnEvenWindow) {
  ParamValues p;
  p.Set("window_px", int64_t{10});
  const StereobenchPluginInfo* info = Registry().Find(SB_KIND_STEREO, "block_matching");
  ASSERT_NE(info, nullptr);
  const std::vector<ParamProblem> problems =
      ValidateParams(*info, PluginRegistry::WithDefaults(*info, p));
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].param, "window_px");
  EXPECT_EQ(problems[0].message, "expected an odd integer, got 10");
  try {
    Make<StereoMatcher>("block_matching", p);
    ADD_FAILURE() << "block_matching accepted window_px 10";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("block_matching.window_px: expected an odd integer, got "
                                         "10"),
              std::string::npos)
        << e.what();
  }
  p.Set("window_px", int64_t{11});
  EXPECT_TRUE(ValidateParams(*info, PluginRegistry::WithDefaults(*info, p)).empty());
}

}  // namespace
}  // namespace stereobench
