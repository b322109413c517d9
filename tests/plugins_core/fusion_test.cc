// dead_reckoning: known ticks integrate to the analytic pose; auto mode prefers vision; odometry
// increments (poses, no ticks) compose like ticks and the ekf weighs them by their covariance.
// ekf, both filters (planar: true, the papers'; the 6-DoF default): vision corrects biased
// encoders; the gate rejects a wild measurement; the covariance grows without updates. planar:
// true reproduces the old plugin's numbers. 6-DoF: encoders alone equal dead reckoning in the
// plane, the filter follows a ramp the planar one flattens, vision alone chains 6-DoF increments,
// the 6-DoF gate rejects an out-of-plane outlier, and against encoders that turn where vision
// does not, both filters follow vision's heading (the 6-DoF one without sideways motion or roll).
#include "stereobench/kinematics.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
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
  // The default composes in SE(3): the vision's 0.3 m climbs are kept.
  auto dr = Make<Fusion>("dead_reckoning");
  const auto outs = Drive(dr.get(), 5, 1, 100, 100, vision);
  // Frames 1, 3: vision (1 m); frames 2, 4: encoders (100 ticks).
  ExpectPose(outs.back().world_from_robot, 2.0 + 200 * MetersPerTick(), 0, 0, 1e-9);
  EXPECT_NEAR(outs.back().world_from_robot.translation().z(), 0.6, 1e-12);
  // planar: true (a ground robot's model) projects every increment onto the ground plane.
  ParamValues planar;
  planar.Set("planar", true);
  auto flat = Make<Fusion>("dead_reckoning", planar);
  const auto flat_outs = Drive(flat.get(), 5, 1, 100, 100, vision);
  ExpectPose(flat_outs.back().world_from_robot, 2.0 + 200 * MetersPerTick(), 0, 0, 1e-9);
  EXPECT_NEAR(flat_outs.back().world_from_robot.translation().z(), 0.0, 1e-12);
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

// The EKF's parameters for the planar (papers') or the 6-DoF filter, on top of `p`.
ParamValues EkfParams(bool planar, ParamValues p = ParamValues{}) {
  p.Set("planar", planar);
  return p;
}

const char* FilterName(bool planar) { return planar ? "planar: true" : "6-DoF"; }

// Drives a fusion plugin on a sequence without wheel odometry (robot and odometry null).
template <class VisionFn>
std::vector<FusionOutput> DriveWithoutEncoders(Fusion* fusion, int frames, VisionFn vision) {
  std::vector<FusionOutput> outs;
  for (int k = 0; k < frames; ++k) {
    FusionInput in;
    in.t_ns = k * kFrameNs;
    in.first_frame = k == 0;
    in.vision = k == 0 ? nullptr : vision(k);
    outs.push_back(fusion->Update(in));
  }
  return outs;
}

// Angle of R_a^T R_b, rad.
double RotationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

Eigen::Isometry3d Motion(const Eigen::Vector3d& t, const Eigen::Vector3d& rotation_vector) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  if (rotation_vector.norm() > 0) {
    m.linear() = Eigen::AngleAxisd(rotation_vector.norm(), rotation_vector.normalized()).matrix();
  }
  m.translation() = t;
  return m;
}

// The tests the planar filter passed before the 6-DoF one existed run on both filters.
TEST(Ekf, WithoutVisionEqualsDeadReckoning) {
  for (const bool planar : {true, false}) {
    SCOPED_TRACE(FilterName(planar));
    auto ekf = Make<Fusion>("ekf", EkfParams(planar));
    const auto outs = Drive(ekf.get(), 6, 2, 900, 1100, NoVision);
    const double theta = 10 * 0.08 * M_PI;
    ExpectPose(outs.back().world_from_robot, 2.5 * std::sin(theta), 2.5 * (1 - std::cos(theta)),
               theta, 1e-9);
  }
}

TEST(Ekf, CovarianceGrowsWithoutUpdates) {
  for (const bool planar : {true, false}) {
    SCOPED_TRACE(FilterName(planar));
    auto ekf = Make<Fusion>("ekf", EkfParams(planar));
    const auto outs = Drive(ekf.get(), 10, 2, 100, 100, NoVision);
    EXPECT_EQ(outs[0].covariance_xy_theta.trace(), 0.0);
    for (size_t k = 1; k < outs.size(); ++k) {
      EXPECT_GT(outs[k].covariance_xy_theta.trace(), outs[k - 1].covariance_xy_theta.trace());
      // Lateral and heading uncertainty grow too, not only along-track.
      EXPECT_GT(outs[k].covariance_xy_theta(1, 1), outs[k - 1].covariance_xy_theta(1, 1));
      EXPECT_GT(outs[k].covariance_xy_theta(2, 2), outs[k - 1].covariance_xy_theta(2, 2));
    }
  }
}

