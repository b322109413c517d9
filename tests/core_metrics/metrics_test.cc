// Metrics on constructed trajectories whose answers are worked out by hand in the comments.
#include "stereobench/host/metrics.h"

#include "stereobench/error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>
#include <vector>

namespace stereobench {
namespace {

constexpr int64_t kFrameNs = 100'000'000;  // 10 Hz

Eigen::Isometry3d Pose(double x, double y, double z, double yaw_rad = 0.0) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).matrix();
  p.translation() << x, y, z;
  return p;
}

std::vector<TimedPose> FromPoses(const std::vector<Eigen::Isometry3d>& poses) {
  std::vector<TimedPose> out;
  for (size_t i = 0; i < poses.size(); ++i) {
    out.push_back(TimedPose{static_cast<int64_t>(i) * kFrameNs, poses[i]});
  }
  return out;
}

// A rigid motion with all three rotation axes involved.
Eigen::Isometry3d SomeRigid() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(0.25, Eigen::Vector3d::UnitX()))
                   .matrix();
  t.translation() << 3.0, -1.5, 0.8;
  return t;
}

// Tetrahedron corners: centred, each at distance sqrt(3) from the centroid, not coplanar.
std::vector<Eigen::Isometry3d> Tetrahedron() {
  return {Pose(1, 1, 1, 0.1), Pose(1, -1, -1, 0.2), Pose(-1, 1, -1, 0.3), Pose(-1, -1, 1, 0.4)};
}

TEST(ErrorStats, EvenCount) {
  const ErrorStats s = ComputeErrorStats({4, 1, 3, 2});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);           // (2 + 3) / 2
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));  // (16 + 1 + 9 + 4) / 4
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // (2.25 + 0.25 + 0.25 + 2.25) / 4
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.max, 4);
}

TEST(ErrorStats, OddCountSignedAndEmpty) {
  const ErrorStats s = ComputeErrorStats({3, -1, 2});
  EXPECT_DOUBLE_EQ(s.median, 2);
  EXPECT_DOUBLE_EQ(s.mean, 4.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.min, -1);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(14.0 / 3.0));
  const ErrorStats e = ComputeErrorStats({});
  EXPECT_EQ(e.count, 0u);
  EXPECT_TRUE(std::isnan(e.rmse));
  EXPECT_TRUE(std::isnan(e.median));
}

TEST(CountStats, MeanMinMax) {
  const CountStats c = ComputeCountStats({480, 456, 511, 420, 387});
  EXPECT_DOUBLE_EQ(c.mean, 450.8);
  EXPECT_DOUBLE_EQ(c.min, 387);
  EXPECT_DOUBLE_EQ(c.max, 511);
  EXPECT_DOUBLE_EQ(c.sum, 2254);
  EXPECT_EQ(c.count, 5u);
}

TEST(Association, MissingAndUnmatchedPoses) {
  const int64_t ms = 1'000'000;
  std::vector<TimedPose> gt, est;
  for (int64_t t : {0, 100, 200, 300, 400}) gt.push_back(TimedPose{t * ms, Pose(t, 0, 0)});
  // 5 ms and 10 ms (the limit, inclusive) off match; 30 ms off and 1000 ms do not.
  for (int64_t t : {5, 210, 330, 402, 1000}) est.push_back(TimedPose{t * ms, Pose(t, 0, 0)});
  const Association a = AssociateByTime(gt, est);
  ASSERT_EQ(a.pairs.size(), 3u);
  EXPECT_EQ(a.pairs[0], std::make_pair(size_t{0}, size_t{0}));
  EXPECT_EQ(a.pairs[1], std::make_pair(size_t{2}, size_t{1}));
  EXPECT_EQ(a.pairs[2], std::make_pair(size_t{4}, size_t{3}));
  EXPECT_EQ(a.unmatched_gt, 2u);   // 100 and 300 ms
  EXPECT_EQ(a.unmatched_est, 2u);  // 330 and 1000 ms
  // A tighter limit drops the 10 ms pair.
  EXPECT_EQ(AssociateByTime(gt, est, 9 * ms).pairs.size(), 2u);
  EXPECT_THROW(AssociateByTime(gt, est, -1), Error);
}

TEST(Association, EachPoseUsedOnceClosestFirst) {
  const int64_t ms = 1'000'000;
  // gt at 0 and 10 ms, est at 4 and 6 ms: all four pairs are within 10 ms; the closest-first
  // rule pairs 0-4 and 10-6 (|dt| = 4 each), where nearest-neighbour per estimate would give gt 0
  // to both.
  const std::vector<TimedPose> gt = {{0, Pose(0, 0, 0)}, {10 * ms, Pose(1, 0, 0)}};
  const std::vector<TimedPose> est = {{6 * ms, Pose(1, 0, 0)}, {4 * ms, Pose(0, 0, 0)}};
  const Association a = AssociateByTime(gt, est);
  ASSERT_EQ(a.pairs.size(), 2u);
  EXPECT_EQ(a.pairs[0], std::make_pair(size_t{0}, size_t{1}));
  EXPECT_EQ(a.pairs[1], std::make_pair(size_t{1}, size_t{0}));
  EXPECT_EQ(a.unmatched_gt + a.unmatched_est, 0u);
}

