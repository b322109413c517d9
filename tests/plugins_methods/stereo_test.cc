// The stereo matchers row_descriptor (Kim & Kim) and epipolar_predicted (thesis), on rendered
// image pairs with a known disparity and on constructed features with known answers.
#include "methods_test_util.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace stereobench {
namespace {

using methods_test::Create;
using methods_test::TexturedImage;

StereoCalibration RectifiedCalibration(double fx = 500, double baseline_m = 0.1) {
  StereoCalibration c;
  c.rectified.fx = fx;
  c.rectified.fy = fx;
  c.rectified.cx = 320;
  c.rectified.cy = 240;
  c.rectified.baseline_m = baseline_m;
  c.rectified.width = 640;
  c.rectified.height = 480;
  return c;
}

// A rectified pair of a fronto-parallel textured plane: right = left shifted by `disparity_px`
// columns (x_right = x_left - d) and `row_shift_px` rows.
void PlanePair(int disparity_px, int row_shift_px, cv::Mat* left, cv::Mat* right) {
  const cv::Mat big = TexturedImage(640 + 64, 480 + 16, 11);
  *left = big(cv::Rect(0, 8, 640, 480)).clone();
  *right = big(cv::Rect(disparity_px, 8 + row_shift_px, 640, 480)).clone();
}

struct PairFeatures {
  FeatureSet left, right;
};

PairFeatures DetectOrb(const cv::Mat& left, const cv::Mat& right, int64_t n_levels = 1) {
  ParamValues p;
  p.Set("n_features", int64_t{800});
  // Default single scale: keypoints on integer pixels, exact disparities.
  p.Set("n_levels", n_levels);
  auto orb = Create<Detector>("orb", p);
  PairFeatures f;
  orb->Detect(left, cv::Mat(), 800, &f.left);
  orb->Detect(right, cv::Mat(), 800, &f.right);
  return f;
}

int RunRowDescriptor(const ParamValues& params, const cv::Mat& left, const cv::Mat& right,
                     FeatureSet* matched, int64_t n_levels = 1) {
  PairFeatures f = DetectOrb(left, right, n_levels);
  const StereoCalibration calib = RectifiedCalibration();
  StereoFrame frame;
  frame.left = left;
  frame.right = right;
  frame.calibration = &calib;
  auto matcher = Create<StereoMatcher>("row_descriptor", params);
  StereoInput in;
  in.frame = &frame;
  in.right_features = &f.right;
  matcher->Match(in, &f.left);
  int n = 0;
  for (const Feature& x : f.left.features) n += x.has_right;
  *matched = std::move(f.left);
  return n;
}

TEST(RowDescriptor, MatchesShiftedTextureWithTheKnownDisparity) {
  cv::Mat left, right;
  PlanePair(12, 0, &left, &right);
  FeatureSet out;
  // The keypoints' own disparity (no refinement): exact on an integer shift.
  ParamValues no_refinement;
  no_refinement.Set("subpixel", false);
  const int n = RunRowDescriptor(no_refinement, left, right, &out);
  ASSERT_GT(n, static_cast<int>(out.size()) / 2) << "matched " << n << " of " << out.size();
  int exact = 0;
  for (const Feature& f : out.features) {
    if (!f.has_right) continue;
    EXPECT_EQ(f.origin, FeatureOrigin::kStereoMatched);
    EXPECT_FLOAT_EQ(f.disparity_px, f.left.x - f.right.x);
    EXPECT_LE(std::abs(f.left.y - f.right.y), 1.0f);
    exact += std::abs(f.disparity_px - 12.0f) < 0.01f;
  }
  EXPECT_GE(exact, n * 98 / 100) << exact << " of " << n << " at the true disparity";
}

TEST(RowDescriptor, SubpixelRefinementRecoversAFractionalDisparity) {
  // Right = left shifted by 12.4 px (Lanczos): keypoint disparities are quantised to their
  // pyramid level's grid, the refined ones recover the fraction.
  cv::Mat left, right;
  PlanePair(0, 0, &left, &right);
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, -12.4, 0, 1, 0);
  cv::warpAffine(left, right, shift, left.size(), cv::INTER_LANCZOS4, cv::BORDER_REFLECT);
  double raw_error = 0, refined_error = 0;
  int raw_n = 0, refined_n = 0;
  for (bool refine : {false, true}) {
    ParamValues p;
    p.Set("subpixel", refine);
    FeatureSet out;
    RunRowDescriptor(p, left, right, &out);
    for (const Feature& f : out.features) {
      if (!f.has_right || f.left.x < 40) continue;  // away from the warp's reflected border
      EXPECT_FLOAT_EQ(f.disparity_px, f.left.x - f.right.x);
      (refine ? refined_error : raw_error) += std::abs(f.disparity_px - 12.4);
      ++(refine ? refined_n : raw_n);
    }
  }
  ASSERT_GT(raw_n, 100);
  ASSERT_GT(refined_n, 100);
  // Quantised keypoints are off by 0.4 px or more on average; refined ones by under 0.1 px.
  EXPECT_GT(raw_error / raw_n, 0.3);
  EXPECT_LT(refined_error / refined_n, 0.1);
}

