// The feature-map paper's stereo step on rendered frames with their true depth: what descriptor
// matching keeps, what block matching recovers, whether the recovered points are right, and why
// the ratio of the two depends on the scene.
#include "methods_test_util.h"
#include "stereobench/datasets/synthetic.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace stereobench {
namespace {

using methods_test::Create;

// The true disparity f b / z at a left feature, or 0 where the depth is not one surface's: the
// 5x5 pixels around it span more than 3 % in depth (a box's outline against the wall, where
// either side's disparity could be called right), or nothing was hit.
double TrueDisparity(const cv::Mat& depth, cv::Point2f p, double fb) {
  const int x = cvRound(p.x), y = cvRound(p.y);
  float lo = 1e30f, hi = 0;
  for (int dy = -2; dy <= 2; ++dy) {
    for (int dx = -2; dx <= 2; ++dx) {
      const int xx = std::clamp(x + dx, 0, depth.cols - 1),
                yy = std::clamp(y + dy, 0, depth.rows - 1);
      const float z = depth.at<float>(yy, xx);
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
  }
  if (lo <= 0 || hi > 1.03f * lo) return 0;
  return fb / depth.at<float>(std::clamp(y, 0, depth.rows - 1), std::clamp(x, 0, depth.cols - 1));
}

struct StereoCounts {
  int detected = 0;          // left features on one surface (TrueDisparity > 0)
  int fm = 0, fm_right = 0;  // matched by descriptors, and within 1 px of the true disparity
  int bm = 0, bm_right = 0;  // recovered by block matching, and right
  // Left features the descriptors left unmatched although the right image has a keypoint within
  // 2 px of the true right position.
  int unmatched_detected_right = 0;
  double fm_error_px = 0, bm_error_px = 0;  // sums of |disparity error| over the right answers
};

// Kim & Kim's stereo step on five frames of a straight run (ORB 1500, the pipelines' count before
// it was raised to the paper's Table 2 order (3200);
// the descriptor match over the whole right image kept on the same row within 1 px with ratio 0.8,
// then an 11 px SAD block match along the row for every feature left unmatched), counted against
// the renderer's depth.
StereoCounts CountStraightRun(uint64_t seed) {
  datasets::SyntheticOptions o = datasets::ScenarioDefaults("straight", seed);
  o.frames = 50;
  const datasets::ScenarioPlan plan = datasets::BuildScenario(o);
  const StereoCalibration calib = datasets::SyntheticCalibration(o);
  const double fb = calib.rectified.fx * calib.rectified.baseline_m;
  datasets::SyntheticRenderer renderer(calib.rectified, o);
  Eigen::Isometry3d left_from_right = Eigen::Isometry3d::Identity();
  left_from_right.translation().x() = o.baseline_m;

  ParamValues orb_params;
  orb_params.Set("n_features", int64_t{1500});
  auto orb = Create<Detector>("orb", orb_params);
  ParamValues row_params;
  row_params.Set("search", std::string("global"));
  row_params.Set("max_row_diff_px", 1.0);
  row_params.Set("ratio", 0.8);
  auto row = Create<StereoMatcher>("row_descriptor", row_params);
  ParamValues bm_params;
  bm_params.Set("window_px", int64_t{11});
  bm_params.Set("max_disparity_px", int64_t{128});
  bm_params.Set("cost", std::string("sad"));
  auto bm = Create<StereoMatcher>("block_matching", bm_params);

  StereoCounts c;
  for (int k = 0; k < o.frames; k += 10) {
    const Eigen::Isometry3d world_from_left =
        datasets::PlanPoseAt(plan, plan.frame_t_ns[k]) * calib.robot_from_cam;
    StereoFrame frame;
    cv::Mat depth;
    renderer.Render(plan.world, world_from_left, 1.0, 2 * k + 1, &frame.left, &depth);
    renderer.Render(plan.world, world_from_left * left_from_right, 1.0, 2 * k + 2, &frame.right);
    frame.calibration = &calib;
    FeatureSet left, right;
    orb->Detect(frame.left, cv::Mat(), 1500, &left);
    orb->Detect(frame.right, cv::Mat(), 1500, &right);
    StereoInput in;
    in.frame = &frame;
    in.right_features = &right;
    row->Match(in, &left);
    std::vector<bool> by_descriptor(left.size());
    for (size_t i = 0; i < left.size(); ++i) by_descriptor[i] = left.features[i].has_right;
    bm->Match(in, &left);

    for (size_t i = 0; i < left.size(); ++i) {
      const Feature& f = left.features[i];
      const double d = TrueDisparity(depth, f.left, fb);
      if (d <= 0) continue;
      ++c.detected;
      if (!by_descriptor[i]) {
        const cv::Point2f true_right(f.left.x - static_cast<float>(d), f.left.y);
        for (const Feature& r : right.features) {
          if (cv::norm(r.left - true_right) <= 2.0) {
            ++c.unmatched_detected_right;
            break;
          }
        }
      }
      if (!f.has_right) continue;
      const double error = std::abs(f.disparity_px - d);
      const bool right_answer = error <= 1.0;
      if (by_descriptor[i]) {
        ++c.fm;
        c.fm_right += right_answer;
        if (right_answer) c.fm_error_px += error;
      } else {
        ++c.bm;
        c.bm_right += right_answer;
        if (right_answer) c.bm_error_px += error;
      }
    }
  }
  return c;
}

// Kim & Kim: "the reduction of the feature points occurs after the step of feature matching ...
// the corresponding points of unmatched features are calculated by block matching". Per seed (the
// paper's experiments), 1500 features in each of five frames; measured:
// - Descriptor matching pairs 49-58 % of the features on one surface, 84-86 % of them within 1 px
//   of the true disparity. The rest are mostly 1-3 px off: the keypoints of coarse pyramid levels
//   lie on that level's pixel grid (1.2^7 = 3.6 px apart at the eighth), beyond what the sub-pixel
//   refinement corrects; about 1 % of the matches are off by more than 3 px.
// - Of the features it leaves unmatched, 79-84 % have a right keypoint within 2 px of the true
//   place: the detection is there, but its descriptor does not match. (OpenCV's ORB run directly
//   on these frames finds a right keypoint within 2 px for 91 % of all features but at the same
//   pyramid level for 51 %, and the best descriptor match is elsewhere for a quarter.) Block
//   matching compares pixels along the row and needs no right detection.
// - Block matching recovers 2480-3198 more, 95.6-99.0 % of them right, at 0.09-0.11 px mean
//   error (its sub-pixel fit; descriptor matches 0.08-0.10 px). Most of its misses lie within its
//   11 px block of a depth edge, where the block straddles two surfaces: counting only features
//   whose whole block is on one surface, 96.9-100 % are right.
// - Together they cover 92-98 % of the features, and the right points grow 1.77-2.04x.
// The margins below sit under the lowest seed. The paper's 6-7x and KITTI 06's 3.5x
// (FeatureMapPaperRelationsOnKitti06) come from scenes where descriptor matching keeps a smaller
// share (a quarter on KITTI); the gain is about 1 / that share, so it is the scene's, not the
// method's.
TEST(FeatureMapPaperStereo, BlockMatchingRecoversCorrectPointsOnStraightRuns) {
  for (uint64_t seed : {1, 2, 3, 4, 5}) {
    const StereoCounts c = CountStraightRun(seed);
    const int unmatched = c.detected - c.fm;
    std::printf(
        "seed %d: %d features on one surface; descriptor matching %d (%d right, %.2f px), "
        "unmatched %d (%d with a right keypoint at the true place); block matching adds %d (%d "
        "right, %.2f px); right points %.2fx\n",
        static_cast<int>(seed), c.detected, c.fm, c.fm_right, c.fm_error_px / c.fm_right, unmatched,
        c.unmatched_detected_right, c.bm, c.bm_right, c.bm_error_px / c.bm_right,
        static_cast<double>(c.fm_right + c.bm_right) / c.fm_right);
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_GE(c.fm, 0.4 * c.detected);
    EXPECT_GE(c.fm_right, 0.8 * c.fm);
    EXPECT_GE(c.bm_right, 0.93 * c.bm);
    EXPECT_LE(c.bm_error_px, 0.2 * c.bm_right);
    EXPECT_GE(c.fm + c.bm, 0.88 * c.detected);
    EXPECT_GE(c.fm_right + c.bm_right, 1.5 * c.fm_right);
  }
}

}  // namespace
}  // namespace stereobench