TEST(Ate, NoAlignmentConstantOffset) {
  std::vector<Eigen::Isometry3d> gt, est;
  for (int i = 0; i < 5; ++i) {
    gt.push_back(Pose(i, 0, 0));
    est.push_back(Pose(i, 0.1 * (i % 2 ? 1 : -1), 0.2));  // |e| = sqrt(0.01 + 0.04)
  }
  AteOptions o;
  o.alignment = Alignment::kNone;
  const AteResult r = ComputeAte(FromPoses(gt), FromPoses(est), o);
  EXPECT_EQ(r.matched, 5u);
  EXPECT_NEAR(r.translation_m.rmse, std::sqrt(0.05), 1e-12);
  EXPECT_NEAR(r.translation_m.std, 0.0, 1e-12);
  EXPECT_NEAR(r.rotation_deg.max, 0.0, 1e-9);
}

TEST(Ate, FirstPoseAlignmentRemovesRigidOffsetKeepsResiduals) {
  const Eigen::Isometry3d t = SomeRigid();
  std::vector<Eigen::Isometry3d> gt, est;
  // Residuals in the gt frame: 0, 0.3, 0.4 m (the first pose has none: it is the anchor).
  const double residual[] = {0.0, 0.3, 0.4};
  for (int i = 0; i < 3; ++i) {
    const Eigen::Isometry3d g = Pose(2 * i, i, 0, 0.2 * i);
    gt.push_back(g);
    est.push_back(t * Pose(2 * i, i + residual[i], 0, 0.2 * i));
  }
  AteOptions o;
  o.alignment = Alignment::kFirstPose;
  const AteResult r = ComputeAte(FromPoses(gt), FromPoses(est), o);
  EXPECT_NEAR(r.translation_m.max, 0.4, 1e-12);
  EXPECT_NEAR(r.translation_m.min, 0.0, 1e-12);
  EXPECT_NEAR(r.translation_m.rmse, std::sqrt((0.09 + 0.16) / 3.0), 1e-12);
  EXPECT_NEAR(r.rotation_deg.max, 0.0, 1e-9);
  EXPECT_TRUE(r.transform.gt_from_est.isApprox(t.inverse(), 1e-12));
  // Without alignment the rigid offset dominates.
  o.alignment = Alignment::kNone;
  EXPECT_GT(ComputeAte(FromPoses(gt), FromPoses(est), o).translation_m.min, 1.0);
}

TEST(Ate, Se3RecoversRigidMotionExactly) {
  const Eigen::Isometry3d t = SomeRigid();
  std::vector<Eigen::Isometry3d> gt = Tetrahedron(), est;
  for (const auto& g : gt) est.push_back(t * g);
  const AteResult r = ComputeAte(FromPoses(gt), FromPoses(est));  // default: SE(3)
  EXPECT_EQ(r.alignment, Alignment::kSE3);
  EXPECT_NEAR(r.translation_m.max, 0.0, 1e-9);
  EXPECT_NEAR(r.rotation_deg.max, 0.0, 1e-6);
  EXPECT_DOUBLE_EQ(r.transform.scale, 1.0);
  EXPECT_TRUE(r.transform.gt_from_est.isApprox(t.inverse(), 1e-9));
}

TEST(Ate, Se3KnownRadialResiduals) {
  // est = T * (gt pushed 0.1 m radially outwards). The cross-covariance stays symmetric positive
  // definite, so the optimal rotation is T^-1 exactly and every residual is 0.1 m.
  const Eigen::Isometry3d t = SomeRigid();
  std::vector<Eigen::Isometry3d> gt = Tetrahedron(), est;
  for (const auto& g : gt) {
    Eigen::Isometry3d e = g;
    e.translation() *= 1.0 + 0.1 / std::sqrt(3.0);
    est.push_back(t * e);
  }
  const AteResult se3 = ComputeAte(FromPoses(gt), FromPoses(est));
  EXPECT_NEAR(se3.translation_m.rmse, 0.1, 1e-9);
  EXPECT_NEAR(se3.translation_m.min, 0.1, 1e-9);
  EXPECT_NEAR(se3.translation_m.max, 0.1, 1e-9);
  // Sim(3) explains the radial push as a scale and removes it.
  AteOptions o;
  o.alignment = Alignment::kSim3;
  const AteResult sim3 = ComputeAte(FromPoses(gt), FromPoses(est), o);
  EXPECT_NEAR(sim3.translation_m.max, 0.0, 1e-9);
  EXPECT_NEAR(sim3.transform.scale, 1.0 / (1.0 + 0.1 / std::sqrt(3.0)), 1e-12);
}

TEST(Ate, Se3OnAStraightLineTakesTheRollFromTheOrientations) {
  // A straight drive: the positions cannot tell a roll about the line from none (Umeyama's
  // cross-covariance has rank 1, and the roll it returns is arbitrary: 180 deg on real runs).
  // The estimate has the true positions and a constant 20 deg roll, which a rigid alignment
  // removes entirely once the orientations decide the roll.
  std::vector<Eigen::Isometry3d> gt, est;
  for (int i = 0; i < 50; ++i) {
    gt.push_back(Pose(0.04 * i, 0, 0));
    Eigen::Isometry3d e = gt.back();
    e.linear() = Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
    est.push_back(e);
  }
  const AteResult r = ComputeAte(FromPoses(gt), FromPoses(est), AteOptions{});
  EXPECT_LT(r.translation_m.rmse, 1e-9);
  EXPECT_LT(r.rotation_deg.max, 1e-6);
}

