// Encoder simulation from ground truth (datasets/simulated_encoders.h) on constructed trajectories
// with known answers.
#include "stereobench/datasets/simulated_encoders.h"

#include "stereobench/error.h"
#include "stereobench/kinematics.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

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

// Exact ticks: no faults, no noise. The defaults now carry realistic faults (drawn wheel scale
// errors, turn slip, slip events), so the tests of the exact kinematics, which before needed only
// zero noise and scale error, also switch the faults off.
SimulatedEncoderOptions Exact(double ticks_per_rev) {
  SimulatedEncoderOptions o;
  o.robot = RobotModel{0.1, 0.5, ticks_per_rev};
  o.faults = EncoderFaults::kNone;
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

// A straight run along x of `length_m` in `steps` equal steps, `dt_ns` apart.
std::vector<TimedPose> StraightRun(double length_m, int steps, int64_t dt_ns) {
  std::vector<TimedPose> out;
  for (int i = 0; i <= steps; ++i) {
    out.push_back({i * dt_ns, PlanarPose(length_m * i / steps, 0, 0)});
  }
  return out;
}

// The planar pose the ticks integrate to at the last sample.
void FinalPose(const RobotModel& robot, const std::vector<WheelOdometrySample>& ticks, double* x,
               double* y, double* theta) {
  PlanarFromPose(Integrate(robot, ticks).back(), x, y, theta);
}

// The text DescribeSimulatedEncoders gives a relative fault: "+2.13 %" (6 significant digits).
std::string Percent(double v) {
  std::ostringstream s;
  s.precision(6);
  s << (v >= 0 ? "+" : "") << 100.0 * v << " %";
  return s.str();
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
  o = defaults;
  o.scale_error_left = -1;
  EXPECT_NE(config_error(o).find("encoder_scale_error_left = -1, must be > -1"), std::string::npos);
  o = defaults;
  o.scale_error_right = -1.5;
  EXPECT_NE(config_error(o).find("encoder_scale_error_right = -1.5, must be > -1"),
            std::string::npos);
  o = defaults;
  o.turn_slip = -2;
  EXPECT_NE(config_error(o).find("encoder_turn_slip = -2, must be > -1"), std::string::npos);
  o = defaults;
  o.slip_event_rate_hz = -0.5;
  EXPECT_NE(config_error(o).find("encoder_slip_event_rate_hz = -0.5, must be >= 0"),
            std::string::npos);
  o = defaults;
  o.slip_event_m = -0.01;
  EXPECT_NE(config_error(o).find("encoder_slip_event_m = -0.01, must be >= 0"), std::string::npos);
  o = defaults;
  o.faults = static_cast<EncoderFaults>(7);
  EXPECT_NE(config_error(o).find("encoder_faults = 7, must be realistic or none"),
            std::string::npos);
  // Unset faults are valid, and so are given ones just inside their ranges.
  o = defaults;
  o.scale_error_left = -0.99;
  o.scale_error_right = 0.5;
  o.turn_slip = -0.5;
  o.slip_event_rate_hz = 0;
  o.slip_event_m = 0;
  EXPECT_EQ(config_error(o), "");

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

TEST(SimulatedEncoders, FaultsNoneGiveTheFormerModelsTicks) {
  // The ticks the implementation before the realistic faults gave for these options (noise 1 %
  // per metre, common scale error 1 %, seed 7; its output on ArcPath, recorded): with faults
  // none the same seed still means the same ticks, so old results can be reproduced.
  const std::vector<TimedPose> gt = ArcPath();
  SimulatedEncoderOptions o = Exact(10000);
  o.noise_per_m = 0.01;
  o.scale_error = 0.01;
  o.seed = 7;
  const std::vector<WheelOdometrySample> ticks = SimulateEncoders(gt, Times(gt), o);
  ASSERT_EQ(ticks.size(), 81u);
  EXPECT_EQ(ticks[40].left_ticks, 53987);
  EXPECT_EQ(ticks[40].right_ticks, 61942);
  EXPECT_EQ(ticks.back().left_ticks, 47180);
  EXPECT_EQ(ticks.back().right_ticks, 62400);
  uint64_t hash = 1469598103934665603ULL;  // FNV-1a over every count
  for (const WheelOdometrySample& s : ticks) {
    hash = (hash ^ static_cast<uint64_t>(s.left_ticks)) * 1099511628211ULL;
    hash = (hash ^ static_cast<uint64_t>(s.right_ticks)) * 1099511628211ULL;
  }
  EXPECT_EQ(hash, 10865068198191626301ULL);
  // And the faults resolve to nothing.
  const SimulatedEncoderFaults f = ResolveSimulatedEncoderFaults(o);
  EXPECT_EQ(f.scale_error_left, 0.0);
  EXPECT_EQ(f.scale_error_right, 0.0);
  EXPECT_EQ(f.turn_slip, 0.0);
  EXPECT_EQ(f.slip_event_rate_hz, 0.0);
  EXPECT_FALSE(f.scale_error_left_drawn || f.scale_error_right_drawn || f.turn_slip_drawn);
}

TEST(SimulatedEncoders, DrawnFaultsAreRealisticForEverySeed) {
  // Over many seeds: both wheels off by 1-3 % with the same sign, at most 0.3 % apart (the brief
  // allows about 0.5 %), the turn slip 2-4 % of either sign, slip events at 0.1 Hz, and the
  // draws spread over those ranges (not a constant).
  double min_mean = 1, max_mean = 0, max_difference = 0;
  int positive = 0, turn_positive = 0, seeds = 0;
  for (uint64_t seed = 0; seed < 2000; ++seed, ++seeds) {
    SimulatedEncoderOptions o;
    o.seed = seed;
    const SimulatedEncoderFaults f = ResolveSimulatedEncoderFaults(o);
    ASSERT_TRUE(f.scale_error_left_drawn && f.scale_error_right_drawn && f.turn_slip_drawn);
    const double l = f.scale_error_left, r = f.scale_error_right;
    ASSERT_GT(l * r, 0.0) << "seed " << seed << ": " << l << " " << r;
    ASSERT_GE(std::abs(l), 0.01 - 1e-12) << seed;
    ASSERT_LE(std::abs(l), 0.03 + 1e-12) << seed;
    ASSERT_GE(std::abs(r), 0.01 - 1e-12) << seed;
    ASSERT_LE(std::abs(r), 0.03 + 1e-12) << seed;
    ASSERT_LE(std::abs(r - l), 0.003 + 1e-12) << seed;
    ASSERT_GE(std::abs(f.turn_slip), 0.02 - 1e-12) << seed;
    ASSERT_LE(std::abs(f.turn_slip), 0.04 + 1e-12) << seed;
    ASSERT_EQ(f.slip_event_rate_hz, 0.1);
    ASSERT_EQ(f.slip_event_m, 0.02);
    positive += l > 0;
    turn_positive += f.turn_slip > 0;
    min_mean = std::min(min_mean, 0.5 * std::abs(l + r));
    max_mean = std::max(max_mean, 0.5 * std::abs(l + r));
    max_difference = std::max(max_difference, std::abs(r - l));
  }
  EXPECT_NEAR(positive, seeds / 2, 150);  // either sign, about equally often
  EXPECT_NEAR(turn_positive, seeds / 2, 150);
  EXPECT_LT(min_mean, 0.012);
  EXPECT_GT(max_mean, 0.028);
  EXPECT_GT(max_difference, 0.0029);

  // The draws are the same on every standard library: seed 1's values, pinned (mt19937_64 and
  // the transforms here are specified to the bit).
  SimulatedEncoderOptions seed1;
  const SimulatedEncoderFaults f1 = ResolveSimulatedEncoderFaults(seed1);
  EXPECT_NEAR(f1.scale_error_left, -0.020574964601003477, 1e-15);
  EXPECT_NEAR(f1.scale_error_right, -0.022383110862824331, 1e-15);
  EXPECT_NEAR(f1.turn_slip, -0.035930005180364752, 1e-15);

  // A given value replaces its draw and leaves the other draws as they were; noise, rate and
  // robot do not move them either.
  SimulatedEncoderOptions given = seed1;
  given.scale_error_left = 0.05;
  given.noise_per_m = 0.03;
  given.robot.wheel_base_m = 0.4;
  given.slip_event_rate_hz = 2.0;
  const SimulatedEncoderFaults g = ResolveSimulatedEncoderFaults(given);
  EXPECT_EQ(g.scale_error_left, 0.05);
  EXPECT_FALSE(g.scale_error_left_drawn);
  EXPECT_EQ(g.scale_error_right, f1.scale_error_right);
  EXPECT_EQ(g.turn_slip, f1.turn_slip);
  EXPECT_EQ(g.slip_event_rate_hz, 2.0);
  // Given values also apply with faults none.
  given.faults = EncoderFaults::kNone;
  const SimulatedEncoderFaults n = ResolveSimulatedEncoderFaults(given);
  EXPECT_EQ(n.scale_error_left, 0.05);
  EXPECT_EQ(n.scale_error_right, 0.0);
  EXPECT_EQ(n.turn_slip, 0.0);
  EXPECT_EQ(n.slip_event_rate_hz, 2.0);
}

TEST(SimulatedEncoders, DefaultStraightRunIsOffByTheDrawnScaleAndCurves) {
  // KITTI 06 in numbers: 60 m straight ahead in 50 frames 0.1 s apart, on the kitti source's
  // robot (0.3 m wheels, 1.6 m wheel base, 2048 ticks/rev). Defaults but for the slip events,
  // whose random times would blur the analytic prediction (their own test is below).
  const double length_m = 60.0;
  const std::vector<TimedPose> gt = StraightRun(length_m, 50, 100000000);
  for (uint64_t seed : {1, 2, 3, 4}) {
    for (double noise : {0.002, 0.0}) {
      SimulatedEncoderOptions o;
      o.seed = seed;
      o.slip_event_rate_hz = 0.0;
      o.noise_per_m = noise;
      ASSERT_EQ(SimulatedEncoderOptions().noise_per_m, 0.002);  // the default noise
      const SimulatedEncoderFaults f = ResolveSimulatedEncoderFaults(o);
      const std::vector<WheelOdometrySample> ticks = SimulateEncoders(gt, Times(gt), o);
      const double m_per_tick = 2 * M_PI * o.robot.wheel_radius_m / o.robot.ticks_per_rev;
      const double left_m = ticks.back().left_ticks * m_per_tick;
      const double right_m = ticks.back().right_ticks * m_per_tick;
      // Each wheel's distance after n = 50 steps of 1.2 m: off by its scale error, plus noise of
      // standard deviation noise * 1.2 m * sqrt(n), plus half a tick.
      const double sigma_m = noise * 1.2 * std::sqrt(50.0) + m_per_tick;
      EXPECT_NEAR(left_m, length_m * (1 + f.scale_error_left), 5 * sigma_m) << seed;
      EXPECT_NEAR(right_m, length_m * (1 + f.scale_error_right), 5 * sigma_m) << seed;
      const double distance_m = 0.5 * (left_m + right_m);
      const double relative = distance_m / length_m - 1;
      EXPECT_GE(std::abs(relative), 0.01 - 5 * sigma_m / length_m) << seed;
      EXPECT_LE(std::abs(relative), 0.03 + 5 * sigma_m / length_m) << seed;
      // The heading the ticks integrate to: the wheels' distance difference over the wheel base,
      // i.e. the straight run becomes an arc turning (right - left) * L / b; the turn slip does
      // nothing on a straight. Its end point follows from the arc.
      const double theta_expected =
          length_m * (f.scale_error_right - f.scale_error_left) / o.robot.wheel_base_m;
      const double arc_m = length_m * (1 + 0.5 * (f.scale_error_left + f.scale_error_right));
      double x, y, theta;
      FinalPose(o.robot, ticks, &x, &y, &theta);
      const double sigma_theta = std::sqrt(2.0) * sigma_m / o.robot.wheel_base_m;
      EXPECT_NEAR(theta, theta_expected, 5 * sigma_theta) << seed;
      if (noise == 0) {
        // Exact up to the rounding of the last counts.
        EXPECT_NEAR(theta, theta_expected, 2 * m_per_tick / o.robot.wheel_base_m) << seed;
        EXPECT_NEAR(x, arc_m * std::sin(theta_expected) / theta_expected, 0.01) << seed;
        EXPECT_NEAR(y, arc_m * (1 - std::cos(theta_expected)) / theta_expected, 0.01) << seed;
        // Realistic for a car: the end point off by a few % of the distance, not tens.
        const double end_error_m = std::hypot(x - length_m, y);
        EXPECT_GT(end_error_m, 0.01 * length_m) << seed;
        // (At most hypot(0.0285 L, 0.003 L^2 / 2b) = 6.3 % over the drawn ranges.)
        EXPECT_LT(end_error_m, 0.065 * length_m) << seed;
      }
    }
  }
}

TEST(SimulatedEncoders, TurnSlipScalesTheCountedDifferential) {
  // A left arc of radius 2 m through 90 degrees, then a quarter turn on the spot and a straight:
  // true heading change pi. Exact wheels otherwise.
  std::vector<TimedPose> gt;
  int64_t t = 0;
  for (int i = 0; i <= 40; ++i, t += 100000000) {
    const double a = 0.5 * M_PI * i / 40;
    gt.push_back({t, PlanarPose(2 * std::sin(a), 2 * (1 - std::cos(a)), a)});
  }
  for (int i = 1; i <= 20; ++i, t += 100000000) {
    gt.push_back({t, PlanarPose(2, 2, 0.5 * M_PI + 0.5 * M_PI * i / 20)});
  }
  for (int i = 1; i <= 20; ++i, t += 100000000) gt.push_back({t, PlanarPose(2 - 0.1 * i, 2, M_PI)});
  auto options = [](std::optional<double> turn_slip) {
    SimulatedEncoderOptions o;
    o.robot = RobotModel{0.1, 0.5, 1e7};
    o.noise_per_m = 0;
    o.scale_error_left = 0;
    o.scale_error_right = 0;
    o.slip_event_rate_hz = 0;
    o.turn_slip = turn_slip;
    return o;
  };
  double drawn = 0;
  for (std::optional<double> turn_slip : {std::optional<double>(0.0), std::optional<double>(0.03),
                                          std::optional<double>(-0.05), std::optional<double>()}) {
    const SimulatedEncoderOptions o = options(turn_slip);
    const double slip = ResolveSimulatedEncoderFaults(o).turn_slip;
    if (!turn_slip) drawn = slip;
    const std::vector<WheelOdometrySample> ticks = SimulateEncoders(gt, Times(gt), o);
    const std::vector<Eigen::Isometry3d> poses = Integrate(o.robot, ticks);
    const double m_per_tick = 2 * M_PI * o.robot.wheel_radius_m / o.robot.ticks_per_rev;
    // The heading error is turn_slip times the true turn, at every sample (in proportion).
    for (size_t i : {20, 40, 60, 80}) {
      double x, y, theta, gx, gy, gtheta;
      PlanarFromPose(poses[i], &x, &y, &theta);
      PlanarFromPose(gt[i].pose, &gx, &gy, &gtheta);
      const double true_turn = i <= 40   ? 0.5 * M_PI * i / 40
                               : i <= 60 ? 0.5 * M_PI + 0.5 * M_PI * (i - 40) / 20
                                         : M_PI;
      EXPECT_NEAR(std::remainder(theta - gtheta, 2 * M_PI), slip * true_turn, 1e-6)
          << "turn slip " << slip << " sample " << i;
    }
    // The travelled distance (mean of the wheels) is unchanged: 2 m * pi/2 + 0 + 2 m.
    const double mean_m = 0.5 * (ticks.back().left_ticks + ticks.back().right_ticks) * m_per_tick;
    EXPECT_NEAR(mean_m, M_PI + 2.0, 1e-5) << slip;
    // The turn on the spot: the wheels' differential over the wheel base, 1 + slip times pi/2.
    const double spot_rad = ((ticks[60].right_ticks - ticks[60].left_ticks) -
                             (ticks[40].right_ticks - ticks[40].left_ticks)) *
                            m_per_tick / o.robot.wheel_base_m;
    EXPECT_NEAR(spot_rad, (1 + slip) * 0.5 * M_PI, 1e-6) << slip;
  }
  EXPECT_GE(std::abs(drawn), 0.02);  // the default draws a turn slip
  EXPECT_LE(std::abs(drawn), 0.04);
}

TEST(SimulatedEncoders, SlipEventsArePoissonWhileMoving) {
  // 1 m/s at 100 Hz: 100 s standing, 400 s forward, 400 s backward, 100 s standing. Events at
  // 0.5 Hz of 0.02 m mean: about 400 while moving, none while standing.
  std::vector<TimedPose> gt;
  double x = 0;
  const int64_t dt_ns = 10000000;
  for (int i = 0; i <= 100000; ++i) {
    if (i > 10000 && i <= 50000) x += 0.01;
    if (i > 50000 && i <= 90000) x -= 0.01;
    gt.push_back({i * dt_ns, PlanarPose(x, 0, 0)});
  }
  SimulatedEncoderOptions o;
  o.robot = RobotModel{0.1, 0.5, 1e6};
  o.noise_per_m = 0;
  o.scale_error_left = 0;
  o.scale_error_right = 0;
  o.slip_event_rate_hz = 0.5;
  o.slip_event_m = 0.02;
  const std::vector<WheelOdometrySample> ticks = SimulateEncoders(gt, Times(gt), o);
  const double m_per_tick = 2 * M_PI * 0.1 / 1e6;
  int events[2] = {0, 0}, standing_events = 0, wrong_direction = 0, bad_size = 0;
  for (size_t i = 1; i < ticks.size(); ++i) {
    const double true_m = (gt[i].pose.translation() - gt[i - 1].pose.translation()).x();
    const double extra[2] = {
        (ticks[i].left_ticks - ticks[i - 1].left_ticks) * m_per_tick - true_m,
        (ticks[i].right_ticks - ticks[i - 1].right_ticks) * m_per_tick - true_m};
    for (int w = 0; w < 2; ++w) {
      if (std::abs(extra[w]) < 3 * m_per_tick) continue;  // rounding only
      ++events[w];
      if (true_m == 0) ++standing_events;
      if (extra[w] * true_m < 0) ++wrong_direction;  // a slipping wheel spins on, never back
      if (std::abs(extra[w]) < 0.01 - 2 * m_per_tick || std::abs(extra[w]) > 0.03 + 2 * m_per_tick)
        ++bad_size;
    }
  }
  const int total = events[0] + events[1];
  // Poisson with mean 0.5 Hz * 800 s = 400 (the probability per step is 1 - exp(-rate dt)):
  // within 4 standard deviations (20 each).
  EXPECT_NEAR(total, 400, 80);
  EXPECT_GT(events[0], 120);  // either wheel
  EXPECT_GT(events[1], 120);
  EXPECT_EQ(standing_events, 0);
  EXPECT_EQ(wrong_direction, 0);
  EXPECT_EQ(bad_size, 0);
  // The realistic default rate is 0.1 Hz; faults none has no events unless a rate is given.
  SimulatedEncoderOptions none = o;
  none.faults = EncoderFaults::kNone;
  none.slip_event_rate_hz.reset();
  // Counts the steps where a wheel counted 5 mm or more beyond its true travel.
  auto count_events = [&](const std::vector<WheelOdometrySample>& t) {
    int n = 0;
    for (size_t i = 1; i < t.size(); ++i) {
      const double true_m = (gt[i].pose.translation() - gt[i - 1].pose.translation()).x();
      n += std::abs((t[i].left_ticks - t[i - 1].left_ticks) * m_per_tick - true_m) > 0.005;
      n += std::abs((t[i].right_ticks - t[i - 1].right_ticks) * m_per_tick - true_m) > 0.005;
    }
    return n;
  };
  EXPECT_EQ(count_events(ticks), total);
  EXPECT_EQ(count_events(SimulateEncoders(gt, Times(gt), none)), 0);
  SimulatedEncoderOptions realistic = o;
  realistic.slip_event_rate_hz.reset();
  const int realistic_events = count_events(SimulateEncoders(gt, Times(gt), realistic));
  EXPECT_NEAR(realistic_events, 80, 36);  // 0.1 Hz * 800 s, 4 standard deviations
}

TEST(SimulatedEncoders, SeedGivesTheSameTicksAndAnotherSeedOthers) {
  // The defaults (every fault on) over a longer ArcPath-like drive: ten laps of ArcPath.
  std::vector<TimedPose> gt;
  for (int lap = 0; lap < 10; ++lap) {
    int64_t t_end = 0;
    std::vector<TimedPose> path = ArcPath(&t_end);
    const Eigen::Isometry3d start = gt.empty() ? Eigen::Isometry3d::Identity() : gt.back().pose;
    const int64_t t0 = gt.empty() ? 0 : gt.back().t_ns;
    for (size_t i = gt.empty() ? 0 : 1; i < path.size(); ++i) {
      gt.push_back({t0 + path[i].t_ns, start * path[i].pose});
    }
  }
  SimulatedEncoderOptions o;
  o.robot = RobotModel{0.1, 0.5, 4096};
  o.seed = 11;
  const auto a = SimulateEncoders(gt, Times(gt), o);
  const auto b = SimulateEncoders(gt, Times(gt), o);
  o.seed = 12;
  const auto c = SimulateEncoders(gt, Times(gt), o);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  size_t differing = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].t_ns, b[i].t_ns);
    EXPECT_EQ(a[i].left_ticks, b[i].left_ticks) << i;
    EXPECT_EQ(a[i].right_ticks, b[i].right_ticks) << i;
    differing += a[i].left_ticks != c[i].left_ticks || a[i].right_ticks != c[i].right_ticks;
  }
  EXPECT_GT(differing, a.size() * 9 / 10);
  // Another seed, other drawn faults.
  SimulatedEncoderOptions p = o;
  p.seed = 11;
  EXPECT_NE(ResolveSimulatedEncoderFaults(p).scale_error_left,
            ResolveSimulatedEncoderFaults(o).scale_error_left);
}

