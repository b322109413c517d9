// dead_reckoning: known ticks integrate to the analytic pose; auto mode prefers vision.
// ekf: vision corrects biased encoders; the gate rejects a wild measurement; the covariance
// grows without updates.
#include "stereobench/kinematics.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace stereobench {
namespace {

using test::Make;

constexpr int64_t kFrameNs = 100'000'000;  // 10 Hz

RobotModel Robot() {
  RobotModel r;
  r.wheel_radius_m = 0.1;
  r.wheel_base_m = 0.5;
  r.ticks_per_rev = 1000;
  return r;
}

double MetersPerTick() { return 2 * M_PI * 0.1 / 1000; }

// Drives a fusion plugin for `frames` frames with `per_frame` encoder samples per frame, each
// advancing the left/right ticks by dl/dr. `vision(k)` gives frame k's vision estimate (or null).
template <class VisionFn>
std::vector<FusionOutput> Drive(Fusion* fusion, int frames, int per_frame, int64_t dl, int64_t dr,
                                VisionFn vision) {
  const RobotModel robot = Robot();
  std::vector<FusionOutput> outs;
  int64_t left = 500, right = -300, t = 0;  // arbitrary tick origin
  for (int k = 0; k < frames; ++k) {
    std::vector<WheelOdometrySample> samples;
    if (k == 0) {
      samples.push_back({t, left, right});
    } else {
      for (int s = 1; s <= per_frame; ++s) {
        left += dl;
        right += dr;
        samples.push_back({t - kFrameNs + s * kFrameNs / per_frame, left, right});
      }
    }
    FusionInput in;
    in.t_ns = t;
    in.first_frame = k == 0;
    in.odometry = &samples;
    in.robot = &robot;
    const RobotMotionEstimate* v = k == 0 ? nullptr : vision(k);
    in.vision = v;
    outs.push_back(fusion->Update(in));
    t += kFrameNs;
  }
  return outs;
}

const RobotMotionEstimate* NoVision(int) { return nullptr; }

void ExpectPose(const Eigen::Isometry3d& pose, double x, double y, double theta, double tol) {
  double px, py, pt;
  PlanarFromPose(pose, &px, &py, &pt);
  EXPECT_NEAR(px, x, tol);
  EXPECT_NEAR(py, y, tol);
  EXPECT_NEAR(std::remainder(pt - theta, 2 * M_PI), 0.0, tol);
}

TEST(DeadReckoning, StraightLine) {
  auto dr = Make<Fusion>("dead_reckoning");
  const auto outs = Drive(dr.get(), 11, 3, 100, 100, NoVision);
  // 10 frames x 3 samples x 100 ticks.
  ExpectPose(outs.back().world_from_robot, 3000 * MetersPerTick(), 0, 0, 1e-9);
  ExpectPose(outs[0].world_from_robot, 0, 0, 0, 0);
}

TEST(DeadReckoning, Arc) {
  ParamValues p;
  p.Set("source", std::string("encoders"));
  auto dr = Make<Fusion>("dead_reckoning", p);
  // 900 / 1100 ticks per sample: ds = 0.2 pi m, dtheta = 0.08 pi rad, radius 2.5 m.
  const auto outs = Drive(dr.get(), 6, 2, 900, 1100, NoVision);
  const double theta = 10 * 0.08 * M_PI;
  ExpectPose(outs.back().world_from_robot, 2.5 * std::sin(theta), 2.5 * (1 - std::cos(theta)),
             theta, 1e-9);
  for (const FusionOutput& o : outs) EXPECT_FALSE(o.vision_used);
}

TEST(DeadReckoning, AutoPrefersVisionAndFallsBackToEncoders) {
  RobotMotionEstimate forward_1m;
  forward_1m.valid = true;
  forward_1m.robot_prev_from_robot_cur.translation() = Eigen::Vector3d(1.0, 0, 0.3);  // z dropped
  RobotMotionEstimate invalid;
  auto vision = [&](int k) { return k % 2 ? &forward_1m : &invalid; };
  auto dr = Make<Fusion>("dead_reckoning");
  const auto outs = Drive(dr.get(), 5, 1, 100, 100, vision);
  // Frames 1, 3: vision (1 m); frames 2, 4: encoders (100 ticks).
  ExpectPose(outs.back().world_from_robot, 2.0 + 200 * MetersPerTick(), 0, 0, 1e-9);
  EXPECT_NEAR(outs.back().world_from_robot.translation().z(), 0.0, 1e-12);
  EXPECT_TRUE(outs[1].vision_used);
  EXPECT_FALSE(outs[2].vision_used);

  ParamValues enc;
  enc.Set("source", std::string("encoders"));
  auto encoders = Make<Fusion>("dead_reckoning", enc);
  ExpectPose(Drive(encoders.get(), 5, 1, 100, 100, vision).back().world_from_robot,
             400 * MetersPerTick(), 0, 0, 1e-9);
  ParamValues vis;
  vis.Set("source", std::string("vision"));
  auto vision_only = Make<Fusion>("dead_reckoning", vis);
  ExpectPose(Drive(vision_only.get(), 5, 1, 100, 100, vision).back().world_from_robot, 2.0, 0, 0,
             1e-9);
}

TEST(Ekf, WithoutVisionEqualsDeadReckoning) {
  auto ekf = Make<Fusion>("ekf");
  const auto outs = Drive(ekf.get(), 6, 2, 900, 1100, NoVision);
  const double theta = 10 * 0.08 * M_PI;
  ExpectPose(outs.back().world_from_robot, 2.5 * std::sin(theta), 2.5 * (1 - std::cos(theta)),
             theta, 1e-9);
}

TEST(Ekf, CovarianceGrowsWithoutUpdates) {
  auto ekf = Make<Fusion>("ekf");
  const auto outs = Drive(ekf.get(), 10, 2, 100, 100, NoVision);
  EXPECT_EQ(outs[0].covariance_xy_theta.trace(), 0.0);
  for (size_t k = 1; k < outs.size(); ++k) {
    EXPECT_GT(outs[k].covariance_xy_theta.trace(), outs[k - 1].covariance_xy_theta.trace());
    // Lateral and heading uncertainty grow too, not only along-track.
    EXPECT_GT(outs[k].covariance_xy_theta(1, 1), outs[k - 1].covariance_xy_theta(1, 1));
    EXPECT_GT(outs[k].covariance_xy_theta(2, 2), outs[k - 1].covariance_xy_theta(2, 2));
  }
}

TEST(Ekf, VisionCorrectsBiasedEncoders) {
  // Truth: straight at 100 ticks per wheel per frame (62.8 mm). The right encoder reads 3% high,
  // so dead reckoning curves left. Vision reports the true increment, noise-free.
  RobotMotionEstimate truth;
  truth.valid = true;
  truth.robot_prev_from_robot_cur.translation() = Eigen::Vector3d(100 * MetersPerTick(), 0, 0);
  const int frames = 51;
  // The filter is told that vision is (nearly) exact.
  ParamValues exact;
  exact.Set("vision_sigma_m", 0.001);
  exact.Set("vision_sigma_rad", 0.0005);
  auto ekf = Make<Fusion>("ekf", exact);
  const auto fused = Drive(ekf.get(), frames, 1, 100, 103, [&](int) { return &truth; });
  auto enc = Make<Fusion>("ekf");
  const auto encoders = Drive(enc.get(), frames, 1, 100, 103, NoVision);
  const Eigen::Vector3d true_end(50 * 100 * MetersPerTick(), 0, 0);
  const double fused_err = (fused.back().world_from_robot.translation() - true_end).norm();
  const double enc_err = (encoders.back().world_from_robot.translation() - true_end).norm();
  EXPECT_GT(enc_err, 0.2);  // the bias is visible: about 0.3 m after 3.1 m
  EXPECT_LT(fused_err, 0.1 * enc_err);
  // With the default (loose) vision sigmas the encoders keep a share, but vision still wins.
  auto loose = Make<Fusion>("ekf");
  const auto loose_out = Drive(loose.get(), frames, 1, 100, 103, [&](int) { return &truth; });
  const double loose_err = (loose_out.back().world_from_robot.translation() - true_end).norm();
  EXPECT_LT(loose_err, 0.5 * enc_err);
  EXPECT_GT(loose_err, fused_err);
  for (int k = 1; k < frames; ++k) {
    EXPECT_TRUE(fused[k].vision_used);
    EXPECT_FALSE(fused[k].vision_rejected);
  }
  // The update shrinks the covariance below the encoder-only one.
  EXPECT_LT(fused.back().covariance_xy_theta.trace(), encoders.back().covariance_xy_theta.trace());
}

TEST(Ekf, GateRejectsWildVision) {
  RobotMotionEstimate good;
  good.valid = true;
  good.robot_prev_from_robot_cur.translation() = Eigen::Vector3d(100 * MetersPerTick(), 0, 0);
  RobotMotionEstimate wild = good;
  wild.robot_prev_from_robot_cur.translation() = Eigen::Vector3d(0.5, 2.0, 0);
  auto ekf = Make<Fusion>("ekf");
  const auto outs = Drive(ekf.get(), 8, 1, 100, 100, [&](int k) { return k == 5 ? &wild : &good; });
  auto ref = Make<Fusion>("ekf");
  const auto ref_outs =
      Drive(ref.get(), 8, 1, 100, 100, [&](int k) { return k == 5 ? nullptr : &good; });
  EXPECT_TRUE(outs[5].vision_rejected);
  EXPECT_FALSE(outs[5].vision_used);
  EXPECT_TRUE(outs[4].vision_used);
  // A rejected frame is exactly a frame without vision.
  for (size_t k = 0; k < outs.size(); ++k) {
    EXPECT_TRUE(outs[k].world_from_robot.isApprox(ref_outs[k].world_from_robot, 1e-12)) << k;
  }
  // Without the gate the same measurement drags the pose sideways.
  ParamValues p;
  p.Set("gate_chi2", 0.0);
  auto open = Make<Fusion>("ekf", p);
  const auto o = Drive(open.get(), 8, 1, 100, 100, [&](int k) { return k == 5 ? &wild : &good; });
  EXPECT_TRUE(o[5].vision_used);
  EXPECT_GT(
      (o[5].world_from_robot.translation() - ref_outs[5].world_from_robot.translation()).norm(),
      0.01);
}

TEST(Ekf, PoseVelocityStateTracksEncoderSpeed) {
  ParamValues p;
  p.Set("state", std::string("pose_velocity"));
  auto ekf = Make<Fusion>("ekf", p);
  const auto outs = Drive(ekf.get(), 6, 2, 900, 1100, NoVision);
  const double theta = 10 * 0.08 * M_PI;
  ExpectPose(outs.back().world_from_robot, 2.5 * std::sin(theta), 2.5 * (1 - std::cos(theta)),
             theta, 1e-9);
  EXPECT_GT(outs.back().covariance_xy_theta.trace(), 0.0);
}

}  // namespace
}  // namespace stereobench
