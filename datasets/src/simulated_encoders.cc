#include "stereobench/datasets/simulated_encoders.h"

#include "stereobench/error.h"
#include "stereobench/kinematics.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

namespace stereobench {
namespace {

std::string Num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

double WrapAngle(double a) {
  while (a > M_PI) a -= 2.0 * M_PI;
  while (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

// Standard normal numbers from a standardised engine: std::normal_distribution differs between
// standard libraries, and a seed must mean the same ticks everywhere.
class Gaussian {
 public:
  explicit Gaussian(uint64_t seed) : engine_(seed) {}
  double Next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    // (0, 1]: never 0, so the log is finite.
    const double u1 = (static_cast<double>(engine_() >> 11) + 1.0) * 0x1.0p-53;
    const double u2 = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

void ConfigError(const std::string& field, double value, const std::string& constraint) {
  throw Error(ErrorCode::kConfig,
              "simulated encoders: " + field + " = " + Num(value) + ", must be " + constraint);
}

}  // namespace

void ValidateSimulatedEncoderOptions(const SimulatedEncoderOptions& o) {
  if (!(o.robot.wheel_radius_m > 0)) ConfigError("wheel_radius_m", o.robot.wheel_radius_m, "> 0");
  if (!(o.robot.wheel_base_m > 0)) ConfigError("wheel_base_m", o.robot.wheel_base_m, "> 0");
  if (!(o.robot.ticks_per_rev >= 1)) ConfigError("ticks_per_rev", o.robot.ticks_per_rev, ">= 1");
  if (!(o.noise_per_m >= 0) || !std::isfinite(o.noise_per_m)) {
    ConfigError("encoder_noise_per_m", o.noise_per_m, ">= 0");
  }
  if (!(o.scale_error > -1) || !std::isfinite(o.scale_error)) {
    ConfigError("encoder_scale_error", o.scale_error, "> -1");
  }
  if (!(o.rate_hz >= 0) || !std::isfinite(o.rate_hz)) {
    ConfigError("encoder_rate_hz", o.rate_hz, ">= 0");
  }
}

std::string DescribeSimulatedEncoders(const SimulatedEncoderOptions& o) {
  std::string s = "simulated from ground truth: wheel radius " + Num(o.robot.wheel_radius_m) +
                  " m, wheel base " + Num(o.robot.wheel_base_m) + " m, " +
                  Num(o.robot.ticks_per_rev) + " ticks/rev, noise " + Num(o.noise_per_m) +
                  " m per metre (per-wheel Gaussian per step, sigma = noise x step distance), "
                  "scale error " +
                  Num(o.scale_error) + ", sampled at ";
  s += o.rate_hz > 0 ? Num(o.rate_hz) + " Hz (ground truth interpolated)" : "frame times";
  s += ", seed " + std::to_string(o.seed);
  return s;
}

std::vector<int64_t> EncoderSampleTimes(const std::vector<int64_t>& frame_t_ns, double rate_hz) {
  if (rate_hz <= 0 || frame_t_ns.empty()) return frame_t_ns;
  std::vector<int64_t> out;
  const int64_t first = frame_t_ns.front();
  const int64_t last = frame_t_ns.back();
  const double period_ns = 1e9 / rate_hz;
  // Times from the index, not by repeated addition, so that no rounding drift builds up.
  for (int64_t k = 0;; ++k) {
    const int64_t t =
        first + static_cast<int64_t>(std::llround(static_cast<double>(k) * period_ns));
    if (t > last) break;
    if (out.empty() || t > out.back()) out.push_back(t);
  }
  return out;
}

Eigen::Isometry3d InterpolatePose(const TimedPose& a, const TimedPose& b, int64_t t_ns) {
  if (b.t_ns == a.t_ns) return a.pose;
  const double s = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  const Eigen::Quaterniond qa(a.pose.linear());
  const Eigen::Quaterniond qb(b.pose.linear());
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = qa.slerp(s, qb).normalized().toRotationMatrix();
  out.translation() = (1.0 - s) * a.pose.translation() + s * b.pose.translation();
  return out;
}

std::optional<Eigen::Isometry3d> InterpolateTrajectory(const std::vector<TimedPose>& trajectory,
                                                       int64_t t_ns) {
  if (trajectory.empty() || t_ns < trajectory.front().t_ns || t_ns > trajectory.back().t_ns) {
    return std::nullopt;
  }
  // First sample with time >= t_ns.
  auto it = std::lower_bound(trajectory.begin(), trajectory.end(), t_ns,
                             [](const TimedPose& p, int64_t t) { return p.t_ns < t; });
  if (it->t_ns == t_ns) return it->pose;
  return InterpolatePose(*(it - 1), *it, t_ns);
}

std::vector<WheelOdometrySample> SimulateEncoders(const std::vector<TimedPose>& world_from_robot,
                                                  const std::vector<int64_t>& sample_t_ns,
                                                  const SimulatedEncoderOptions& options) {
  ValidateSimulatedEncoderOptions(options);
  std::vector<WheelOdometrySample> out;
  out.reserve(sample_t_ns.size());
  Gaussian gaussian(options.seed);
  double left_ticks = 0.0, right_ticks = 0.0;  // real-valued cumulative counts
  double prev_x = 0, prev_y = 0, prev_theta = 0;
  for (size_t i = 0; i < sample_t_ns.size(); ++i) {
    const int64_t t = sample_t_ns[i];
    if (i > 0 && t <= sample_t_ns[i - 1]) {
      throw Error(ErrorCode::kInput, "simulated encoders: sample time " + std::to_string(t) +
                                         " ns is not after the previous one (" +
                                         std::to_string(sample_t_ns[i - 1]) + " ns)");
    }
    const std::optional<Eigen::Isometry3d> pose = InterpolateTrajectory(world_from_robot, t);
    if (!pose) {
      throw Error(ErrorCode::kInput,
                  "simulated encoders: sample time " + std::to_string(t) +
                      " ns is outside the ground truth's time span" +
                      (world_from_robot.empty()
                           ? std::string(" (no ground truth)")
                           : " [" + std::to_string(world_from_robot.front().t_ns) + ", " +
                                 std::to_string(world_from_robot.back().t_ns) + "] ns"));
    }
    double x, y, theta;
    PlanarFromPose(*pose, &x, &y, &theta);
    if (i > 0) {
      // The step in the previous robot frame, on the ground plane.
      const double c = std::cos(prev_theta), s = std::sin(prev_theta);
      const double dx = c * (x - prev_x) + s * (y - prev_y);
      const double dy = -s * (x - prev_x) + c * (y - prev_y);
      const double dtheta = WrapAngle(theta - prev_theta);
      // The arc that turns by dtheta and whose chord is as long as the step. An arc's chord
      // points dtheta/2 off the start heading; a chord pointing backwards means reversing.
      const double chord = std::hypot(dx, dy);
      double arc = chord;
      if (std::abs(dtheta) > 1e-9) arc = chord * (0.5 * dtheta) / std::sin(0.5 * dtheta);
      if (dx * std::cos(0.5 * dtheta) + dy * std::sin(0.5 * dtheta) < 0) arc = -arc;
      double dl, dr;
      ArcToWheelTicks(options.robot, arc, dtheta, &dl, &dr);
      if (options.noise_per_m > 0) {
        const double sigma_l_ticks = options.noise_per_m * std::abs(dl);
        const double sigma_r_ticks = options.noise_per_m * std::abs(dr);
        dl = dl * (1.0 + options.scale_error) + sigma_l_ticks * gaussian.Next();
        dr = dr * (1.0 + options.scale_error) + sigma_r_ticks * gaussian.Next();
      } else {
        dl *= 1.0 + options.scale_error;
        dr *= 1.0 + options.scale_error;
      }
      left_ticks += dl;
      right_ticks += dr;
    }
    prev_x = x;
    prev_y = y;
    prev_theta = theta;
    WheelOdometrySample sample;
    sample.t_ns = t;
    sample.left_ticks = static_cast<int64_t>(std::llround(left_ticks));
    sample.right_ticks = static_cast<int64_t>(std::llround(right_ticks));
    out.push_back(sample);
  }
  return out;
}

SimulatedEncoderOptions SimulatedEncoderOptionsFromParams(const ParamValues& params) {
  SimulatedEncoderOptions o;
  o.robot.wheel_radius_m = params.GetDouble("wheel_radius_m");
  o.robot.wheel_base_m = params.GetDouble("wheel_base_m");
  o.robot.ticks_per_rev = static_cast<double>(params.GetInt("ticks_per_rev"));
  o.noise_per_m = params.GetDouble("encoder_noise_per_m");
  o.scale_error = params.GetDouble("encoder_scale_error");
  o.rate_hz = params.GetDouble("encoder_rate_hz");
  o.seed = static_cast<uint64_t>(params.GetInt("seed"));
  ValidateSimulatedEncoderOptions(o);
  return o;
}

}  // namespace stereobench