TEST(Ate, Sim3RecoversScale) {
  // est = s * R * gt + t exactly (positions), R applied to orientations: Sim(3) alignment maps
  // est back with scale 1 / s and leaves no error.
  const double s = 2.5;
  const Eigen::Isometry3d t = SomeRigid();
  std::vector<Eigen::Isometry3d> gt = Tetrahedron(), est;
  gt.push_back(Pose(0.3, 2.0, -0.5, 1.0));
  for (const auto& g : gt) {
    Eigen::Isometry3d e;
    e.linear() = t.linear() * g.linear();
    e.translation() = s * (t.linear() * g.translation()) + t.translation();
    est.push_back(e);
  }
  AteOptions o;
  o.alignment = Alignment::kSim3;
  const AteResult r = ComputeAte(FromPoses(gt), FromPoses(est), o);
  EXPECT_NEAR(r.transform.scale, 1.0 / s, 1e-12);
  EXPECT_NEAR(r.translation_m.max, 0.0, 1e-9);
  EXPECT_NEAR(r.rotation_deg.max, 0.0, 1e-6);
  // SE(3) cannot absorb the scale.
  o.alignment = Alignment::kSE3;
  EXPECT_GT(ComputeAte(FromPoses(gt), FromPoses(est), o).translation_m.rmse, 0.5);
}

TEST(Ate, Se2AlignsPlanarMotionButNotHeight) {
  // est = planar rigid (yaw 30 deg, x 1, y 2) of gt, lifted by 0.5 m: SE(2) removes the planar
  // part only, so every error is the 0.5 m height.
  const Eigen::Isometry3d planar = Pose(1, 2, 0, M_PI / 6);
  std::vector<Eigen::Isometry3d> gt, est;
  for (int i = 0; i < 6; ++i) {
    const Eigen::Isometry3d g = Pose(i, 0.2 * i * i, 0, 0.1 * i);
    gt.push_back(g);
    Eigen::Isometry3d e = planar * g;
    e.translation().z() += 0.5;
    est.push_back(e);
  }
  AteOptions o;
  o.alignment = Alignment::kSE2;
  const AteResult r = ComputeAte(FromPoses(gt), FromPoses(est), o);
  EXPECT_NEAR(r.translation_m.min, 0.5, 1e-9);
  EXPECT_NEAR(r.translation_m.max, 0.5, 1e-9);
  EXPECT_NEAR(r.rotation_deg.max, 0.0, 1e-6);
  EXPECT_NEAR(r.transform.gt_from_est.translation().z(), 0.0, 0.0);
  // SE(3) also removes the height.
  o.alignment = Alignment::kSE3;
  EXPECT_NEAR(ComputeAte(FromPoses(gt), FromPoses(est), o).translation_m.max, 0.0, 1e-9);
}

TEST(Ate, ErrorsNameTheProblem) {
  const std::vector<TimedPose> gt = {{0, Pose(0, 0, 0)}, {kFrameNs, Pose(1, 0, 0)}};
  const std::vector<TimedPose> far = {{100 * kFrameNs, Pose(0, 0, 0)}};
  try {
    ComputeAte(gt, far);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInput);
    EXPECT_NE(std::string(e.what()).find("no estimate pose lies within"), std::string::npos);
  }
  // Two poses are too few for SE(3).
  EXPECT_THROW(ComputeAte(gt, gt), Error);
  EXPECT_THROW(ParseAlignment("similarity"), Error);
  EXPECT_EQ(ParseAlignment("SIM3"), Alignment::kSim3);
}

TEST(Rpe, FrameDeltaScaleError) {
  // gt advances 1 m per frame along x, est 1.1 m: every one-frame error is 0.1 m; over two
  // frames 0.2 m.
  std::vector<Eigen::Isometry3d> gt, est;
  for (int i = 0; i < 10; ++i) {
    gt.push_back(Pose(i, 0, 0));
    est.push_back(Pose(1.1 * i, 0, 0));
  }
  RpeOptions o;
  RpeResult r = ComputeRpe(FromPoses(gt), FromPoses(est), o);
  EXPECT_EQ(r.pairs, 9u);
  EXPECT_NEAR(r.translation_m.rmse, 0.1, 1e-12);
  EXPECT_NEAR(r.rotation_deg.max, 0.0, 1e-9);
  o.delta = 2;
  r = ComputeRpe(FromPoses(gt), FromPoses(est), o);
  EXPECT_EQ(r.pairs, 8u);
  EXPECT_NEAR(r.translation_m.mean, 0.2, 1e-12);
  o.all_pairs = false;  // (0,2), (2,4), (4,6), (6,8)
  EXPECT_EQ(ComputeRpe(FromPoses(gt), FromPoses(est), o).pairs, 4u);
  // A scale correction of 1 / 1.1 removes the error.
  o.all_pairs = true;
  o.est_scale = 1.0 / 1.1;
  EXPECT_NEAR(ComputeRpe(FromPoses(gt), FromPoses(est), o).translation_m.max, 0.0, 1e-12);
}