// The kim pipelines' ORB (8 levels, scale 1.2): a level-k keypoint sits on a 1.2^k px grid, so
// a pair's keypoint disparity can be off by 1.8 px and more. Before, the refinement searched
// +-2 px, accepted changes up to 1 px, and a pair it could not refine kept its quantised
// disparity: such points stay at one depth while the camera approaches and dragged ICP against
// the map to 3.15 m of the 4 m synthetic straight run. Now every pair that is kept is refined,
// and a fifth as many are off by more than 0.3 px.
TEST(RowDescriptor, NoPairKeepsAQuantisedDisparityOnAPyramid) {
  cv::Mat left, right;
  PlanePair(0, 0, &left, &right);
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, -12.4, 0, 1, 0);
  cv::warpAffine(left, right, shift, left.size(), cv::INTER_LANCZOS4, cv::BORDER_REFLECT);
  auto off = [&](const ParamValues& p, int* n) {
    FeatureSet out;
    RunRowDescriptor(p, left, right, &out, 8);
    int bad = 0;
    *n = 0;
    for (const Feature& f : out.features) {
      if (!f.has_right || f.left.x < 40) continue;  // away from the warp's reflected border
      ++*n;
      bad += std::abs(f.disparity_px - 12.4) > 0.3;
    }
    return bad;
  };
  int n_now = 0, n_before = 0;
  const int bad_now = off(ParamValues{}, &n_now);
  ParamValues before;
  before.Set("subpixel_radius_px", int64_t{2});
  before.Set("max_subpixel_change_px", 1.0);
  before.Set("keep_unrefined", true);
  const int bad_before = off(before, &n_before);
  ASSERT_GT(n_now, 100);
  // Measured: 15 of 563 pairs off by more than 0.3 px now (refined onto a wrong minimum, not
  // quantised), 78 of 564 before.
  EXPECT_LT(bad_now, n_now / 25) << bad_now << " of " << n_now << " pairs off by more than 0.3 px";
  EXPECT_GT(bad_before, 4 * bad_now) << bad_before << " of " << n_before << " before";
  // The wider search refines most pairs the old one gave up on: few are lost.
  EXPECT_GT(n_now, 0.9 * (n_before - bad_before));
}

TEST(RowDescriptor, RejectsPairsOffTheRow) {
  // The right image is also 8 rows lower: the true pairs are off the row. (A descriptor changes
  // little over 2-3 px, so a smaller offset would let neighbouring corners match.)
  cv::Mat left, right;
  PlanePair(12, 8, &left, &right);
  FeatureSet strict, loose;
  const int n_strict = RunRowDescriptor(ParamValues{}, left, right, &strict);
  ParamValues loose_params;
  loose_params.Set("max_row_diff_px", 9.0);
  const int n_loose = RunRowDescriptor(loose_params, left, right, &loose);
  EXPECT_LT(n_strict, static_cast<int>(strict.size()) / 20) << "pairs 8 rows apart matched";
  for (const Feature& f : strict.features) {
    if (f.has_right) {
      EXPECT_LE(std::abs(f.left.y - f.right.y), 1.0f);
    }
  }
  ASSERT_GT(n_loose, static_cast<int>(loose.size()) / 2);
  int true_pairs = 0;
  for (const Feature& f : loose.features) {
    if (f.has_right) {
      true_pairs +=
          std::abs(f.right.y - f.left.y + 8.0f) < 0.01f && std::abs(f.disparity_px - 12.0f) < 0.01f;
    }
  }
  EXPECT_GE(true_pairs, n_loose * 98 / 100);
}