TEST(Ekf, VisionCorrectsBiasedEncoders) {
  // Truth: straight at 100 ticks per wheel per frame (62.8 mm). The right encoder reads 3% high,
  // so dead reckoning curves left. Vision reports the true increment, noise-free.
  RobotMotionEstimate truth;
  truth.valid = true;
  truth.robot_prev_from_robot_cur.translation() = Eigen::Vector3d(100 * MetersPerTick(), 0, 0);
  const int frames = 51;
  for (const bool planar : {true, false}) {
    SCOPED_TRACE(FilterName(planar));
    // The filter is told that vision is (nearly) exact.
    ParamValues exact;
    exact.Set("vision_sigma_m", 0.001);
    exact.Set("vision_sigma_rad", 0.0005);
    auto ekf = Make<Fusion>("ekf", EkfParams(planar, exact));
    const auto fused = Drive(ekf.get(), frames, 1, 100, 103, [&](int) { return &truth; });
    auto enc = Make<Fusion>("ekf", EkfParams(planar));
    const auto encoders = Drive(enc.get(), frames, 1, 100, 103, NoVision);
    const Eigen::Vector3d true_end(50 * 100 * MetersPerTick(), 0, 0);
    const double fused_err = (fused.back().world_from_robot.translation() - true_end).norm();
    const double enc_err = (encoders.back().world_from_robot.translation() - true_end).norm();
    EXPECT_GT(enc_err, 0.2);  // the bias is visible: about 0.3 m after 3.1 m
    EXPECT_LT(fused_err, 0.1 * enc_err);
    // With the default (loose) vision sigmas the encoders keep a share, but vision still wins.
    auto loose = Make<Fusion>("ekf", EkfParams(planar));
    const auto loose_out = Drive(loose.get(), frames, 1, 100, 103, [&](int) { return &truth; });
    const double loose_err = (loose_out.back().world_from_robot.translation() - true_end).norm();
    EXPECT_LT(loose_err, 0.5 * enc_err);
    EXPECT_GT(loose_err, fused_err);
    for (int k = 1; k < frames; ++k) {
      EXPECT_TRUE(fused[k].vision_used);
      EXPECT_FALSE(fused[k].vision_rejected);
    }
    // The update shrinks the covariance below the encoder-only one.
    EXPECT_LT(fused.back().covariance_xy_theta.trace(),
              encoders.back().covariance_xy_theta.trace());
  }
}

// vision_model: absolute (Kim & Kim): the estimator registers each frame against its map from
// the previous fused pose (icp_map anchor: fused), so the increment it reports, composed with
// that pose, is the true pose: here vision_k = fused_{k-1}^-1 * truth_k. The encoders over-count
// by 20 % (the paper's Encoder column: hundreds of mm along the travel). Against the map the
// fused x error stays at the vision noise's scale; the increment model with the same noise and
// the true increments keeps a growing share of the encoders' error (it never sees an absolute
// reference). Both filters.
TEST(Ekf, AbsoluteVisionBoundsTheErrorOfOverCountingEncoders) {
  const RobotModel robot = Robot();
  const double step_m = 100 * MetersPerTick();  // true travel per frame
  const int frames = 61;
  for (const bool planar : {true, false}) {
    SCOPED_TRACE(FilterName(planar));
    auto run = [&](const std::string& model, bool anchored) {
      ParamValues p;
      p.Set("vision_model", model);
      auto ekf = Make<Fusion>("ekf", EkfParams(planar, p));
      int64_t left = 0, right = 0;
      Eigen::Isometry3d fused = Eigen::Isometry3d::Identity();
      double max_error = 0, end_error = 0;
      int used = 0;
      for (int k = 0; k < frames; ++k) {
        std::vector<WheelOdometrySample> samples;
        if (k > 0) {
          left += 120;  // 20 % more than the true 100 ticks
          right += 120;
        }
        samples.push_back({k * kFrameNs, left, right});
        Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
        truth.translation().x() = k * step_m;
        Eigen::Isometry3d truth_prev = Eigen::Isometry3d::Identity();
        truth_prev.translation().x() = (k - 1) * step_m;
        RobotMotionEstimate vision;
        vision.valid = true;
        vision.robot_prev_from_robot_cur =
            anchored ? fused.inverse() * truth : truth_prev.inverse() * truth;
        FusionInput in;
        in.t_ns = k * kFrameNs;
        in.first_frame = k == 0;
        in.odometry = &samples;
        in.robot = &robot;
        in.vision = k == 0 ? nullptr : &vision;
        const FusionOutput out = ekf->Update(in);
        used += out.vision_used;
        fused = out.world_from_robot;
        end_error = (fused.translation() - truth.translation()).norm();
        max_error = std::max(max_error, end_error);
      }
      EXPECT_EQ(used, frames - 1) << model;
      return std::make_pair(max_error, end_error);
    };
    const auto [absolute_max, absolute_end] = run("absolute", true);
    const auto [increment_max, increment_end] = run("increment", false);
    // The encoders alone end 0.2 x 60 x 62.8 mm = 0.75 m ahead. Against the map the error
    // settles at the filter's steady lag behind a 12.6 mm-a-frame bias (measured 35 mm: gain
    // about 0.27 with the default noises) and grows no further; the increment model's grows.
    EXPECT_LT(absolute_max, 0.05) << absolute_max;
    EXPECT_LT(absolute_end, 0.05) << absolute_end;
    EXPECT_GT(increment_end, 0.2) << increment_end;
    EXPECT_GT(increment_end, 5 * absolute_end) << increment_end << " against " << absolute_end;
    EXPECT_GE(increment_max, increment_end);
  }
}