TEST(Rpe, FrameDeltaYawRateError) {
  // Same positions, est turns 1 degree more per frame: rotation RPE is 1 degree per frame.
  std::vector<Eigen::Isometry3d> gt, est;
  for (int i = 0; i < 6; ++i) {
    gt.push_back(Pose(0, 0, 0, 0.0));
    est.push_back(Pose(0, 0, 0, i * M_PI / 180.0));
  }
  const RpeResult r = ComputeRpe(FromPoses(gt), FromPoses(est));
  EXPECT_NEAR(r.rotation_deg.min, 1.0, 1e-9);
  EXPECT_NEAR(r.rotation_deg.max, 1.0, 1e-9);
  EXPECT_NEAR(r.translation_m.max, 0.0, 1e-12);
}

TEST(Rpe, DistanceDelta) {
  // gt steps 0.4 m: the first j with >= 1 m travelled from i is i + 3 (1.2 m). est = 1.1 x gt,
  // so each error is 0.1 x 1.2 = 0.12 m.
  std::vector<Eigen::Isometry3d> gt, est;
  for (int i = 0; i < 10; ++i) {
    gt.push_back(Pose(0.4 * i, 0, 0));
    est.push_back(Pose(0.44 * i, 0, 0));
  }
  RpeOptions o;
  o.unit = RpeDeltaUnit::kMeters;
  o.delta = 1.0;
  RpeResult r = ComputeRpe(FromPoses(gt), FromPoses(est), o);
  EXPECT_EQ(r.pairs, 7u);  // i = 0..6
  EXPECT_NEAR(r.translation_m.min, 0.12, 1e-12);
  EXPECT_NEAR(r.translation_m.max, 0.12, 1e-12);
  o.all_pairs = false;  // (0,3), (3,6), (6,9)
  EXPECT_EQ(ComputeRpe(FromPoses(gt), FromPoses(est), o).pairs, 3u);
  o.delta = 100.0;  // longer than the path: no pairs, NaN stats, no exception
  r = ComputeRpe(FromPoses(gt), FromPoses(est), o);
  EXPECT_EQ(r.pairs, 0u);
  EXPECT_TRUE(std::isnan(r.translation_m.rmse));
  o.delta = -1;
  EXPECT_THROW(ComputeRpe(FromPoses(gt), FromPoses(est), o), Error);
}

// KITTI camera convention: forward is +z. gt moves 1 m per frame along z for 41 frames (40 m).
std::vector<Eigen::Isometry3d> KittiStraightGt() {
  std::vector<Eigen::Isometry3d> gt;
  for (int i = 0; i <= 40; ++i) gt.push_back(Pose(0, 0, i));
  return gt;
}

TEST(KittiDrift, ConstantScaleError) {
  // est = 1.02 x gt. The devkit picks last = the first frame with dist > dist[first] + L, i.e.
  // first + L + 1, so the segment really covers L + 1 m; the error is 0.02 (L + 1) m, divided by
  // the nominal L. L = 10: first in {0, 5, ..., 25} (needs first + 11 <= 40), 6 segments,
  // t_err 0.022; L = 20: first in {0, 5, 10, 15}, 4 segments, t_err 0.021. Mean over all 10
  // segments: (6 x 0.022 + 4 x 0.021) / 10 = 0.0216 = 2.16 %.
  const std::vector<Eigen::Isometry3d> gt = KittiStraightGt();
  std::vector<Eigen::Isometry3d> est;
  for (const auto& g : gt) est.push_back(Pose(0, 0, 1.02 * g.translation().z()));
  KittiDriftOptions o;
  o.lengths_m = {10, 20};
  o.step_frames = 5;
  // The default, the devkit's float arithmetic: 0.22 / 10 and the float sums are float-rounded, so
  // the values hold to float's 7 digits (2.16 % +- ~1e-6), not to 1e-10.
  const KittiDriftResult r = ComputeKittiDrift(FromPoses(gt), FromPoses(est), o);
  ASSERT_EQ(r.segments, 10u);
  EXPECT_NEAR(r.t_err_percent, 2.16, 1e-5);
  EXPECT_NEAR(r.r_err_deg_per_100m, 0.0, 1e-9);
  EXPECT_NEAR(r.path_length_m, 40.0, 1e-12);
  ASSERT_EQ(r.per_length.size(), 2u);
  EXPECT_EQ(r.per_length[0].segments, 6u);
  EXPECT_NEAR(r.per_length[0].t_err_percent, 2.2, 1e-5);
  EXPECT_NEAR(r.per_length[1].t_err_percent, 2.1, 1e-5);
  EXPECT_EQ(r.per_segment[0].last_frame, 11u);
  // In double the hand-worked values hold to rounding.
  o.devkit_float = false;
  const KittiDriftResult d = ComputeKittiDrift(FromPoses(gt), FromPoses(est), o);
  ASSERT_EQ(d.segments, 10u);
  EXPECT_NEAR(d.t_err_percent, 2.16, 1e-10);
  EXPECT_NEAR(d.per_length[0].t_err_percent, 2.2, 1e-10);
  EXPECT_NEAR(d.per_length[1].t_err_percent, 2.1, 1e-10);
  EXPECT_EQ(d.per_segment[0].last_frame, 11u);
}