TEST(RowDescriptor, RespectsTheDisparityRange) {
  cv::Mat left, right;
  PlanePair(30, 0, &left, &right);
  ParamValues p;
  p.Set("max_disparity_px", 20.0);  // the true disparity 30 is out of range
  FeatureSet out;
  const int n = RunRowDescriptor(p, left, right, &out);
  EXPECT_LT(n, static_cast<int>(out.size()) / 20);
  for (const Feature& f : out.features) {
    if (f.has_right) {
      EXPECT_LE(f.disparity_px, 20.0f);
    }
  }
}

// Constructed features with hand-made descriptors: known answers for the row band, the
// disparity sign, the ratio test, the cross-check and the L2 path.
Feature At(float x, float y, int row) {
  Feature f;
  f.left = cv::Point2f(x, y);
  f.descriptor_row = row;
  return f;
}

// `rows` random 32-byte (ORB-sized) binary descriptors.
cv::Mat RandomBinaryDescriptors(int rows, uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat d(rows, 32, CV_8U);
  rng.fill(d, cv::RNG::UNIFORM, 0, 256);
  return d;
}

TEST(RowDescriptor, PicksTheSameRowPositiveDisparityCandidate) {
  const cv::Mat d = RandomBinaryDescriptors(4, 5);
  FeatureSet left, right;
  left.features = {At(100, 50, 0), At(400, 300, 1)};
  left.descriptors = d.rowRange(0, 2).clone();
  // Right: an exact copy of left[0]'s descriptor off the row (y 60), another at a negative
  // disparity, and a slightly different one on the row at d = 10 (the answer).
  cv::Mat rd(3, 32, CV_8U);
  d.row(0).copyTo(rd.row(0));
  d.row(0).copyTo(rd.row(1));
  d.row(0).copyTo(rd.row(2));
  rd.at<uchar>(2, 0) ^= 0x1;
  right.features = {At(90, 60, 0), At(110, 50, 1), At(90, 50.5f, 2)};
  right.descriptors = rd;
  // left[1] was matched by an earlier plugin of the chain: it must stay as it is.
  left.features[1].has_right = true;
  left.features[1].right = cv::Point2f(1, 2);
  left.features[1].origin = FeatureOrigin::kBlockMatched;

  // search: row compares left[0] only with the candidates on its row at a positive disparity.
  ParamValues row_search;
  row_search.Set("search", std::string("row"));
  auto matcher = Create<StereoMatcher>("row_descriptor", row_search);
  StereoInput in;
  in.right_features = &right;
  FeatureSet by_row = left;
  matcher->Match(in, &by_row);
  ASSERT_TRUE(by_row.features[0].has_right);
  EXPECT_FLOAT_EQ(by_row.features[0].right.x, 90.0f);
  EXPECT_FLOAT_EQ(by_row.features[0].right.y, 50.5f);
  EXPECT_FLOAT_EQ(by_row.features[0].disparity_px, 10.0f);
  EXPECT_EQ(by_row.features[1].origin, FeatureOrigin::kBlockMatched);
  EXPECT_FLOAT_EQ(by_row.features[1].right.x, 1.0f);

  // search: global (the paper, the default) matches first and filters after: left[0]'s best
  // descriptor match over the whole image is one of the two exact copies (off the row or at a
  // negative disparity), which the row condition then refuses, so left[0] stays unmatched.
  FeatureSet global = left;
  Create<StereoMatcher>("row_descriptor")->Match(in, &global);
  EXPECT_FALSE(global.features[0].has_right);
  EXPECT_EQ(global.features[1].origin, FeatureOrigin::kBlockMatched);
}