TEST(SimulatedEncoders, NoteNamesEveryFaultAndItsValue) {
  SimulatedEncoderOptions o;  // the defaults: seed 1, realistic faults
  const SimulatedEncoderFaults f = ResolveSimulatedEncoderFaults(o);
  const std::string note = DescribeSimulatedEncoders(o);
  for (const std::string& part :
       {std::string("simulated from ground truth (not measured)"),
        std::string("encoder faults realistic, seed 1"), std::string("wheel radius 0.3 m"),
        std::string("wheel base 1.6 m"), std::string("2048 ticks/rev (integer ticks)"),
        "wheel scale error left " + Percent(f.scale_error_left) + " (drawn)",
        "right " + Percent(f.scale_error_right) + " (drawn)",
        "turn slip " + Percent(f.turn_slip) + " (drawn) of the wheels' differential in turns",
        std::string("slip events 0.1 Hz (Poisson, while moving)"), std::string("0.01-0.03 m"),
        std::string("common scale error 0"), std::string("noise 0.002 m per metre"),
        std::string("sampled at frame times")}) {
    EXPECT_NE(note.find(part), std::string::npos) << part << " not in: " << note;
  }
  std::printf("default note: %s\n", note.c_str());

  SimulatedEncoderOptions none;
  none.faults = EncoderFaults::kNone;
  none.seed = 5;
  const std::string plain = DescribeSimulatedEncoders(none);
  for (const char* part : {"simulated from ground truth", "encoder faults none, seed 5",
                           "no per-wheel scale error", "no turn slip", "no slip events"}) {
    EXPECT_NE(plain.find(part), std::string::npos) << part << " not in: " << plain;
  }
  EXPECT_EQ(plain.find("drawn"), std::string::npos) << plain;

  SimulatedEncoderOptions given = none;
  given.scale_error_left = 0.02;
  given.turn_slip = -0.01;
  given.slip_event_rate_hz = 0.2;
  given.slip_event_m = 0.04;
  const std::string stated = DescribeSimulatedEncoders(given);
  for (const char* part : {"wheel scale error left +2 % (given), right +0 %",
                           "turn slip -1 % (given)", "slip events 0.2 Hz", "0.02-0.06 m"}) {
    EXPECT_NE(stated.find(part), std::string::npos) << part << " not in: " << stated;
  }
}