// vision_model: absolute with a (nearly) exact vision: after ten frames on the encoders alone
// (the covariance has grown), the fused pose is the measured absolute pose, in x, y, heading
// and (6-DoF) z and roll; a measurement 2 m off is gated out.
TEST(Ekf, AbsoluteVisionIsThePoseOfTheCurrentFrame) {
  const RobotModel robot = Robot();
  for (const bool planar : {true, false}) {
    SCOPED_TRACE(FilterName(planar));
    ParamValues p;
    p.Set("vision_model", std::string("absolute"));
    p.Set("vision_sigma_m", 1e-4);
    p.Set("vision_sigma_rad", 1e-5);
    auto ekf = Make<Fusion>("ekf", EkfParams(planar, p));
    FusionInput in;
    in.robot = &robot;
    std::vector<WheelOdometrySample> samples;
    in.odometry = &samples;
    FusionOutput out;
    for (int k = 0; k <= 10; ++k) {  // straight, 62.8 mm a frame
      samples = {{k * kFrameNs, 100 * k, 100 * k}};
      in.t_ns = k * kFrameNs;
      in.first_frame = k == 0;
      out = ekf->Update(in);
    }
    // Vision (from the fused pose): 2 cm further and 5 mm left of the encoders, turned 0.005 rad
    // (and, 6-DoF, 2 mm up, rolled 0.003 rad).
    const Eigen::Isometry3d before = out.world_from_robot;
    Eigen::Isometry3d measured = before;
    measured.translation() +=
        Eigen::Vector3d(100 * MetersPerTick() + 0.02, 0.005, planar ? 0.0 : 0.002);
    measured.linear() = (Eigen::AngleAxisd(0.005, Eigen::Vector3d::UnitZ()) *
                         Eigen::AngleAxisd(planar ? 0.0 : 0.003, Eigen::Vector3d::UnitX()))
                            .toRotationMatrix();
    RobotMotionEstimate vision;
    vision.valid = true;
    vision.robot_prev_from_robot_cur = before.inverse() * measured;
    samples = {{11 * kFrameNs, 1100, 1100}};
    in.t_ns = 11 * kFrameNs;
    in.first_frame = false;
    in.vision = &vision;
    out = ekf->Update(in);
    EXPECT_TRUE(out.vision_used);
    EXPECT_LT((out.world_from_robot.translation() - measured.translation()).norm(), 1e-3);
    EXPECT_LT(
        Eigen::AngleAxisd(out.world_from_robot.linear().transpose() * measured.linear()).angle(),
        1e-3);
    // 2 m off the prediction: refused, the pose is the encoders' prediction from the last one.
    const Eigen::Isometry3d corrected = out.world_from_robot;
    vision.robot_prev_from_robot_cur.translation() = Eigen::Vector3d(2.0, 0, 0);
    samples = {{12 * kFrameNs, 1200, 1200}};
    in.t_ns = 12 * kFrameNs;
    const FusionOutput wild = ekf->Update(in);
    EXPECT_TRUE(wild.vision_rejected);
    EXPECT_FALSE(wild.vision_used);
    EXPECT_NEAR((corrected.inverse() * wild.world_from_robot).translation().x(),
                100 * MetersPerTick(), 1e-3);
  }
}

TEST(Ekf, GateRejectsWildVision) {
  RobotMotionEstimate good;
  good.valid = true;
  good.robot_prev_from_robot_cur.translation() = Eigen::Vector3d(100 * MetersPerTick(), 0, 0);
  RobotMotionEstimate wild = good;
  wild.robot_prev_from_robot_cur.translation() = Eigen::Vector3d(0.5, 2.0, 0);
  for (const bool planar : {true, false}) {
    SCOPED_TRACE(FilterName(planar));
    auto ekf = Make<Fusion>("ekf", EkfParams(planar));
    const auto outs =
        Drive(ekf.get(), 8, 1, 100, 100, [&](int k) { return k == 5 ? &wild : &good; });
    auto ref = Make<Fusion>("ekf", EkfParams(planar));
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
    p.Set(planar ? "gate_chi2" : "gate_chi2_6dof", 0.0);
    auto open = Make<Fusion>("ekf", EkfParams(planar, p));
    const auto o = Drive(open.get(), 8, 1, 100, 100, [&](int k) { return k == 5 ? &wild : &good; });
    EXPECT_TRUE(o[5].vision_used);
    EXPECT_GT(
        (o[5].world_from_robot.translation() - ref_outs[5].world_from_robot.translation()).norm(),
        0.01);
  }
}

TEST(Ekf, PoseVelocityStateTracksEncoderSpeed) {
  ParamValues p;
  p.Set("state", std::string("pose_velocity"));
  auto ekf = Make<Fusion>("ekf", EkfParams(true, p));
  const auto outs = Drive(ekf.get(), 6, 2, 900, 1100, NoVision);
  const double theta = 10 * 0.08 * M_PI;
  ExpectPose(outs.back().world_from_robot, 2.5 * std::sin(theta), 2.5 * (1 - std::cos(theta)),
             theta, 1e-9);
  EXPECT_GT(outs.back().covariance_xy_theta.trace(), 0.0);
  // The 6-DoF filter has no velocity state: refused when it is created, not at the first frame.
  EXPECT_THROW(Make<Fusion>("ekf", EkfParams(false, p)), std::exception);
}

// The planar filter on a run through every branch of it (see PlanarReproducesThePapersFilter):
// every frame's vision flags into `flags`; returns the last frame's x, y, z, R(0, 0), R(1, 0),
// R(2, 2) and covariance_xy_theta (row-major).
std::vector<double> PlanarFilterRun(bool pose_velocity, bool encoders, std::vector<int>* flags) {
  RobotMotionEstimate plain;  // no covariance: vision_sigma_*
  plain.valid = true;
  // Out-of-plane parts the planar filter drops.
  plain.robot_prev_from_robot_cur =
      Motion(Eigen::Vector3d(0.063, 0.002, 0.3), Eigen::Vector3d(0.01, 0.02, 0.004));
  RobotMotionEstimate with_cov = plain;
  with_cov.has_covariance = true;
  with_cov.covariance = Eigen::Matrix<double, 6, 6>::Identity() * 1e-4;
  with_cov.covariance(0, 1) = with_cov.covariance(1, 0) = 2e-5;
  with_cov.covariance(0, 5) = with_cov.covariance(5, 0) = -1e-5;
  with_cov.covariance(2, 2) = 1e-6;  // z: ignored by the planar filter
  RobotMotionEstimate wild = plain;
  wild.robot_prev_from_robot_cur.translation() = Eigen::Vector3d(0.5, 2.0, 0);
  RobotMotionEstimate invalid;
  auto vision = [&](int k) -> const RobotMotionEstimate* {
    if (k == 6) return &wild;
    if (k % 5 == 0) return nullptr;
    if (k % 7 == 0) return &invalid;
    return k % 3 == 0 ? &with_cov : &plain;
  };
  ParamValues p;
  p.Set("planar", true);
  if (pose_velocity) p.Set("state", std::string("pose_velocity"));
  auto ekf = Make<Fusion>("ekf", p);
  const std::vector<FusionOutput> outs = encoders ? Drive(ekf.get(), 16, 2, 50, 52, vision)
                                                  : DriveWithoutEncoders(ekf.get(), 16, vision);
  for (const FusionOutput& o : outs) flags->push_back(o.vision_used + 2 * o.vision_rejected);
  std::vector<double> v;
  const Eigen::Isometry3d& pose = outs.back().world_from_robot;
  for (const double x : {pose.translation().x(), pose.translation().y(), pose.translation().z(),
                         pose.linear()(0, 0), pose.linear()(1, 0), pose.linear()(2, 2)}) {
    v.push_back(x);
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) v.push_back(outs.back().covariance_xy_theta(i, j));
  }
  return v;
}