TEST(RowDescriptor, GlobalSearchLosesPairsMadeAmbiguousElsewhereInTheImage) {
  // Left A on row 100; right: A's true partner on the row (1 bit off), and a feature 200 rows
  // away whose descriptor is also 1 bit off. Left B on row 300 has a unique partner.
  const cv::Mat d = RandomBinaryDescriptors(2, 9);
  FeatureSet left, right;
  left.features = {At(200, 100, 0), At(300, 300, 1)};
  left.descriptors = d.clone();
  cv::Mat rd(3, 32, CV_8U);
  d.row(0).copyTo(rd.row(0));
  rd.at<uchar>(0, 0) ^= 0x1;
  d.row(0).copyTo(rd.row(1));
  rd.at<uchar>(1, 1) ^= 0x1;
  d.row(1).copyTo(rd.row(2));
  right.features = {At(180, 100, 0), At(150, 300.5f, 1), At(290, 300, 2)};
  right.descriptors = rd;
  auto run = [&](const std::string& search) {
    ParamValues p;
    p.Set("search", search);
    FeatureSet out = left;
    StereoInput in;
    in.right_features = &right;
    Create<StereoMatcher>("row_descriptor", p)->Match(in, &out);
    return out;
  };
  // Global: A's best and second (1 bit each) fail the ratio test 0.8: ambiguous, unmatched.
  // B matches its partner at d = 10 in both searches.
  const FeatureSet global = run("global");
  EXPECT_FALSE(global.features[0].has_right);
  ASSERT_TRUE(global.features[1].has_right);
  EXPECT_FLOAT_EQ(global.features[1].disparity_px, 10.0f);
  // Row: the look-alike is on another row, not a candidate: A matches at d = 20.
  const FeatureSet by_row = run("row");
  ASSERT_TRUE(by_row.features[0].has_right);
  EXPECT_FLOAT_EQ(by_row.features[0].disparity_px, 20.0f);
  ASSERT_TRUE(by_row.features[1].has_right);
  EXPECT_FLOAT_EQ(by_row.features[1].disparity_px, 10.0f);
}

TEST(RowDescriptor, RatioTestAndCrossCheckWithFloatDescriptors) {
  // L2 descriptors: left A = e0, left B = e1; right R1 = e0 (A's), R2 = 0.9 e0 + 0.1 e1.
  cv::Mat ld = cv::Mat::zeros(2, 8, CV_32F), rd = cv::Mat::zeros(2, 8, CV_32F);
  ld.at<float>(0, 0) = 1;
  ld.at<float>(1, 1) = 1;
  rd.at<float>(0, 0) = 1;
  rd.at<float>(1, 0) = 0.9f;
  rd.at<float>(1, 1) = 0.1f;
  auto run = [&](double ratio, bool cross_check) {
    FeatureSet left, right;
    left.features = {At(200, 100, 0), At(210, 100, 1)};
    left.descriptors = ld;
    right.features = {At(180, 100, 0), At(185, 100, 1)};
    right.descriptors = rd;
    ParamValues p;
    p.Set("ratio", ratio);
    p.Set("cross_check", cross_check);
    auto matcher = Create<StereoMatcher>("row_descriptor", p);
    StereoInput in;
    in.right_features = &right;
    matcher->Match(in, &left);
    return left;
  };
  // A: best R1 (0), second R2 (0.14): passes the ratio. B: best R2 (1.27) vs R1 (1.41): ratio
  // 0.9 fails at 0.8.
  FeatureSet a = run(0.8, true);
  EXPECT_TRUE(a.features[0].has_right);
  EXPECT_FLOAT_EQ(a.features[0].right.x, 180.0f);
  EXPECT_FALSE(a.features[1].has_right);
  // Without the ratio test B takes R2, but R2's best left feature is A (|R2 - A| = 0.14 <
  // |R2 - B| = 1.27), so the cross-check refuses it; without the cross-check it stands.
  FeatureSet b = run(1.0, true);
  EXPECT_TRUE(b.features[0].has_right);
  EXPECT_FALSE(b.features[1].has_right);
  FeatureSet c = run(1.0, false);
  EXPECT_TRUE(c.features[0].has_right);
  ASSERT_TRUE(c.features[1].has_right);
  EXPECT_FLOAT_EQ(c.features[1].right.x, 185.0f);
}

TEST(RowDescriptor, ExplainsMissingRightFeaturesAndDescriptors) {
  auto matcher = Create<StereoMatcher>("row_descriptor");
  FeatureSet left;
  left.features = {At(1, 1, -1)};
  StereoInput in;
  EXPECT_THROW(matcher->Match(in, &left), Error);
  FeatureSet right;
  right.features = {At(0, 1, -1)};
  in.right_features = &right;
  EXPECT_THROW(matcher->Match(in, &left), Error);  // no descriptors at all
}