TEST(KittiDrift, ConstantYawRateError) {
  // Same positions, est heading drifts 0.001 rad per frame about the vertical (camera -y) axis:
  // the segment's rotation error is (L + 1) x 0.001 rad, r_err = (L + 1) 0.001 / L rad/m:
  // 0.0011 (L = 10, 6 segments) and 0.00105 (L = 20, 4 segments), mean 0.00108 rad/m =
  // 0.00108 x 180 / pi x 100 deg/100 m.
  const std::vector<Eigen::Isometry3d> gt = KittiStraightGt();
  std::vector<Eigen::Isometry3d> est;
  for (size_t i = 0; i < gt.size(); ++i) {
    Eigen::Isometry3d e = gt[i];
    e.linear() = Eigen::AngleAxisd(0.001 * i, -Eigen::Vector3d::UnitY()).matrix();
    est.push_back(e);
  }
  KittiDriftOptions o;
  o.lengths_m = {10, 20};
  o.step_frames = 5;
  o.devkit_float = false;
  const double expected = 0.00108 * 180.0 / M_PI * 100.0;
  const KittiDriftResult d = ComputeKittiDrift(FromPoses(gt), FromPoses(est), o);
  ASSERT_EQ(d.segments, 10u);
  EXPECT_NEAR(d.r_err_deg_per_100m, expected, 1e-9);
  // The devkit's float arithmetic: a = b = cos(0.011) is 1 - 6.05e-5 rounded to float's 6e-8
  // steps below 1, which moves the acos by up to ~5e-4 relative (0.1 % bounds it).
  o.devkit_float = true;
  const KittiDriftResult r = ComputeKittiDrift(FromPoses(gt), FromPoses(est), o);
  ASSERT_EQ(r.segments, 10u);
  EXPECT_NEAR(r.r_err_deg_per_100m, expected, 1e-3 * expected);
}

// A rotation of `angle_rad` about a fixed axis with all three components.
Eigen::Matrix3d TiltedRotation(double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()).matrix();
}

// The devkit's steps for given segments, written out in float (evaluate_odometry.cpp): pose_error
// in double (general 4x4 inverses: the devkit does not assume rigid matrices); rotationError's a,
// b, c float, d = 0.5 * (a + b + c - 1.0) with a + b + c in float and the rest in double, acosf;
// translationError in float; r_err / len and t_err / len in float; saveStats' float sums and float
// division by the count.
struct ByHand {
  std::vector<float> r_seg, t_seg;  // rad/m, m/m
  float r_mean = 0.0f, t_mean = 0.0f;
};
ByHand DevkitByHand(const std::vector<Eigen::Matrix4d>& gt, const std::vector<Eigen::Matrix4d>& est,
                    const std::vector<std::pair<int, int>>& segments, float len) {
  ByHand h;
  for (const auto& [first, last] : segments) {
    const Eigen::Matrix4d e = (est[first].inverse() * est[last]).inverse() *  //
                              (gt[first].inverse() * gt[last]);
    const float a = static_cast<float>(e(0, 0));
    const float b = static_cast<float>(e(1, 1));
    const float c = static_cast<float>(e(2, 2));
    const float abc = a + b + c;
    const float d = static_cast<float>(0.5 * (static_cast<double>(abc) - 1.0));
    const float r_err = std::acos(std::max(std::min(d, 1.0f), -1.0f));
    const float dx = static_cast<float>(e(0, 3));
    const float dy = static_cast<float>(e(1, 3));
    const float dz = static_cast<float>(e(2, 3));
    const float t_err = std::sqrt(dx * dx + dy * dy + dz * dz);
    h.r_seg.push_back(r_err / len);
    h.t_seg.push_back(t_err / len);
  }
  float r_sum = 0.0f, t_sum = 0.0f;
  for (size_t k = 0; k < segments.size(); ++k) {
    r_sum += h.r_seg[k];
    t_sum += h.t_seg[k];
  }
  const float num = static_cast<float>(segments.size());
  h.r_mean = r_sum / num;
  h.t_mean = t_sum / num;
  return h;
}

std::vector<TimedPose> FromMatrices(const std::vector<Eigen::Matrix4d>& m) {
  std::vector<TimedPose> out;
  for (size_t i = 0; i < m.size(); ++i) {
    TimedPose p;
    p.t_ns = static_cast<int64_t>(i) * kFrameNs;
    p.pose.matrix() = m[i];
    out.push_back(p);
  }
  return out;
}

// A KITTI file's 7 digits (%e): rotations orthonormal only to ~1e-7.
Eigen::Matrix4d SevenDigits(const Eigen::Matrix4d& m) {
  Eigen::Matrix4d out = m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) {
      char buf[32];
      std::snprintf(buf, sizeof(buf), "%e", m(i, j));
      out(i, j) = std::strtod(buf, nullptr);
    }
  }
  return out;
}