TEST(SimulatedEncoders, OptionsFromDeclaredParameters) {
  const StereobenchParamSpec specs[] = {STEREOBENCH_SIMULATED_ENCODER_PARAMS(0.3, 1.6)};
  const uint32_t count = sizeof(specs) / sizeof(specs[0]);
  ParamValues params = ParamValues::Defaults(specs, count);
  SimulatedEncoderOptions o = SimulatedEncoderOptionsFromParams(params);
  // The declared defaults are the struct's: realistic faults, every one drawn (-1 = unset).
  const SimulatedEncoderOptions d;
  EXPECT_EQ(o.faults, EncoderFaults::kRealistic);
  EXPECT_EQ(o.noise_per_m, d.noise_per_m);
  EXPECT_EQ(o.scale_error, d.scale_error);
  EXPECT_FALSE(o.scale_error_left.has_value());
  EXPECT_FALSE(o.scale_error_right.has_value());
  EXPECT_FALSE(o.turn_slip.has_value());
  EXPECT_FALSE(o.slip_event_rate_hz.has_value());
  EXPECT_EQ(o.slip_event_m, d.slip_event_m);
  EXPECT_EQ(o.seed, d.seed);
  EXPECT_EQ(o.robot.ticks_per_rev, d.robot.ticks_per_rev);

  params.Set("encoder_faults", std::string("none"));
  params.Set("encoder_scale_error_left", 0.025);
  params.Set("encoder_scale_error_right", 0.0);
  params.Set("encoder_turn_slip", 0.03);
  params.Set("encoder_slip_event_rate_hz", 0.0);
  params.Set("encoder_slip_event_m", 0.05);
  params.Set("encoder_noise_per_m", 0.01);
  params.Set("encoder_scale_error", -0.01);
  params.Set("seed", int64_t{9});
  o = SimulatedEncoderOptionsFromParams(params);
  EXPECT_EQ(o.faults, EncoderFaults::kNone);
  EXPECT_EQ(o.scale_error_left, std::optional<double>(0.025));
  EXPECT_EQ(o.scale_error_right, std::optional<double>(0.0));
  EXPECT_EQ(o.turn_slip, std::optional<double>(0.03));
  EXPECT_EQ(o.slip_event_rate_hz, std::optional<double>(0.0));
  EXPECT_EQ(o.slip_event_m, 0.05);
  EXPECT_EQ(o.noise_per_m, 0.01);
  EXPECT_EQ(o.scale_error, -0.01);
  EXPECT_EQ(o.seed, 9u);

  params.Set("encoder_faults", std::string("sometimes"));
  try {
    SimulatedEncoderOptionsFromParams(params);
    ADD_FAILURE() << "no error for encoder_faults: sometimes";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("encoder_faults = 'sometimes'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace stereobench
