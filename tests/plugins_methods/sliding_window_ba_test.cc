// sliding_window_ba on a synthetic point cloud seen by a rectified stereo pair with KITTI-like
// optics (1241x376, f 718 px, baseline 0.54 m) along a known trajectory (1 m and 2 degrees of
// yaw a frame), with pixel noise and a known fraction of tracking outliers per frame.
#include "methods_test_util.h"
#include "tests/common/geometry.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <vector>

namespace stereobench {
namespace {

using test::RotationErrorDeg;

using methods_test::Create;

StereoCalibration WindowCalibration() {
  StereoCalibration c;
  c.rectified.fx = 718;
  c.rectified.fy = 718;
  c.rectified.cx = 607;
  c.rectified.cy = 185;
  c.rectified.baseline_m = 0.54;
  c.rectified.width = 1241;
  c.rectified.height = 376;
  return c;
}

// Camera k of the trajectory: forward (camera z) 1 m a frame while turning 2 degrees a frame
// about the camera's y axis, with a slight pitch oscillation.
Eigen::Isometry3d WorldFromCam(int k) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  double yaw = 0;
  for (int i = 0; i < k; ++i) {
    p += Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) * Eigen::Vector3d(0, 0, 1.0);
    yaw += 2.0 * M_PI / 180;
  }
  t.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(0.01 * std::sin(k), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = p;
  return t;
}

struct Scene {
  std::vector<Eigen::Vector3d> points;  // world
  std::vector<FeatureSet> frames;
  std::vector<int> outliers;  // per frame
};

// Features of `frames` frames: every visible point with its stereo pair (pixel noise
// `noise_px`), the host's triangulation of it, and ids that continue while the point stays
// visible. In each frame after the first, a fraction `outliers` of the tracked features is moved
// 5-40 px (a tracker that locked onto another corner), consistently in both images.
Scene MakeScene(int frames, double outliers, double noise_px, uint32_t seed) {
  const StereoCalibration calib = WindowCalibration();
  const PinholeStereo& k = calib.rectified;
  Scene s;
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> ux(-25, 25), uy(-4, 2), uz(3, 70), u01(0, 1);
  std::uniform_real_distribution<double> jump(5, 40), sign(-1, 1);
  std::normal_distribution<double> noise(0, noise_px);
  for (int i = 0; i < 1500; ++i) s.points.emplace_back(ux(gen), uy(gen), uz(gen));
  std::vector<char> seen_before(s.points.size(), 0);
  // A feature whose track jumped is lost afterwards: the point comes back as a new feature.
  std::vector<int64_t> id(s.points.size());
  for (size_t i = 0; i < id.size(); ++i) id[i] = static_cast<int64_t>(i);
  int64_t next_id = static_cast<int64_t>(s.points.size());
  for (int f = 0; f < frames; ++f) {
    const Eigen::Isometry3d cam_from_world = WorldFromCam(f).inverse();
    FeatureSet set;
    std::vector<char> seen(s.points.size(), 0);
    int n_out = 0;
    for (size_t i = 0; i < s.points.size(); ++i) {
      const Eigen::Vector3d p = cam_from_world * s.points[i];
      if (p.z() < 1.0) continue;
      double ul = k.fx * p.x() / p.z() + k.cx, v = k.fy * p.y() / p.z() + k.cy;
      const double d = k.fx * k.baseline_m / p.z();
      if (ul < 0 || ul >= k.width || v < 0 || v >= k.height || ul - d < 0) continue;
      seen[i] = 1;
      Feature ft;
      ft.id = id[i];
      ft.tracked = seen_before[i] != 0;
      ft.track_length = ft.tracked ? 1 : 0;
      ft.origin = ft.tracked ? FeatureOrigin::kTracked : FeatureOrigin::kDetected;
      if (ft.tracked && u01(gen) < outliers) {
        ul += (sign(gen) > 0 ? 1 : -1) * jump(gen);
        v += (sign(gen) > 0 ? 1 : -1) * jump(gen);
        ++n_out;
        seen[i] = 0;
        id[i] = next_id++;
      }
      ft.left =
          cv::Point2f(static_cast<float>(ul + noise(gen)), static_cast<float>(v + noise(gen)));
      ft.right = cv::Point2f(static_cast<float>(ul - d + noise(gen)), ft.left.y);
      ft.has_right = true;
      ft.disparity_px = ft.left.x - ft.right.x;
      if (ft.disparity_px > 0.1f) {
        const double z = k.fx * k.baseline_m / ft.disparity_px;
        ft.cam_point =
            Eigen::Vector3d((ft.left.x - k.cx) * z / k.fx, (ft.left.y - k.cy) * z / k.fy, z);
        ft.has_point = true;
      }
      set.features.push_back(ft);
    }
    seen_before = seen;
    s.frames.push_back(std::move(set));
    s.outliers.push_back(n_out);
  }
  return s;
}

struct RunResult {
  std::vector<MotionEstimate> estimates;  // one per frame (the first is invalid)
  Eigen::Isometry3d world_from_last = Eigen::Isometry3d::Identity();  // chained estimates
};

// Feeds the scene frame by frame as the host does, with the constant-velocity prior (the
// previous estimate; none on the first two frames).
RunResult RunEstimator(const Scene& s, const ParamValues& params) {
  const StereoCalibration calib = WindowCalibration();
  StereoFrame frame;
  frame.calibration = &calib;
  auto est = Create<Estimator>("sliding_window_ba", params);
  RunResult r;
  FeatureSet empty;
  std::optional<Eigen::Isometry3d> prior;
  for (size_t f = 0; f < s.frames.size(); ++f) {
    EstimatorInput in;
    in.frame = &frame;
    in.prev = f == 0 ? &empty : &s.frames[f - 1];
    in.cur = &s.frames[f];
    in.cam_prev_from_cam_cur_prior = prior;
    const MotionEstimate m = est->Estimate(in);
    r.estimates.push_back(m);
    if (f > 0 && m.valid) {
      r.world_from_last = r.world_from_last * m.cam_prev_from_cam_cur;
      prior = m.cam_prev_from_cam_cur;
    }
  }
  return r;
}

// Every frame's motion recovered from 20 % outliers: rotation within 0.05 degrees and
// translation within 2 cm of the truth per frame (0.3 px noise), the outliers rejected (inliers
// between the clean count minus a few and the clean count plus the outliers that landed near
// their true pixel), and the chained pose of the last frame within 10 cm of the truth after 11 m.
TEST(SlidingWindowBa, RecoversAKnownMotionWith20PercentOutliers) {
  const Scene s = MakeScene(12, 0.2, 0.3, 3);
  const RunResult r = RunEstimator(s, ParamValues{});
  ASSERT_EQ(r.estimates.size(), s.frames.size());
  EXPECT_FALSE(r.estimates[0].valid);
  for (size_t f = 1; f < s.frames.size(); ++f) {
    const MotionEstimate& m = r.estimates[f];
    ASSERT_TRUE(m.valid) << "frame " << f << ": " << m.reason;
    const Eigen::Isometry3d truth = WorldFromCam(f - 1).inverse() * WorldFromCam(f);
    EXPECT_LT(RotationErrorDeg(m.cam_prev_from_cam_cur, truth), 0.05) << "frame " << f;
    EXPECT_LT((m.cam_prev_from_cam_cur.translation() - truth.translation()).norm(), 0.02)
        << "frame " << f;
    const int clean = m.used - s.outliers[f];
    EXPECT_GE(m.inliers, 0.98 * clean) << "frame " << f;
    EXPECT_LE(m.inliers, clean + s.outliers[f] / 10 + 3) << "frame " << f;
    EXPECT_TRUE(m.has_covariance);
  }
  const Eigen::Isometry3d truth_last = WorldFromCam(0).inverse() * WorldFromCam(11);
  EXPECT_LT((r.world_from_last.translation() - truth_last.translation()).norm(), 0.10);
  EXPECT_LT(RotationErrorDeg(r.world_from_last, truth_last), 0.2);
}

// The window adjustment is what gives the accuracy: with 0.5 px of noise (a far point's disparity
// noise is then a large depth error that motion-only estimation inherits), the chained pose after
// 19 frames (19 m, 38 degrees of turn) drifts much less with a window of 5 frames than motion-only
// (window_frames: 1), in every one of four scenes. Measured: 0.282 m against 0.023 m summed.
TEST(SlidingWindowBa, WindowAdjustmentReducesDrift) {
  double drift[2] = {0, 0};
  int better = 0;
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    const Scene s = MakeScene(20, 0.1, 0.5, 10 + seed);
    const Eigen::Isometry3d truth = WorldFromCam(0).inverse() * WorldFromCam(19);
    double e[2];
    for (int windowed = 0; windowed < 2; ++windowed) {
      ParamValues p;
      p.Set("window_frames", static_cast<int64_t>(windowed ? 5 : 1));
      const RunResult r = RunEstimator(s, p);
      for (size_t f = 1; f < r.estimates.size(); ++f) {
        ASSERT_TRUE(r.estimates[f].valid) << "frame " << f << ": " << r.estimates[f].reason;
      }
      e[windowed] = (r.world_from_last.translation() - truth.translation()).norm();
      drift[windowed] += e[windowed];
    }
    better += e[1] < e[0] ? 1 : 0;
  }
  EXPECT_LT(drift[1], 0.3 * drift[0]) << "motion-only " << drift[0] << " m, window " << drift[1];
  EXPECT_EQ(better, 4);
}