// ---------------------------------------------------------------------------------------------
// epipolar_predicted

FeatureSet Points(const std::vector<cv::Point2f>& pts) {
  FeatureSet s;
  for (const cv::Point2f& p : pts) {
    Feature f;
    f.left = p;
    s.features.push_back(f);
  }
  return s;
}

void RunEpipolar(const ParamValues& p, const StereoCalibration& calib, const FeatureSet& right,
                 FeatureSet* left) {
  auto matcher = Create<StereoMatcher>("epipolar_predicted", p);
  StereoFrame frame;
  frame.calibration = &calib;
  StereoInput in;
  in.frame = &frame;
  in.right_features = &right;
  matcher->Match(in, left);
}

TEST(EpipolarPredicted, ChoosesTheCandidateClosestToThePrediction) {
  const StereoCalibration calib = RectifiedCalibration();
  FeatureSet left = Points({{300, 200}});
  left.features[0].predicted_disparity_px = 20;
  // On the line: d = 10, 19, 30. Off the line by 25 px with the exact disparity: not a candidate.
  const FeatureSet right = Points({{290, 200}, {281, 200}, {270, 200}, {280, 225}});
  RunEpipolar(ParamValues{}, calib, right, &left);
  ASSERT_TRUE(left.features[0].has_right);
  EXPECT_FLOAT_EQ(left.features[0].right.x, 281.0f);
  EXPECT_FLOAT_EQ(left.features[0].disparity_px, 19.0f);
  EXPECT_EQ(left.features[0].origin, FeatureOrigin::kStereoMatched);
}

TEST(EpipolarPredicted, TiesGoToTheLowerDisparity) {
  // d = 21 and d = 19 are equally far from the prediction 20: the thesis takes the lower one.
  const StereoCalibration calib = RectifiedCalibration();
  FeatureSet left = Points({{300, 200}});
  left.features[0].predicted_disparity_px = 20;
  RunEpipolar(ParamValues{}, calib, Points({{279, 200}, {281, 200}}), &left);
  ASSERT_TRUE(left.features[0].has_right);
  EXPECT_FLOAT_EQ(left.features[0].disparity_px, 19.0f);
}

TEST(EpipolarPredicted, EpipolarDistanceBoundsTheCandidates) {
  const StereoCalibration calib = RectifiedCalibration();
  // d = 20 (the prediction) 15 px off the line; d = 17 on it.
  const FeatureSet right = Points({{280, 215}, {283, 200}});
  FeatureSet wide = Points({{300, 200}});
  wide.features[0].predicted_disparity_px = 20;
  FeatureSet narrow = wide;
  RunEpipolar(ParamValues{}, calib, right, &wide);  // thesis: 20 px
  ParamValues p;
  p.Set("max_epipolar_dist_px", 10.0);
  RunEpipolar(p, calib, right, &narrow);
  ASSERT_TRUE(wide.features[0].has_right);
  EXPECT_FLOAT_EQ(wide.features[0].right.x, 280.0f);
  ASSERT_TRUE(narrow.features[0].has_right);
  EXPECT_FLOAT_EQ(narrow.features[0].right.x, 283.0f);
}

TEST(EpipolarPredicted, WindowAndPriorDepth) {
  const StereoCalibration calib = RectifiedCalibration();  // fx * b = 50 px m
  // Own prediction 20, only candidate at d = 35: outside the 10 px window.
  FeatureSet own = Points({{300, 200}});
  own.features[0].predicted_disparity_px = 20;
  RunEpipolar(ParamValues{}, calib, Points({{265, 200}}), &own);
  EXPECT_FALSE(own.features[0].has_right);
  // No own prediction: prior_depth_m = 2.5 gives d = 50 / 2.5 = 20; candidates 5, 21, 40.
  FeatureSet prior = Points({{300, 200}});
  ParamValues far;
  far.Set("prior_depth_m", 2.5);
  RunEpipolar(far, calib, Points({{295, 200}, {279, 200}, {260, 200}}), &prior);
  ASSERT_TRUE(prior.features[0].has_right);
  EXPECT_FLOAT_EQ(prior.features[0].disparity_px, 21.0f);
  // prior_depth_m = 1.25 gives d = 40.
  FeatureSet near = Points({{300, 200}});
  ParamValues p;
  p.Set("prior_depth_m", 1.25);
  RunEpipolar(p, calib, Points({{295, 200}, {279, 200}, {260, 200}}), &near);
  ASSERT_TRUE(near.features[0].has_right);
  EXPECT_FLOAT_EQ(near.features[0].disparity_px, 40.0f);
}