TEST(KittiDrift, DevkitFloatArithmeticStepByStep) {
  // gt drives 1 m per frame along z for 14 frames; est drives 1.01 m per frame, with a heading
  // that drifts 1e-4 rad per frame, plus a wobble. L = 10 m, a start every frame: the last frame is
  // first + 11, so 3 segments, (0, 11), (1, 12), (2, 13), each with a rotation error of ~1.1e-3
  // rad. a + b + c (near 3) is a float in steps of 2.4e-7, so d moves in steps of 1.2e-7, and
  // cos(1.1e-3) = 1 - 6e-7 is only 5 of them below 1: the devkit's acos is off by several per
  // cent, and the double path differs measurably.
  auto heading_rad = [](int i) { return 1e-4 * i + 2e-5 * std::sin(1.3 * i); };
  std::vector<Eigen::Isometry3d> gt, est;
  std::vector<Eigen::Matrix4d> gt4, est4;
  for (int i = 0; i < 14; ++i) {
    gt.push_back(Pose(0, 0, i));
    Eigen::Isometry3d e = Pose(0, 0, 1.01 * i);
    e.linear() = TiltedRotation(heading_rad(i));
    est.push_back(e);
    gt4.push_back(gt.back().matrix());
    est4.push_back(e.matrix());
  }
  KittiDriftOptions o;
  o.lengths_m = {10};
  o.step_frames = 1;
  ASSERT_TRUE(o.devkit_float);  // the default
  const KittiDriftResult r = ComputeKittiDrift(FromPoses(gt), FromPoses(est), o);
  ASSERT_EQ(r.segments, 3u);
  const ByHand h = DevkitByHand(gt4, est4, {{0, 11}, {1, 12}, {2, 13}}, 10.0f);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(r.per_segment[k].first_frame, static_cast<size_t>(k));
    EXPECT_EQ(r.per_segment[k].last_frame, static_cast<size_t>(k + 11));
    EXPECT_EQ(r.per_segment[k].r_err_rad_per_m, static_cast<double>(h.r_seg[k])) << k;
    EXPECT_EQ(r.per_segment[k].t_err, static_cast<double>(h.t_seg[k])) << k;
  }
  // The float means, converted to the reported units in double.
  const double r_deg_per_100m = 100.0 * (180.0 / M_PI) * static_cast<double>(h.r_mean);
  EXPECT_DOUBLE_EQ(r.r_err_deg_per_100m, r_deg_per_100m);
  EXPECT_DOUBLE_EQ(r.t_err_percent, 100.0 * static_cast<double>(h.t_mean));
  ASSERT_EQ(r.per_length.size(), 1u);
  EXPECT_DOUBLE_EQ(r.per_length[0].r_err_deg_per_100m, r_deg_per_100m);

  // The double path: the rotation angles to rounding, so it is the exact mean of the segments'
  // heading drifts, and the float result differs from it measurably (here by over 1 %).
  o.devkit_float = false;
  const KittiDriftResult dbl = ComputeKittiDrift(FromPoses(gt), FromPoses(est), o);
  ASSERT_EQ(dbl.segments, 3u);
  double exact = 0.0;  // rad/m: the segments' heading drift over 10 m, averaged
  for (int first = 0; first < 3; ++first) {
    exact += std::fabs(heading_rad(first + 11) - heading_rad(first)) / 10.0 / 3.0;
  }
  EXPECT_NEAR(dbl.r_err_deg_per_100m, 100.0 * (180.0 / M_PI) * exact, 1e-9);
  EXPECT_GT(std::fabs(r.r_err_deg_per_100m - dbl.r_err_deg_per_100m), 0.01 * dbl.r_err_deg_per_100m)
      << "float " << r.r_err_deg_per_100m << " double " << dbl.r_err_deg_per_100m;
  // Translations are far from float's limits: both agree to float precision.
  EXPECT_NEAR(r.t_err_percent, dbl.t_err_percent, 1e-5 * dbl.t_err_percent);
}

TEST(KittiDrift, DevkitFloatUsesTheFilesMatricesAsGiven) {
  // The same drive with both trajectories rounded to a KITTI file's 7 digits, so the rotations are
  // orthonormal only to ~1e-7: the float path inverts them as the devkit does (no transpose), and
  // equals the by-hand steps with general inverses.
  auto heading_rad = [](int i) { return 1e-4 * i + 2e-5 * std::sin(1.3 * i); };
  std::vector<Eigen::Matrix4d> gt4, est4;
  for (int i = 0; i < 14; ++i) {
    Eigen::Isometry3d g = Pose(0.01 * i * i, 0, i, 0.003 * i);
    Eigen::Isometry3d e = g;
    e.translation() *= 1.01;
    e.linear() = g.linear() * TiltedRotation(heading_rad(i));
    gt4.push_back(SevenDigits(g.matrix()));
    est4.push_back(SevenDigits(e.matrix()));
  }
  KittiDriftOptions o;
  o.lengths_m = {10};
  o.step_frames = 1;
  const KittiDriftResult r = ComputeKittiDrift(FromMatrices(gt4), FromMatrices(est4), o);
  ASSERT_GE(r.segments, 3u);
  std::vector<std::pair<int, int>> segments;
  for (const KittiSegmentError& s : r.per_segment) {
    segments.emplace_back(static_cast<int>(s.first_frame), static_cast<int>(s.last_frame));
  }
  const ByHand h = DevkitByHand(gt4, est4, segments, 10.0f);
  for (size_t k = 0; k < r.segments; ++k) {
    EXPECT_EQ(r.per_segment[k].r_err_rad_per_m, static_cast<double>(h.r_seg[k])) << k;
    EXPECT_EQ(r.per_segment[k].t_err, static_cast<double>(h.t_seg[k])) << k;
  }
  EXPECT_DOUBLE_EQ(r.r_err_deg_per_100m, 100.0 * (180.0 / M_PI) * static_cast<double>(h.r_mean));
}