// planar: true is the filter of before the 6-DoF one: these numbers are the old plugin's (the
// ekf of commit 75469a3, which had no `planar` parameter, printed with %a) on a run through every
// branch of it: biased encoders, vision with and without a covariance, with out-of-plane parts it
// drops, invalid vision, a gated frame, frames without vision, pose_velocity, and sequences
// without encoders. (They matched bit for bit; the tolerance is for other compilers' rounding.)
TEST(Ekf, PlanarReproducesThePapersFilter) {
  // Per frame: 1 vision used, 2 vision rejected (gated), 0 neither; the same in every run.
  const std::vector<int> kFlags = {0, 1, 1, 1, 1, 0, 2, 0, 1, 1, 0, 1, 1, 1, 0, 0};
  // Last frame: x, y, z, R(0, 0), R(1, 0), R(2, 2), covariance_xy_theta row-major, for pose and
  // pose_velocity with encoders (the same: v and omega feed nothing back), then without.
  const double kGolden[4][15] = {
      {0x1.eafe5f2d1da39p-1, 0x1.091fff032f289p-5, 0x0p+0, 0x1.fecde47d55e88p-1,
       0x1.17c576c822a2ep-4, 0x1p+0, 0x1.d0a2b7ecde49fp-12, -0x1.71ceaabf9e0ap-16,
       -0x1.09319f0fe9a94p-14, -0x1.71ceaabf9e0ap-16, 0x1.e4fc4483149cep-11, 0x1.a11d7bccee9d7p-10,
       -0x1.09319f0fe9a94p-14, 0x1.a11d7bccee9d7p-10, 0x1.f5cd40f116efp-9},
      {0x1.eafe5f2d1da39p-1, 0x1.091fff032f289p-5, 0x0p+0, 0x1.fecde47d55e88p-1,
       0x1.17c576c822a2ep-4, 0x1p+0, 0x1.d0a2b7ecde49fp-12, -0x1.71ceaabf9e0ap-16,
       -0x1.09319f0fe9a94p-14, -0x1.71ceaabf9e0ap-16, 0x1.e4fc4483149cep-11, 0x1.a11d7bccee9d7p-10,
       -0x1.09319f0fe9a94p-14, 0x1.a11d7bccee9d7p-10, 0x1.f5cd40f116efp-9},
      {0x1.21c00898545cap-1, 0x1.be66dca94b302p-6, 0x0p+0, 0x1.ffa6ca1dc98eep-1,
       0x1.2e3156d0dd1cap-5, 0x1p+0, 0x1.80b0899455c18p+0, 0x1.f67977e2c8ebap-15,
       -0x1.f6ce12d704f3ep-16, 0x1.f67977e2c8ebap-15, 0x1.80b0d689b8f95p+0, -0x1.328e1aec732cp-21,
       -0x1.f6ce12d704f3ep-16, -0x1.328e1aec732cp-21, 0x1.803af56fdc8abp+0},
      {0x1.e0a3b703269d6p-1, 0x1.b9a6953a6f7c4p-6, 0x0p+0, 0x1.ff08a67272fecp-1,
       0x1.f709b9bd9256ap-5, 0x1p+0, 0x1.becf8b1af57cfp-8, 0x1.08971e481a204p-13,
       -0x1.abdbe192b8811p-13, 0x1.08971e481a204p-13, 0x1.94993b9d128a7p-11, 0x1.6ea113599df9p-10,
       -0x1.abdbe192b8811p-13, 0x1.6ea113599df8fp-10, 0x1.f0cdf54e0e5bp-9}};
  for (int c = 0; c < 4; ++c) {
    const bool pose_velocity = c & 1, encoders = c < 2;
    SCOPED_TRACE(std::string(pose_velocity ? "pose_velocity" : "pose") +
                 (encoders ? ", encoders" : ", no encoders"));
    std::vector<int> flags;
    const std::vector<double> got = PlanarFilterRun(pose_velocity, encoders, &flags);
    EXPECT_EQ(flags, kFlags);
    ASSERT_EQ(got.size(), 15u);
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_NEAR(got[i], kGolden[c][i], 1e-12 * std::max(1.0, std::abs(kGolden[c][i]))) << i;
    }
  }
  // The 6-DoF filter keeps what the planar one drops: it is not the same filter.
  auto ekf = Make<Fusion>("ekf");
  RobotMotionEstimate v;
  v.valid = true;
  v.robot_prev_from_robot_cur =
      Motion(Eigen::Vector3d(0.063, 0.002, 0.01), Eigen::Vector3d(0.005, 0.002, 0.004));
  const auto outs = Drive(ekf.get(), 3, 2, 50, 52, [&](int) { return &v; });
  EXPECT_TRUE(outs.back().vision_used);
  EXPECT_GT(outs.back().world_from_robot.translation().z(), 0.001);
  EXPECT_LT(outs.back().world_from_robot.linear()(2, 2), 1.0 - 1e-6);
}