// The thesis's prediction for features without their own: the scene depth reduced by the
// distance the odometry moved. Starting 5 m from the scene (fx * b = 50 px m: d = 10), the robot
// moves 1.5 m and then 1.0 m forward: Z = 3.5 m (d = 14.3) and 2.5 m (d = 20). The candidates at
// d = 10, 14, 20 are chosen in turn; a matcher that ignored the odometry would stay at d = 10,
// and one told nothing of the motion (no prior) does.
TEST(EpipolarPredicted, SceneDepthShrinksByTheDistanceMoved) {
  const StereoCalibration calib = RectifiedCalibration();
  ParamValues p;
  p.Set("prior_depth_m", 5.0);
  auto matcher = Create<StereoMatcher>("epipolar_predicted", p);
  auto still = Create<StereoMatcher>("epipolar_predicted", p);
  StereoFrame frame;
  frame.calibration = &calib;
  const FeatureSet right = Points({{290, 200}, {286, 200}, {280, 200}});
  const auto forward = [](double z) {
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    m.translation() = Eigen::Vector3d(0.02, 0.0, z);  // a little sideways too: only z counts
    return m;
  };
  const std::vector<std::optional<Eigen::Isometry3d>> priors = {std::nullopt, forward(1.5),
                                                                forward(1.0)};
  const float expected[3] = {10.0f, 14.0f, 20.0f};
  for (int k = 0; k < 3; ++k) {
    StereoInput in;
    in.frame = &frame;
    in.right_features = &right;
    in.cam_prev_from_cam_cur_prior = priors[k];
    FeatureSet left = Points({{300, 200}});
    matcher->Match(in, &left);
    ASSERT_TRUE(left.features[0].has_right) << "frame " << k;
    EXPECT_FLOAT_EQ(left.features[0].disparity_px, expected[k]) << "frame " << k;
    in.cam_prev_from_cam_cur_prior.reset();
    FeatureSet unmoved = Points({{300, 200}});
    still->Match(in, &unmoved);
    ASSERT_TRUE(unmoved.features[0].has_right);
    EXPECT_FLOAT_EQ(unmoved.features[0].disparity_px, 10.0f) << "frame " << k;
  }
}

// With scene_depth: last_matches the distance moved is taken from the previous frame's measured
// depth (median of its matches) instead of the start prior: a scene at 2 m (d = 25) seen first,
// then 0.5 m forward, predicts Z = 1.5 m (d = 33.3) although the prior said 10 m.
TEST(EpipolarPredicted, SceneDepthFromTheLastMatches) {
  const StereoCalibration calib = RectifiedCalibration();
  ParamValues p;
  p.Set("prior_depth_m", 10.0);
  p.Set("scene_depth", std::string("last_matches"));
  auto matcher = Create<StereoMatcher>("epipolar_predicted", p);
  StereoFrame frame;
  frame.calibration = &calib;
  StereoInput in;
  in.frame = &frame;
  // Frame 1: three features with their own predictions at d = 25 (depth 2 m).
  FeatureSet first = Points({{300, 200}, {320, 220}, {340, 240}});
  for (Feature& f : first.features) f.predicted_disparity_px = 25;
  const FeatureSet right1 = Points({{275, 200}, {295, 220}, {315, 240}});
  in.right_features = &right1;
  matcher->Match(in, &first);
  for (const Feature& f : first.features) ASSERT_TRUE(f.has_right);
  // Frame 2: 0.5 m forward; a new feature chooses d = 33 over 5 (the 10 m prior) and 25.
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.translation().z() = 0.5;
  in.cam_prev_from_cam_cur_prior = m;
  const FeatureSet right2 = Points({{295, 200}, {275, 200}, {267, 200}});
  in.right_features = &right2;
  FeatureSet second = Points({{300, 200}});
  matcher->Match(in, &second);
  ASSERT_TRUE(second.features[0].has_right);
  EXPECT_FLOAT_EQ(second.features[0].disparity_px, 33.0f);
}