TEST(KittiDrift, NoSegmentFitsIsReportedNotNaNSilently) {
  const std::vector<Eigen::Isometry3d> gt = KittiStraightGt();
  const KittiDriftResult r = ComputeKittiDrift(FromPoses(gt), FromPoses(gt));  // 100..800 m
  EXPECT_EQ(r.segments, 0u);
  EXPECT_FALSE(r.has_segments());
  EXPECT_TRUE(std::isnan(r.t_err_percent));
  KittiDriftOptions o;
  o.step_frames = 0;
  EXPECT_THROW(ComputeKittiDrift(FromPoses(gt), FromPoses(gt), o), Error);
  o.step_frames = 10;
  o.lengths_m = {-5};
  EXPECT_THROW(ComputeKittiDrift(FromPoses(gt), FromPoses(gt), o), Error);
}

TEST(PaperAxisErrors, CommonStartOnly) {
  // gt starts at (10, 5) heading +y (yaw 90 deg) and drives 1 m per frame; est starts at the
  // origin heading +x. Relative to their own start both drive along their x; est's errors in mm
  // are x = {0, 100, 200, 300}, y = {0, -40, 20, -60}.
  const double ex_mm[] = {0, 100, 200, 300};
  const double ey_mm[] = {0, -40, 20, -60};
  std::vector<Eigen::Isometry3d> gt, est;
  for (int i = 0; i < 4; ++i) {
    gt.push_back(Pose(10, 5 + i, 0, M_PI / 2));
    est.push_back(Pose(i + ex_mm[i] / 1000, ey_mm[i] / 1000, 0));
  }
  const PaperAxisErrors p = ComputePaperAxisErrors(FromPoses(gt), FromPoses(est));
  EXPECT_EQ(p.matched, 4u);
  EXPECT_NEAR(p.x.average_mm, 150, 1e-9);
  EXPECT_NEAR(p.x.max_abs_mm, 300, 1e-9);
  EXPECT_NEAR(p.x.rmse_mm, std::sqrt(35000.0), 1e-9);  // (0 + 1e4 + 4e4 + 9e4) / 4
  EXPECT_NEAR(p.x.std_mm, std::sqrt(12500.0), 1e-9);   // deviations 150, 50, 50, 150
  EXPECT_NEAR(p.y.average_mm, -20, 1e-9);
  EXPECT_NEAR(p.y.max_abs_mm, 60, 1e-9);
  EXPECT_NEAR(p.y.rmse_mm, std::sqrt(1400.0), 1e-9);  // (1600 + 400 + 3600) / 4
  EXPECT_NEAR(p.y.std_mm, std::sqrt(1000.0), 1e-9);   // deviations 20, -20, 40, -40
  EXPECT_NEAR(p.y.min_signed_mm, -60, 1e-9);
  EXPECT_NEAR(p.y.max_signed_mm, 20, 1e-9);
  // A true RMSE is never below |average| (the paper's table has rows where it is).
  EXPECT_GE(p.x.rmse_mm, std::fabs(p.x.average_mm));
  // The identity rotation (robot-frame files) is the default, to the bit.
  const PaperAxisErrors q = ComputePaperAxisErrors(FromPoses(gt), FromPoses(est), kDefaultMaxDtNs,
                                                   Eigen::Matrix3d::Identity());
  EXPECT_EQ(q.x.average_mm, p.x.average_mm);
  EXPECT_EQ(q.y.rmse_mm, p.y.rmse_mm);
}

// The forward-looking camera mounting (robot x = camera z, y = -camera x, z = -camera y).
Eigen::Isometry3d RobotFromCam() { return StereoCalibration::ForwardLookingRobotFromCam(); }

// The same motion as camera poses: world_from_cam = world_from_robot * robot_from_cam.
std::vector<Eigen::Isometry3d> AsCameraPoses(const std::vector<Eigen::Isometry3d>& robot) {
  std::vector<Eigen::Isometry3d> cam;
  for (const auto& p : robot) cam.push_back(p * RobotFromCam());
  return cam;
}