TEST(Ekf, SixDofEncodersOnlyEqualDeadReckoningInThePlane) {
  ParamValues enc;
  enc.Set("source", std::string("encoders"));
  auto dr = Make<Fusion>("dead_reckoning", enc);
  auto ekf = Make<Fusion>("ekf");  // 6-DoF by default
  auto planar = Make<Fusion>("ekf", EkfParams(true));
  // 50 frames of 3 samples on a left arc: the heading passes pi and wraps.
  const auto d1 = Drive(dr.get(), 50, 3, 90, 110, NoVision);
  const auto e1 = Drive(ekf.get(), 50, 3, 90, 110, NoVision);
  const auto p1 = Drive(planar.get(), 50, 3, 90, 110, NoVision);
  for (size_t k = 0; k < d1.size(); ++k) {
    const Eigen::Isometry3d& pose = e1[k].world_from_robot;
    EXPECT_LT((pose.translation() - d1[k].world_from_robot.translation()).norm(), 1e-9) << k;
    EXPECT_LT(RotationError(pose, d1[k].world_from_robot), 1e-9) << k;
    EXPECT_NEAR(pose.translation().z(), 0.0, 1e-12) << k;
    EXPECT_NEAR(pose.linear()(2, 2), 1.0, 1e-12) << k;  // no roll, no pitch
    // The wheel noise maps into (x, y, yaw) as in the planar filter; tilt noise stays out of it.
    const Eigen::Matrix3d& c = e1[k].covariance_xy_theta;
    const Eigen::Matrix3d& c_planar = p1[k].covariance_xy_theta;
    EXPECT_LE((c - c_planar).norm(), 1e-7 * c_planar.norm()) << k << "\n" << c << "\n" << c_planar;
  }
  EXPECT_GT(e1.back().covariance_xy_theta(2, 2), 0.0);
}

// A ramp: every frame the robot drives 1.2 m (by its encoders, which only see the distance along
// the ground), climbs 2.4 cm in its own frame (as on KITTI 06, where the robot frame of the level
// camera mount rises about 2.1 cm per metre) and pitches up by 0.5 mrad. Vision reports the true
// increments. The 6-DoF filter follows the climb; the planar one stays at z = 0. Then vision
// stops: the encoders alone carry the robot on along its own, now tilted, x axis, still climbing.
TEST(Ekf, SixDofFollowsARampThePlanarFilterFlattens) {
  const int64_t ticks = 1910;  // 1.2001 m a frame
  const double step_m = ticks * MetersPerTick();
  const double climb_m = 0.024, pitch_rate_rad = -0.0005;  // nose up: negative about y (left)
  RobotMotionEstimate inc;
  inc.valid = true;
  inc.robot_prev_from_robot_cur =
      Motion(Eigen::Vector3d(std::sqrt(step_m * step_m - climb_m * climb_m), 0, climb_m),
             Eigen::Vector3d(0, pitch_rate_rad, 0));
  const int ramp = 21, frames = 31;
  std::vector<Eigen::Isometry3d> truth(ramp, Eigen::Isometry3d::Identity());
  for (int k = 1; k < ramp; ++k) truth[k] = truth[k - 1] * inc.robot_prev_from_robot_cur;
  const double true_z = truth.back().translation().z();
  ASSERT_GT(true_z, 0.5);
  auto vision = [&](int k) { return k < ramp ? &inc : nullptr; };

  ParamValues exact;  // vision told (nearly) exact, as in VisionCorrectsBiasedEncoders
  exact.Set("vision_sigma_m", 0.001);
  exact.Set("vision_sigma_rad", 0.0005);
  auto ekf = Make<Fusion>("ekf", EkfParams(false, exact));
  const auto outs = Drive(ekf.get(), frames, 2, ticks / 2, ticks / 2, vision);
  const Eigen::Isometry3d& end = outs[ramp - 1].world_from_robot;
  EXPECT_NEAR(end.translation().z(), true_z, 0.02 * true_z);
  EXPECT_LT((end.translation() - truth.back().translation()).norm(), 0.02 * true_z);
  EXPECT_LT(RotationError(end, truth.back()), 1e-3);
  for (int k = 1; k < ramp; ++k) EXPECT_TRUE(outs[k].vision_used) << k;
  // Encoders only: forward along the robot's own x axis, which points up the slope.
  const double elevation_rad = std::asin(end.linear()(2, 0));  // of the robot's x axis
  EXPECT_GT(elevation_rad, 0.9 * (ramp - 1) * -pitch_rate_rad);
  const double tail_climb_m =
      outs.back().world_from_robot.translation().z() - end.translation().z();
  EXPECT_NEAR(tail_climb_m, (frames - ramp) * step_m * std::sin(elevation_rad), 1e-6);

  // With the default vision sigmas (0.02 m, 0.01 rad) the encoders' level prediction keeps a
  // share of every increment's climb and pitch (measured: 0.561 of 0.594 m).
  auto loose = Make<Fusion>("ekf");
  const double loose_z = Drive(loose.get(), ramp, 2, ticks / 2, ticks / 2, vision)
                             .back()
                             .world_from_robot.translation()
                             .z();
  EXPECT_GT(loose_z, 0.9 * true_z);
  EXPECT_LT(loose_z, true_z);

  auto planar = Make<Fusion>("ekf", EkfParams(true, exact));
  for (const FusionOutput& o : Drive(planar.get(), frames, 2, ticks / 2, ticks / 2, vision)) {
    EXPECT_EQ(o.world_from_robot.translation().z(), 0.0);
    EXPECT_NEAR(o.world_from_robot.linear()(2, 2), 1.0, 1e-15);
  }
}