TEST(EpipolarPredicted, RemovesDuplicatesKeepingTheCloserPrediction) {
  const StereoCalibration calib = RectifiedCalibration();
  // A at x 300 predicts 20, B at x 310 predicts 35; the one right feature at 280 gives A d = 20
  // (error 0) and B d = 30 (error 5): A keeps it, B stays unmatched.
  FeatureSet left = Points({{310, 200}, {300, 200}});
  left.features[0].predicted_disparity_px = 35;
  left.features[1].predicted_disparity_px = 20;
  RunEpipolar(ParamValues{}, calib, Points({{280, 200}}), &left);
  EXPECT_FALSE(left.features[0].has_right);
  ASSERT_TRUE(left.features[1].has_right);
  EXPECT_FLOAT_EQ(left.features[1].disparity_px, 20.0f);
}

TEST(EpipolarPredicted, FollowsANonTrivialFundamentalMatrix) {
  // A raw rig: different intrinsics, the right camera rotated 4 degrees about x and 2 about y.
  StereoCalibration calib = RectifiedCalibration();
  RawStereo raw;
  raw.left.K = cv::Matx33d(520, 0, 310, 0, 515, 245, 0, 0, 1);
  raw.right.K = cv::Matx33d(480, 0, 330, 0, 490, 235, 0, 0, 1);
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(4 * M_PI / 180, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(2 * M_PI / 180, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) raw.R(i, j) = r(i, j);
  const Eigen::Vector3d t(-0.12, 0.01, 0.005);
  raw.T = cv::Vec3d(t.x(), t.y(), t.z());
  calib.raw = raw;

  auto project = [](const cv::Matx33d& k, const Eigen::Vector3d& p) {
    return cv::Point2f(static_cast<float>(k(0, 0) * p.x() / p.z() + k(0, 2)),
                       static_cast<float>(k(1, 1) * p.y() / p.z() + k(1, 2)));
  };
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> ux(-2, 2), uy(-1.5, 1.5), uz(3, 8);
  FeatureSet left;
  FeatureSet right;
  std::vector<int> truth;  // right index of each left feature
  const int n = 40;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p(ux(gen), uy(gen), uz(gen));
    Feature fl;
    fl.left = project(raw.left.K, p);
    Feature fr;
    fr.left = project(raw.right.K, r * p + t);
    fl.predicted_disparity_px = fl.left.x - fr.left.x + 0.4f;  // a good, not exact, prediction
    left.features.push_back(fl);
    right.features.push_back(fr);
  }
  // Shuffle the right features so that index order carries no information.
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), gen);
  FeatureSet shuffled;
  truth.assign(n, -1);
  for (int k = 0; k < n; ++k) {
    shuffled.features.push_back(right.features[order[k]]);
    truth[order[k]] = k;
  }
  ParamValues p;
  p.Set("geometry", std::string("raw"));
  p.Set("max_epipolar_dist_px", 1.0);
  p.Set("min_disparity_px", -1000.0);  // raw disparities need not be positive
  FeatureSet raw_left = left;
  RunEpipolar(p, calib, shuffled, &raw_left);
  int correct = 0;
  for (int i = 0; i < n; ++i) {
    const Feature& f = raw_left.features[i];
    if (f.has_right && f.right == shuffled.features[truth[i]].left) ++correct;
  }
  EXPECT_GE(correct, n * 9 / 10) << correct << " of " << n;

  // The same data under the rectified model (horizontal lines) misses most of them: the
  // rotation moves the right points by tens of rows.
  p.Set("geometry", std::string("rectified"));
  FeatureSet rect_left = left;
  RunEpipolar(p, calib, shuffled, &rect_left);
  int rect_correct = 0;
  for (int i = 0; i < n; ++i) {
    const Feature& f = rect_left.features[i];
    if (f.has_right && f.right == shuffled.features[truth[i]].left) ++rect_correct;
  }
  EXPECT_LT(rect_correct, n / 4);
}

TEST(EpipolarPredicted, RawGeometryNeedsTheRawCalibration) {
  const StereoCalibration calib = RectifiedCalibration();
  ParamValues p;
  p.Set("geometry", std::string("raw"));
  FeatureSet left = Points({{300, 200}});
  EXPECT_THROW(RunEpipolar(p, calib, Points({{280, 200}}), &left), Error);
}

}  // namespace
}  // namespace stereobench
