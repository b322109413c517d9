// Encoder simulation from ground truth (datasets/simulated_encoders.h) on constructed trajectories
// with known answers.
#include "stereobench/datasets/simulated_encoders.h"

#include "stereobench/error.h"
#include "stereobench/kinematics.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>

namespace stereobench {
namespace {

// A differential-drive path of constant-velocity pieces (forward speed m/s, turn rate rad/s),
// integrated in closed form at 10 Hz: straight, left arc, reverse right arc, turn on the spot.
std::vector<TimedPose> ArcPath(int64_t* t_end_ns = nullptr) {
  struct Piece {
    double v_mps, w_radps, seconds;
  };
  const Piece pieces[] = {{1.0, 0.0, 2.0}, {0.8, 0.5, 3.0}, {-0.5, -0.3, 2.0}, {0.0, 1.0, 1.0}};
  std::vector<TimedPose> out;
  double x = 0, y = 0, theta = 0;
  int64_t t_ns = 0;
  out.push_back({t_ns, PlanarPose(x, y, theta)});
  const double dt = 0.1;
  for (const Piece& p : pieces) {
    for (int k = 0; k < std::lround(p.seconds / dt); ++k) {
      if (std::abs(p.w_radps) < 1e-12) {
        x += p.v_mps * dt * std::cos(theta);
        y += p.v_mps * dt * std::sin(theta);
      } else {
        const double r = p.v_mps / p.w_radps;
        x += r * (std::sin(theta + p.w_radps * dt) - std::sin(theta));
        y -= r * (std::cos(theta + p.w_radps * dt) - std::cos(theta));
      }
      theta += p.w_radps * dt;
      t_ns += 100000000;
      out.push_back({t_ns, PlanarPose(x, y, theta)});
    }
  }
  if (t_end_ns != nullptr) *t_end_ns = t_ns;
  return out;
}

std::vector<int64_t> Times(const std::vector<TimedPose>& poses) {
  std::vector<int64_t> t;
  for (const TimedPose& p : poses) t.push_back(p.t_ns);
  return t;
}

SimulatedEncoderOptions Exact(double ticks_per_rev) {
  SimulatedEncoderOptions o;
  o.robot = RobotModel{0.1, 0.5, ticks_per_rev};
  o.noise_per_m = 0.0;
  o.scale_error = 0.0;
  return o;
}

// Integrates the ticks from the first sample; returns the planar pose at every sample.
std::vector<Eigen::Isometry3d> Integrate(const RobotModel& robot,
                                         const std::vector<WheelOdometrySample>& ticks) {
  std::vector<Eigen::Isometry3d> out{Eigen::Isometry3d::Identity()};
  for (size_t i = 1; i < ticks.size(); ++i) {
    out.push_back(out.back() * IntegrateOdometry(robot, ticks[i - 1], {ticks[i]}));
  }
  return out;
}

TEST(SimulatedEncoders, ZeroNoiseReproducesArcsWithinRounding) {
  const std::vector<TimedPose> gt = ArcPath();
  for (double ticks_per_rev : {1e7, 1024.0}) {
    const SimulatedEncoderOptions o = Exact(ticks_per_rev);
    const std::vector<WheelOdometrySample> ticks = SimulateEncoders(gt, Times(gt), o);
    ASSERT_EQ(ticks.size(), gt.size());
    EXPECT_EQ(ticks[0].left_ticks, 0);
    EXPECT_EQ(ticks[0].right_ticks, 0);
    const std::vector<Eigen::Isometry3d> poses = Integrate(o.robot, ticks);
    // Rounding bound: each cumulative count is within half a tick, so the heading (difference of
    // the counts over the wheel base) within one tick / wheel base, and each step's distance
    // within one tick; the position error is at most the sum of the step errors plus the
    // heading error carried over the path.
    const double m_per_tick = 2 * M_PI * o.robot.wheel_radius_m / ticks_per_rev;
    const double heading_bound = m_per_tick / o.robot.wheel_base_m + 1e-12;
    double path_m = 0;
    for (size_t i = 0; i < gt.size(); ++i) {
      double x, y, theta, gx, gy, gtheta;
      PlanarFromPose(poses[i], &x, &y, &theta);
      PlanarFromPose(gt[i].pose, &gx, &gy, &gtheta);
      if (i > 0) path_m += (gt[i].pose.translation() - gt[i - 1].pose.translation()).norm();
      EXPECT_NEAR(std::remainder(theta - gtheta, 2 * M_PI), 0.0, heading_bound)
          << "ticks/rev " << ticks_per_rev << " sample " << i;
      EXPECT_NEAR(std::hypot(x - gx, y - gy), 0.0, i * m_per_tick + path_m * heading_bound + 1e-9)
          << "ticks/rev " << ticks_per_rev << " sample " << i;
    }
    if (ticks_per_rev > 1e6) {
      // Fine ticks: the final pose to a fraction of a millimetre after 7 m and 1.6 rad.
      double x, y, theta, gx, gy, gtheta;
      PlanarFromPose(poses.back(), &x, &y, &theta);
      PlanarFromPose(gt.back().pose, &gx, &gy, &gtheta);
      EXPECT_NEAR(x, gx, 1e-4);
      EXPECT_NEAR(y, gy, 1e-4);
      EXPECT_NEAR(theta, gtheta, 1e-6);
    }
  }
}

TEST(SimulatedEncoders, WheelTicksOfKnownMotions) {
  // 1 m straight, then a quarter turn on the spot: by hand with 0.1 m wheels and 0.5 m base,
  // 1000 ticks/rev: 1 m = 1000 / (2 pi 0.1) = 1591.55 ticks per wheel; turning by pi/2 moves
  // each wheel by pi/2 * 0.25 m = 0.3927 m = 625 ticks, left backwards, right forwards.
  const std::vector<TimedPose> gt = {{0, PlanarPose(0, 0, 0)},
                                     {1000000000, PlanarPose(1, 0, 0)},
                                     {2000000000, PlanarPose(1, 0, M_PI / 2)}};
  const std::vector<WheelOdometrySample> ticks = SimulateEncoders(gt, Times(gt), Exact(1000));
  ASSERT_EQ(ticks.size(), 3u);
  EXPECT_EQ(ticks[1].left_ticks, 1592);
  EXPECT_EQ(ticks[1].right_ticks, 1592);
  EXPECT_EQ(ticks[2].left_ticks, std::llround(1591.549 - 625.0));
  EXPECT_EQ(ticks[2].right_ticks, std::llround(1591.549 + 625.0));
  // Reversing: the arc length is negative.
  const std::vector<TimedPose> back = {{0, PlanarPose(0, 0, 0)}, {1, PlanarPose(-1, 0, 0)}};
  const std::vector<WheelOdometrySample> rev = SimulateEncoders(back, Times(back), Exact(1000));
  EXPECT_EQ(rev[1].left_ticks, -1592);
  EXPECT_EQ(rev[1].right_ticks, -1592);
}

TEST(SimulatedEncoders, ScaleErrorAndSeededNoise) {
  const std::vector<TimedPose> gt = {{0, PlanarPose(0, 0, 0)}, {1000000000, PlanarPose(2, 0, 0)}};
  SimulatedEncoderOptions o = Exact(1e6);
  o.scale_error = 0.02;
  const auto scaled = SimulateEncoders(gt, Times(gt), o);
  const double m_per_tick = 2 * M_PI * 0.1 / 1e6;
  EXPECT_NEAR(scaled[1].left_ticks * m_per_tick, 2.04, 1e-5);

  // A long straight path in 0.1 m steps: the per-step wheel error has standard deviation
  // noise_per_m * 0.1 m and zero mean.
  std::vector<TimedPose> line;
  for (int i = 0; i <= 20000; ++i) line.push_back({i * 1000000LL, PlanarPose(0.1 * i, 0, 0)});
  SimulatedEncoderOptions noisy = Exact(1e7);
  noisy.noise_per_m = 0.05;
  noisy.seed = 7;
  const auto a = SimulateEncoders(line, Times(line), noisy);
  const auto b = SimulateEncoders(line, Times(line), noisy);
  noisy.seed = 8;
  const auto c = SimulateEncoders(line, Times(line), noisy);
  double sum = 0, sum2 = 0;
  const double m_per_tick_fine = 2 * M_PI * 0.1 / 1e7;
  bool all_equal = true, any_differs = false;
  for (size_t i = 1; i < a.size(); ++i) {
    const double err_m = (a[i].left_ticks - a[i - 1].left_ticks) * m_per_tick_fine - 0.1;
    sum += err_m;
    sum2 += err_m * err_m;
    all_equal =
        all_equal && a[i].left_ticks == b[i].left_ticks && a[i].right_ticks == b[i].right_ticks;
    any_differs = any_differs || a[i].left_ticks != c[i].left_ticks;
  }
  const double n = static_cast<double>(a.size() - 1);
  const double mean = sum / n, stddev = std::sqrt(sum2 / n - mean * mean);
  const double sigma = 0.05 * 0.1;
  EXPECT_NEAR(stddev, sigma, 0.03 * sigma);          // 20000 samples: ~0.5 % standard error
  EXPECT_NEAR(mean, 0.0, 5 * sigma / std::sqrt(n));  // 5 standard errors
  EXPECT_TRUE(all_equal);
  EXPECT_TRUE(any_differs);
}

TEST(SimulatedEncoders, RateSamplingInterpolatesGroundTruth) {
  int64_t t_end = 0;
  const std::vector<TimedPose> gt = ArcPath(&t_end);
  const std::vector<int64_t> frame_t = Times(gt);
  EXPECT_EQ(EncoderSampleTimes(frame_t, 0.0), frame_t);
  const std::vector<int64_t> t = EncoderSampleTimes(frame_t, 50.0);
  ASSERT_EQ(t.size(), static_cast<size_t>(t_end / 20000000 + 1));  // every 20 ms, both ends
  EXPECT_EQ(t.front(), 0);
  EXPECT_EQ(t.back(), t_end);
  EXPECT_EQ(t[7], 140000000);
  SimulatedEncoderOptions o = Exact(1e7);
  const auto ticks = SimulateEncoders(gt, t, o);
  ASSERT_EQ(ticks.size(), t.size());
  // On the straight first piece linear interpolation is exact: 1 m/s for 0.14 s = 0.14 m.
  const double m_per_tick = 2 * M_PI * 0.1 / 1e7;
  EXPECT_NEAR(ticks[7].left_ticks * m_per_tick, 0.14, 1e-6);
  // Interpolated in between, the ticks still reproduce the ground truth at frame times (the
  // interpolated path is a chord of each 10 Hz arc, so within a tiny sagitta error).
  const std::vector<Eigen::Isometry3d> poses = Integrate(o.robot, ticks);
  for (size_t i = 0; i < t.size(); i += 5) {  // every 5th 50 Hz sample is a frame
    double x, y, theta, gx, gy, gtheta;
    PlanarFromPose(poses[i], &x, &y, &theta);
    PlanarFromPose(gt[i / 5].pose, &gx, &gy, &gtheta);
    EXPECT_NEAR(std::hypot(x - gx, y - gy), 0.0, 5e-3) << i;
    EXPECT_NEAR(std::remainder(theta - gtheta, 2 * M_PI), 0.0, 1e-5) << i;
  }
}

TEST(SimulatedEncoders, InterpolatePoseByHand) {
  TimedPose a{100, Eigen::Isometry3d::Identity()};
  TimedPose b{300, PlanarPose(2.0, -4.0, M_PI / 2)};
  const Eigen::Isometry3d mid = InterpolatePose(a, b, 150);  // a quarter of the way
  EXPECT_TRUE(mid.translation().isApprox(Eigen::Vector3d(0.5, -1.0, 0.0), 1e-12));
  double x, y, theta;
  PlanarFromPose(mid, &x, &y, &theta);
  EXPECT_NEAR(theta, M_PI / 8, 1e-12);
  const std::vector<TimedPose> trajectory = {a, b};
  EXPECT_FALSE(InterpolateTrajectory(trajectory, 99).has_value());
  EXPECT_FALSE(InterpolateTrajectory(trajectory, 301).has_value());
  EXPECT_TRUE(InterpolateTrajectory(trajectory, 300)->isApprox(b.pose, 1e-12));
  EXPECT_TRUE(InterpolateTrajectory(trajectory, 150)->isApprox(mid, 1e-12));
}

TEST(SimulatedEncoders, ValidationAndErrors) {
  SimulatedEncoderOptions defaults;
  EXPECT_NO_THROW(ValidateSimulatedEncoderOptions(defaults));
  auto config_error = [](SimulatedEncoderOptions o) -> std::string {
    try {
      ValidateSimulatedEncoderOptions(o);
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kConfig);
      return e.what();
    }
    return "";
  };
  SimulatedEncoderOptions o;
  o.noise_per_m = -0.1;
  EXPECT_NE(config_error(o).find("encoder_noise_per_m = -0.1, must be >= 0"), std::string::npos);
  o = defaults;
  o.robot.wheel_radius_m = 0;
  EXPECT_NE(config_error(o).find("wheel_radius_m = 0, must be > 0"), std::string::npos);
  o = defaults;
  o.robot.wheel_base_m = -1;
  EXPECT_NE(config_error(o).find("wheel_base_m = -1, must be > 0"), std::string::npos);
  o = defaults;
  o.robot.ticks_per_rev = 0;
  EXPECT_NE(config_error(o).find("ticks_per_rev = 0, must be >= 1"), std::string::npos);
  o = defaults;
  o.scale_error = -1;
  EXPECT_NE(config_error(o).find("encoder_scale_error = -1, must be > -1"), std::string::npos);
  o = defaults;
  o.rate_hz = -5;
  EXPECT_NE(config_error(o).find("encoder_rate_hz = -5, must be >= 0"), std::string::npos);

  const std::vector<TimedPose> gt = {{0, PlanarPose(0, 0, 0)}, {10, PlanarPose(1, 0, 0)}};
  try {
    SimulateEncoders(gt, {0, 11}, defaults);
    ADD_FAILURE() << "no error for a sample outside the ground truth";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInput);
    EXPECT_NE(std::string(e.what()).find("outside the ground truth's time span [0, 10]"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(SimulateEncoders(gt, {5, 5}, defaults), Error);
}

TEST(SimulatedEncoders, NoteStatesTheModel) {
  SimulatedEncoderOptions o;
  o.robot = RobotModel{0.25, 1.5, 4096};
  o.noise_per_m = 0.02;
  o.scale_error = 0.003;
  o.seed = 42;
  o.rate_hz = 100;
  const std::string note = DescribeSimulatedEncoders(o);
  for (const char* part :
       {"simulated from ground truth", "wheel radius 0.25 m", "wheel base 1.5 m", "4096 ticks/rev",
        "noise 0.02 m per metre", "scale error 0.003", "100 Hz", "seed 42"}) {
    EXPECT_NE(note.find(part), std::string::npos) << part << " not in: " << note;
  }
}

}  // namespace
}  // namespace stereobench