// Without encoders the 6-DoF filter predicts the previous frame's fused increment: exact vision
// increments chain to the exact 6-DoF trajectory (a random-walk prediction would keep only
// 0.25 / (0.25 + 0.02^2) of every increment and fall behind a little more each frame), and a
// gross outlier is gated against the constant-velocity prediction.
TEST(Ekf, SixDofVisionOnlyChainsIncrements) {
  RobotMotionEstimate inc;
  inc.valid = true;
  inc.robot_prev_from_robot_cur =
      Motion(Eigen::Vector3d(0.3, 0.05, -0.02), Eigen::Vector3d(0.01, -0.015, 0.05));
  const int frames = 31;
  std::vector<Eigen::Isometry3d> truth(frames, Eigen::Isometry3d::Identity());
  for (int k = 1; k < frames; ++k) truth[k] = truth[k - 1] * inc.robot_prev_from_robot_cur;
  auto ekf = Make<Fusion>("ekf");
  const auto outs = DriveWithoutEncoders(ekf.get(), frames, [&](int) { return &inc; });
  for (int k = 1; k < frames; ++k) {
    EXPECT_TRUE(outs[k].vision_used) << k;
    EXPECT_LT((outs[k].world_from_robot.translation() - truth[k].translation()).norm(), 2e-3) << k;
    EXPECT_LT(RotationError(outs[k].world_from_robot, truth[k]), 5e-5) << k;
  }
  EXPECT_GT(truth.back().translation().norm(), 5.0);
  EXPECT_GT(std::abs(truth.back().translation().z()), 0.3);

  // A gross outlier at frame 10 (metres off, and turned): gated; the prediction (the previous
  // increment) stands in for it, so the trajectory goes on as if it had been exact.
  RobotMotionEstimate outlier = inc;
  outlier.robot_prev_from_robot_cur =
      Motion(Eigen::Vector3d(3.0, -2.0, 1.5), Eigen::Vector3d(0.0, 0.0, 0.3));
  auto gated = Make<Fusion>("ekf");
  const auto g =
      DriveWithoutEncoders(gated.get(), frames, [&](int k) { return k == 10 ? &outlier : &inc; });
  EXPECT_TRUE(g[10].vision_rejected);
  EXPECT_FALSE(g[10].vision_used);
  EXPECT_LT((g.back().world_from_robot.translation() - truth.back().translation()).norm(), 2e-3);
  ParamValues open;
  open.Set("gate_chi2_6dof", 0.0);
  auto ungated = Make<Fusion>("ekf", open);
  const auto u =
      DriveWithoutEncoders(ungated.get(), frames, [&](int k) { return k == 10 ? &outlier : &inc; });
  EXPECT_TRUE(u[10].vision_used);
  EXPECT_GT((u.back().world_from_robot.translation() - truth.back().translation()).norm(), 1.0);
}

// An increment that is right in the plane but jumps 0.5 m up and rolls 0.2 rad: the planar filter
// cannot see it (it keeps x, y, yaw) and takes it; the 6-DoF gate (chi^2, 6 dof) rejects it, and
// the rejected frame is exactly a frame without vision.
TEST(Ekf, SixDofGateRejectsAnOutOfPlaneOutlier) {
  RobotMotionEstimate good;
  good.valid = true;
  good.robot_prev_from_robot_cur.translation() = Eigen::Vector3d(100 * MetersPerTick(), 0, 0);
  RobotMotionEstimate jump = good;
  jump.robot_prev_from_robot_cur =
      Motion(Eigen::Vector3d(100 * MetersPerTick(), 0, 0.5), Eigen::Vector3d(0.2, 0, 0));
  auto vision = [&](int k) { return k == 5 ? &jump : &good; };
  auto ekf = Make<Fusion>("ekf");
  const auto outs = Drive(ekf.get(), 8, 2, 50, 50, vision);
  auto ref = Make<Fusion>("ekf");
  const auto ref_outs =
      Drive(ref.get(), 8, 2, 50, 50, [&](int k) { return k == 5 ? nullptr : &good; });
  EXPECT_TRUE(outs[5].vision_rejected);
  EXPECT_TRUE(outs[4].vision_used);
  EXPECT_TRUE(outs[6].vision_used);
  for (size_t k = 0; k < outs.size(); ++k) {
    EXPECT_TRUE(outs[k].world_from_robot.isApprox(ref_outs[k].world_from_robot, 1e-12)) << k;
  }
  EXPECT_NEAR(outs.back().world_from_robot.translation().z(), 0.0, 1e-9);
  // A smaller lift, within the gate, is taken: the filter does move out of the plane.
  RobotMotionEstimate lift = good;
  lift.robot_prev_from_robot_cur.translation().z() = 0.03;
  auto lifted = Make<Fusion>("ekf");
  const auto l = Drive(lifted.get(), 8, 2, 50, 50, [&](int k) { return k == 5 ? &lift : &good; });
  EXPECT_TRUE(l[5].vision_used);
  EXPECT_GT(l[5].world_from_robot.translation().z(), 0.002);

  auto planar = Make<Fusion>("ekf", EkfParams(true));
  const auto p = Drive(planar.get(), 8, 2, 50, 50, vision);
  EXPECT_TRUE(p[5].vision_used);
  EXPECT_FALSE(p[5].vision_rejected);
}