// The hand-written Schur-complement Levenberg-Marquardt solves the same problem as Ceres: the
// chained poses agree to a millimetre.
TEST(SlidingWindowBa, SchurSolverAgreesWithCeres) {
  const Scene s = MakeScene(10, 0.1, 0.5, 21);
  ParamValues schur, ceres;
  ceres.Set("ba_solver", std::string("ceres"));
  ceres.Set("ba_iterations", static_cast<int64_t>(20));
  schur.Set("ba_iterations", static_cast<int64_t>(20));
  const RunResult a = RunEstimator(s, schur);
  const RunResult b = RunEstimator(s, ceres);
  EXPECT_LT((a.world_from_last.translation() - b.world_from_last.translation()).norm(), 1e-3);
  EXPECT_LT(RotationErrorDeg(a.world_from_last, b.world_from_last), 0.01);
  const Eigen::Isometry3d truth = WorldFromCam(0).inverse() * WorldFromCam(9);
  EXPECT_LT((a.world_from_last.translation() - truth.translation()).norm(), 0.1);
}

TEST(SlidingWindowBa, InvalidWithAReason) {
  const StereoCalibration calib = WindowCalibration();
  StereoFrame frame;
  frame.calibration = &calib;
  const Scene s = MakeScene(2, 0.0, 0.3, 5);
  auto est = Create<Estimator>("sliding_window_ba");
  FeatureSet empty;
  EstimatorInput in;
  in.frame = &frame;
  in.prev = &empty;
  in.cur = &s.frames[0];
  const MotionEstimate first = est->Estimate(in);
  EXPECT_FALSE(first.valid);
  EXPECT_NE(first.reason.find("first frame"), std::string::npos) << first.reason;
  // Five tracked features: below min_points = 6.
  FeatureSet few = s.frames[1];
  int kept = 0;
  std::vector<Feature> keep;
  for (const Feature& f : few.features) {
    if (f.tracked && kept < 5) {
      keep.push_back(f);
      ++kept;
    }
  }
  few.features = keep;
  in.prev = &s.frames[0];
  in.cur = &few;
  const MotionEstimate m = est->Estimate(in);
  EXPECT_FALSE(m.valid);
  EXPECT_NE(m.reason.find("too few"), std::string::npos) << m.reason;
  // Every tracked feature moved: no consensus of min_inliers.
  auto est2 = Create<Estimator>("sliding_window_ba");
  in.prev = &empty;
  in.cur = &s.frames[0];
  est2->Estimate(in);
  FeatureSet junk = s.frames[1];
  std::mt19937 gen(4);
  std::uniform_real_distribution<float> px(0, 1241), py(0, 376);
  for (Feature& f : junk.features) {
    f.left = cv::Point2f(px(gen), py(gen));
    f.right = f.left - cv::Point2f(f.disparity_px, 0);
  }
  in.prev = &s.frames[0];
  in.cur = &junk;
  const MotionEstimate bad = est2->Estimate(in);
  EXPECT_FALSE(bad.valid);
  EXPECT_NE(bad.reason.find("RANSAC"), std::string::npos) << bad.reason;
  // A calibration without a baseline is bad input.
  StereoCalibration no_baseline = calib;
  no_baseline.rectified.baseline_m = 0;
  frame.calibration = &no_baseline;
  EXPECT_THROW(est2->Estimate(in), Error);
}

}  // namespace
}  // namespace stereobench