TEST(PaperAxisErrors, CameraFrameFilesInRobotAxes) {
  // The CommonStartOnly drive, as camera-frame files: relative to the start the errors are in the
  // camera's axes (x right, z forward). Rotated by robot_from_cam they are the robot-frame table's
  // numbers again; unrotated, "x" would be the camera's right, i.e. minus the robot's y error.
  const double ex_mm[] = {0, 100, 200, 300};
  const double ey_mm[] = {0, -40, 20, -60};
  std::vector<Eigen::Isometry3d> gt, est;
  for (int i = 0; i < 4; ++i) {
    gt.push_back(Pose(10, 5 + i, 0, M_PI / 2));
    est.push_back(Pose(i + ex_mm[i] / 1000, ey_mm[i] / 1000, 0));
  }
  const PaperAxisErrors robot = ComputePaperAxisErrors(FromPoses(gt), FromPoses(est));
  const std::vector<TimedPose> gt_cam = FromPoses(AsCameraPoses(gt));
  const std::vector<TimedPose> est_cam = FromPoses(AsCameraPoses(est));
  const PaperAxisErrors cam =
      ComputePaperAxisErrors(gt_cam, est_cam, kDefaultMaxDtNs, RobotFromCam().linear());
  EXPECT_NEAR(cam.x.average_mm, robot.x.average_mm, 1e-9);
  EXPECT_NEAR(cam.x.max_abs_mm, 300, 1e-9);
  EXPECT_NEAR(cam.y.average_mm, robot.y.average_mm, 1e-9);
  EXPECT_NEAR(cam.y.min_signed_mm, -60, 1e-9);
  const PaperAxisErrors raw = ComputePaperAxisErrors(gt_cam, est_cam);
  EXPECT_NEAR(raw.x.average_mm, 20, 1e-9);  // camera x = -robot y
  EXPECT_NEAR(raw.x.max_abs_mm, 60, 1e-9);
}

// A car-like drive in robot frames: forward along x with a slow turn, 0.5 m per frame.
std::vector<Eigen::Isometry3d> RobotDrive(int frames) {
  std::vector<Eigen::Isometry3d> out;
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  for (int i = 0; i < frames; ++i) {
    out.push_back(p);
    p = p * Pose(0.5, 0.01 * std::sin(0.3 * i), 0, 0.02);
  }
  return out;
}

TEST(BodyFrames, SameBodyAgreesWhateverTheWorldAndScale) {
  const std::vector<Eigen::Isometry3d> gt = RobotDrive(40);
  // est in another world frame and at another scale: body-frame directions do not change.
  std::vector<Eigen::Isometry3d> est;
  for (const auto& g : gt) {
    Eigen::Isometry3d e = SomeRigid() * g;
    e.translation() *= 0.3;
    est.push_back(e);
  }
  const BodyFrameCheck c = CheckBodyFrames(FromPoses(gt), FromPoses(est));
  EXPECT_TRUE(c.decidable);
  EXPECT_EQ(c.matched, 40u);
  EXPECT_LT(c.angle_deg, 1e-6);
  EXPECT_GT(c.gt_direction.x(), 0.99);
  EXPECT_NEAR(c.gt_path_length_m, 19.5, 0.01);
  EXPECT_NEAR(c.est_path_length_m, 0.3 * c.gt_path_length_m, 1e-9);
  EXPECT_GT(c.gt_straightness, 0.99);
}

TEST(BodyFrames, RobotFrameAgainstCameraFrameIsNinetyDegrees) {
  const std::vector<Eigen::Isometry3d> robot = RobotDrive(40);
  const BodyFrameCheck c = CheckBodyFrames(FromPoses(AsCameraPoses(robot)), FromPoses(robot));
  ASSERT_TRUE(c.decidable);
  EXPECT_GT(c.gt_direction.z(), 0.99);   // camera: forward is +z
  EXPECT_GT(c.est_direction.x(), 0.99);  // robot: forward is +x
  EXPECT_NEAR(c.angle_deg, 90.0, 1.0);
  EXPECT_GT(c.angle_deg, kBodyFrameMaxAngleDeg);
}

TEST(BodyFrames, TooShortOrBackAndForthIsUndecidable) {
  // 1.5 cm of motion, as the EuRoC V1_01 clip in shared/data: no direction to compare.
  std::vector<Eigen::Isometry3d> tiny;
  for (int i = 0; i < 30; ++i) tiny.push_back(Pose(0.0005 * i, 0, 0));
  const BodyFrameCheck c = CheckBodyFrames(FromPoses(tiny), FromPoses(AsCameraPoses(tiny)));
  EXPECT_FALSE(c.decidable);
  EXPECT_FALSE(c.gt_decidable);
  EXPECT_NEAR(c.gt_path_length_m, 0.0145, 1e-12);
  EXPECT_TRUE(std::isnan(c.angle_deg));
  // 10 m forward and 10 m back: a long path whose body-frame displacements cancel.
  std::vector<Eigen::Isometry3d> shuttle;
  for (int i = 0; i <= 20; ++i) shuttle.push_back(Pose(i <= 10 ? i : 20 - i, 0, 0));
  const BodyFrameCheck s = CheckBodyFrames(FromPoses(shuttle), FromPoses(shuttle));
  EXPECT_FALSE(s.gt_decidable);
  EXPECT_LT(s.gt_straightness, 1e-12);
  EXPECT_FALSE(s.decidable);
}

}  // namespace
}  // namespace stereobench