// The 6-DoF filter weighs vision with the estimator's full 6x6 covariance (translation in the
// previous robot frame, then the rotation vector): a 1 cm lift and a 10 mrad roll that the
// estimator reports as (nearly) exact are taken whole; the same estimate without its covariance
// (vision_sigma_*) is mostly overruled by the encoders' level prediction; one that reports z as
// unknown barely moves z, and is not gated although it is 0.5 m off (without it, it is).
TEST(Ekf, SixDofUsesTheVisionCovariance) {
  RobotMotionEstimate good;
  good.valid = true;
  good.robot_prev_from_robot_cur.translation() = Eigen::Vector3d(100 * MetersPerTick(), 0, 0);
  RobotMotionEstimate sure = good;
  sure.robot_prev_from_robot_cur =
      Motion(Eigen::Vector3d(100 * MetersPerTick(), 0, 0.01), Eigen::Vector3d(0.01, 0, 0));
  sure.has_covariance = true;
  sure.covariance = Eigen::Matrix<double, 6, 6>::Identity() * 4e-4;
  sure.covariance(2, 2) = 1e-10;  // z
  sure.covariance(3, 3) = 1e-10;  // rotation about x (roll)
  auto lift = [&](const RobotMotionEstimate* v) {
    return [v, &good](int k) { return k == 3 ? v : &good; };
  };
  auto ekf = Make<Fusion>("ekf");
  const Eigen::Isometry3d with_cov =
      Drive(ekf.get(), 4, 2, 50, 50, lift(&sure)).back().world_from_robot;
  EXPECT_NEAR(with_cov.translation().z(), 0.01, 1e-5);
  EXPECT_NEAR(std::atan2(with_cov.linear()(2, 1), with_cov.linear()(2, 2)), 0.01, 1e-5);
  ParamValues no_cov;
  no_cov.Set("use_vision_covariance", false);
  auto sigmas = Make<Fusion>("ekf", no_cov);
  const Eigen::Isometry3d without =
      Drive(sigmas.get(), 4, 2, 50, 50, lift(&sure)).back().world_from_robot;
  EXPECT_LT(without.translation().z(), 0.5 * 0.01);
  EXPECT_LT(std::atan2(without.linear()(2, 1), without.linear()(2, 2)), 0.5 * 0.01);

  RobotMotionEstimate unsure = sure;
  unsure.robot_prev_from_robot_cur.translation().z() = 0.5;
  unsure.covariance(2, 2) = 1.0;
  auto loose = Make<Fusion>("ekf");
  const auto outs = Drive(loose.get(), 4, 2, 50, 50, lift(&unsure));
  EXPECT_TRUE(outs[3].vision_used);
  EXPECT_LT(outs[3].world_from_robot.translation().z(), 0.01);
  auto gated = Make<Fusion>("ekf", no_cov);
  EXPECT_TRUE(Drive(gated.get(), 4, 2, 50, 50, lift(&unsure))[3].vision_rejected);
}

// Encoders whose heading change is wrong by a few mrad a frame against exact vision increments
// with a PnP-like covariance (3 mm, 0.3 mrad), on KITTI 06's scale: 1.2 m a frame, the robot
// frame climbing 2.4 cm a frame, which the encoders cannot see. The wheels count 2.0 % (left) and
// 1.7 % (right) short, so dead reckoning turns left by 7.5 mrad a frame. Frame 1 has no vision
// (as on KITTI 06, where the first estimate is gated): its attitude uncertainty (a few hundredths
// of a radian) stays for good, since vision only measures increments, and with it that of every
// later position (that uncertainty times the distance from the start), along the rigid motions
// of the whole trajectory, which no relative measurement can see. From frame 2 on every fused
// increment must be vision's: no heading change, no sideways motion, the climb, no roll, as the
// planar filter does in the plane. (The 6-DoF filter's iterated update used to relinearise its
// Euler-chart Jacobian where the current pose had moved and the clone had not, which made the
// relative measurement seem to see those rigid motions: every frame then turned both poses
// about the start, here by up to 0.2 mrad of heading and 4 mm sideways a frame, 4 mrad of roll
// and 8 cm sideways after 40 frames; on KITTI 06, 0.1-0.5 m sideways a frame.)
TEST(Ekf, SixDofFollowsVisionHeadingAgainstScaledEncoders) {
  const int64_t ticks = 1910;  // 1.2 m a frame
  const double step_m = ticks * MetersPerTick(), climb_m = 0.024;
  RobotMotionEstimate truth;
  truth.valid = true;
  truth.robot_prev_from_robot_cur.translation() =
      Eigen::Vector3d(std::sqrt(step_m * step_m - climb_m * climb_m), 0, climb_m);
  truth.has_covariance = true;
  truth.covariance.setZero();
  truth.covariance.diagonal() << 9e-6, 9e-6, 9e-6, 9e-8, 9e-8, 9e-8;
  const int64_t left = 1872, right = 1878;  // 2.0 % and 1.7 % short
  ASSERT_NEAR((right - left) * MetersPerTick() / Robot().wheel_base_m, 0.0075, 1e-4);
  const int frames = 41;
  auto vision = [&](int k) { return k == 1 ? nullptr : &truth; };
  for (const bool planar : {true, false}) {
    SCOPED_TRACE(FilterName(planar));
    auto ekf = Make<Fusion>("ekf", EkfParams(planar));
    const auto outs = Drive(ekf.get(), frames, 1, left, right, vision);
    for (int k = 2; k < frames; ++k) {
      EXPECT_TRUE(outs[k].vision_used) << k;
      const Eigen::Isometry3d inc =
          outs[k - 1].world_from_robot.inverse() * outs[k].world_from_robot;
      EXPECT_LT(std::abs(inc.translation().y()), 1e-3) << k;
      EXPECT_LT(std::abs(std::atan2(inc.linear()(1, 0), inc.linear()(0, 0))), 2e-5) << k;
      if (!planar) {
        EXPECT_NEAR(inc.translation().z(), climb_m, 1e-3) << k;
        const Eigen::Matrix3d& r = outs[k].world_from_robot.linear();
        EXPECT_LT(std::abs(std::atan2(r(2, 1), r(2, 2))), 1e-4) << k;  // roll
      }
    }
    const Eigen::Isometry3d rel = outs[1].world_from_robot.inverse() * outs.back().world_from_robot;
    EXPECT_LT(std::abs(rel.translation().y()), 0.01);
    EXPECT_LT(RotationError(outs[1].world_from_robot, outs.back().world_from_robot), 2e-4);
  }
}

// ---------------------------------------------------------------------------------------------
// Odometry poses (no ticks): FusionInput::odometry_increment.

// Drives a fusion plugin with one odometry increment per frame (no RobotModel, no ticks):
// `increment` for every frame after the first, with or without `covariance`.
template <class VisionFn>
std::vector<FusionOutput> DriveIncrements(Fusion* fusion, int frames,
                                          const Eigen::Isometry3d& increment,
                                          const Eigen::Matrix<double, 6, 6>* covariance,
                                          VisionFn vision) {
  std::vector<FusionOutput> outs;
  for (int k = 0; k < frames; ++k) {
    OdometryIncrement inc;
    inc.kind = OdometryIncrement::Kind::kPoses;
    inc.samples = 1;
    inc.robot_prev_from_robot_cur = increment;
    if (covariance != nullptr) {
      inc.covariance = *covariance;
      inc.has_covariance = true;
    }
    FusionInput in;
    in.t_ns = k * kFrameNs;
    in.first_frame = k == 0;
    in.odometry_increment = k == 0 ? nullptr : &inc;
    in.vision = k == 0 ? nullptr : vision(k);
    outs.push_back(fusion->Update(in));
  }
  return outs;
}

TEST(OdometryIncrement, DeadReckoningAndEkfWithoutVisionComposeTheIncrements) {
  // An arc: 5 cm forward turning 0.02 rad per frame, 30 frames.
  const Eigen::Isometry3d arc = ToIsometry(PlanarDelta{0.05, 0.0005, 0.02});
  Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
  for (int k = 1; k < 30; ++k) expected = expected * arc;
  ParamValues enc;
  enc.Set("source", std::string("encoders"));
  auto dr = Make<Fusion>("dead_reckoning", enc);
  EXPECT_TRUE(DriveIncrements(dr.get(), 30, arc, nullptr, NoVision)
                  .back()
                  .world_from_robot.isApprox(expected, 1e-12));
  for (const bool planar : {true, false}) {
    for (const bool velocity : {false, true}) {
      if (velocity && !planar) continue;
      SCOPED_TRACE(std::string(FilterName(planar)) + (velocity ? " pose_velocity" : ""));
      ParamValues p;
      if (velocity) p.Set("state", std::string("pose_velocity"));
      auto ekf = Make<Fusion>("ekf", EkfParams(planar, p));
      const auto outs = DriveIncrements(ekf.get(), 30, arc, nullptr, NoVision);
      EXPECT_TRUE(outs.back().world_from_robot.isApprox(expected, 1e-9));
      // The parameters' noise (no covariance given) accumulates.
      EXPECT_GT(outs.back().covariance_xy_theta(1, 1), outs[5].covariance_xy_theta(1, 1));
      EXPECT_GT(outs[5].covariance_xy_theta(2, 2), 0.0);
    }
  }
}

TEST(OdometryIncrement, EkfWeighsTheIncrementByItsCovariance) {
  // The odometry says 5 cm per frame, vision 6 cm (noise-free, sigma 1 cm / 0.01 rad): with the
  // default odometry noise (no covariance) the fused step lies between them, with a tight
  // covariance (1 mm) it stays at the odometry's, with a loose one (10 cm) it goes to vision's.
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.translation().x() = 0.05;
  RobotMotionEstimate vision;
  vision.valid = true;
  vision.robot_prev_from_robot_cur.translation().x() = 0.06;
  ParamValues vp;
  vp.Set("vision_sigma_m", 0.01);
  vp.Set("vision_sigma_rad", 0.01);
  const Eigen::Matrix<double, 6, 6> tight = Eigen::Matrix<double, 6, 6>::Identity() * 1e-6;
  const Eigen::Matrix<double, 6, 6> loose = Eigen::Matrix<double, 6, 6>::Identity() * 1e-2;
  const auto v = [&](int) { return &vision; };
  for (const bool planar : {true, false}) {
    SCOPED_TRACE(FilterName(planar));
    auto a = Make<Fusion>("ekf", EkfParams(planar, vp));
    auto b = Make<Fusion>("ekf", EkfParams(planar, vp));
    auto c = Make<Fusion>("ekf", EkfParams(planar, vp));
    const double x_default =
        DriveIncrements(a.get(), 11, step, nullptr, v).back().world_from_robot.translation().x();
    const double x_tight =
        DriveIncrements(b.get(), 11, step, &tight, v).back().world_from_robot.translation().x();
    const double x_loose =
        DriveIncrements(c.get(), 11, step, &loose, v).back().world_from_robot.translation().x();
    EXPECT_NEAR(x_tight, 0.5, 0.01);
    EXPECT_NEAR(x_loose, 0.6, 0.01);
    EXPECT_GT(x_default, 0.5 + 0.02);
    EXPECT_LT(x_default, 0.6 - 0.005);
    // use_odometry_covariance: false ignores the tight covariance: the default run again.
    ParamValues ignore = vp;
    ignore.Set("use_odometry_covariance", false);
    auto d = Make<Fusion>("ekf", EkfParams(planar, ignore));
    EXPECT_DOUBLE_EQ(
        DriveIncrements(d.get(), 11, step, &tight, v).back().world_from_robot.translation().x(),
        x_default);
  }
}

TEST(OdometryIncrement, EkfRefusesNoiselessOdometryParameters) {
  ParamValues p;
  p.Set("odometry_var_m2_per_m", 0.0);
  p.Set("odometry_sigma_floor_m", 0.0);
  EXPECT_THROW(Make<Fusion>("ekf", EkfParams(false, p)), std::exception);
  ParamValues r;
  r.Set("odometry_var_rad2_per_rad", 0.0);
  r.Set("odometry_var_rad2_per_m", 0.0);
  r.Set("odometry_sigma_floor_rad", 0.0);
  EXPECT_THROW(Make<Fusion>("ekf", EkfParams(true, r)), std::exception);
  // One rate left is enough.
  ParamValues ok;
  ok.Set("odometry_sigma_floor_m", 0.0);
  EXPECT_NO_THROW(Make<Fusion>("ekf", EkfParams(false, ok)));
}

}  // namespace
}  // namespace stereobench
