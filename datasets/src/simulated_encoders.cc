#include "stereobench/datasets/simulated_encoders.h"

#include "stereobench/error.h"
#include "stereobench/kinematics.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

namespace stereobench {
namespace {

std::string Num6(double v) {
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

// A uniform number in [0, 1) from the top 53 bits of a standardised engine (the distributions of
// <random> differ between standard libraries, the engines do not).
double Uniform(std::mt19937_64* engine) {
  return static_cast<double>((*engine)() >> 11) * 0x1.0p-53;
}

// Seeds of the streams derived from `seed` (the noise stream uses `seed` itself, as before the
// drawn faults existed, so that faults kNone reproduce that model's ticks).
uint64_t FaultSeed(uint64_t seed) { return seed * 0x9E3779B97F4A7C15ULL + 0x5CA1E; }
uint64_t EventSeed(uint64_t seed) { return seed * 0xD1B54A32D192ED03ULL + 0x511B; }

// The ranges of the drawn faults (see the header's fault model).
constexpr double kDrawnScaleMeanMin = 0.0115;  // mean of the two wheels' |scale error|
constexpr double kDrawnScaleMeanMax = 0.0285;
constexpr double kDrawnScaleMaxDifference = 0.003;  // |right - left|; each wheel stays in 1-3 %
constexpr double kDrawnTurnSlipMin = 0.02;          // |turn slip|
constexpr double kDrawnTurnSlipMax = 0.04;
constexpr double kRealisticSlipEventRateHz = 0.1;
// A wheel slips in an event only while it moves at least this fast (m/s).
constexpr double kSlipEventMinSpeedMps = 0.01;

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
              "simulated encoders: " + field + " = " + Num6(value) + ", must be " + constraint);
}

}  // namespace

void ValidateSimulatedEncoderOptions(const SimulatedEncoderOptions& o) {
  if (!(o.robot.wheel_radius_m > 0)) ConfigError("wheel_radius_m", o.robot.wheel_radius_m, "> 0");
  if (!(o.robot.wheel_base_m > 0)) ConfigError("wheel_base_m", o.robot.wheel_base_m, "> 0");
  if (!(o.robot.ticks_per_rev >= 1)) ConfigError("ticks_per_rev", o.robot.ticks_per_rev, ">= 1");
  if (o.faults != EncoderFaults::kRealistic && o.faults != EncoderFaults::kNone) {
    ConfigError("encoder_faults", static_cast<double>(o.faults), "realistic or none");
  }
  if (!(o.noise_per_m >= 0) || !std::isfinite(o.noise_per_m)) {
    ConfigError("encoder_noise_per_m", o.noise_per_m, ">= 0");
  }
  if (!(o.scale_error > -1) || !std::isfinite(o.scale_error)) {
    ConfigError("encoder_scale_error", o.scale_error, "> -1");
  }
  if (o.scale_error_left && (!(*o.scale_error_left > -1) || !std::isfinite(*o.scale_error_left))) {
    ConfigError("encoder_scale_error_left", *o.scale_error_left, "> -1 (or unset)");
  }
  if (o.scale_error_right &&
      (!(*o.scale_error_right > -1) || !std::isfinite(*o.scale_error_right))) {
    ConfigError("encoder_scale_error_right", *o.scale_error_right, "> -1 (or unset)");
  }
  if (o.turn_slip && (!(*o.turn_slip > -1) || !std::isfinite(*o.turn_slip))) {
    ConfigError("encoder_turn_slip", *o.turn_slip, "> -1 (or unset)");
  }
  if (o.slip_event_rate_hz &&
      (!(*o.slip_event_rate_hz >= 0) || !std::isfinite(*o.slip_event_rate_hz))) {
    ConfigError("encoder_slip_event_rate_hz", *o.slip_event_rate_hz, ">= 0 (or unset)");
  }
  if (!(o.slip_event_m >= 0) || !std::isfinite(o.slip_event_m)) {
    ConfigError("encoder_slip_event_m", o.slip_event_m, ">= 0");
  }
  if (!(o.rate_hz >= 0) || !std::isfinite(o.rate_hz)) {
    ConfigError("encoder_rate_hz", o.rate_hz, ">= 0");
  }
}

SimulatedEncoderFaults ResolveSimulatedEncoderFaults(const SimulatedEncoderOptions& o) {
  ValidateSimulatedEncoderOptions(o);
  // Every draw happens whatever is given, in a fixed order, so that giving one fault does not
  // change the others' drawn values.
  std::mt19937_64 engine(FaultSeed(o.seed));
  const double sign = Uniform(&engine) < 0.5 ? -1.0 : 1.0;
  const double mean =
      kDrawnScaleMeanMin + (kDrawnScaleMeanMax - kDrawnScaleMeanMin) * Uniform(&engine);
  const double difference = kDrawnScaleMaxDifference * (2.0 * Uniform(&engine) - 1.0);
  const double turn_sign = Uniform(&engine) < 0.5 ? -1.0 : 1.0;
  const double turn =
      kDrawnTurnSlipMin + (kDrawnTurnSlipMax - kDrawnTurnSlipMin) * Uniform(&engine);
  const bool realistic = o.faults == EncoderFaults::kRealistic;
  SimulatedEncoderFaults f;
  f.scale_error_left_drawn = realistic && !o.scale_error_left;
  f.scale_error_right_drawn = realistic && !o.scale_error_right;
  f.turn_slip_drawn = realistic && !o.turn_slip;
  f.scale_error_left = o.scale_error_left.value_or(
      f.scale_error_left_drawn ? sign * (mean - 0.5 * difference) : 0.0);
  f.scale_error_right = o.scale_error_right.value_or(
      f.scale_error_right_drawn ? sign * (mean + 0.5 * difference) : 0.0);
  f.turn_slip = o.turn_slip.value_or(f.turn_slip_drawn ? turn_sign * turn : 0.0);
  f.slip_event_rate_hz = o.slip_event_rate_hz.value_or(realistic ? kRealisticSlipEventRateHz : 0);
  f.slip_event_m = o.slip_event_m;
  return f;
}

std::string DescribeSimulatedEncoders(const SimulatedEncoderOptions& o) {
  const SimulatedEncoderFaults f = ResolveSimulatedEncoderFaults(o);
  // A relative error as a signed percentage with where it came from: "+2.13 % (drawn)".
  auto fault = [](double v, bool drawn, bool given) {
    return (v >= 0 ? "+" : "") + Num6(100.0 * v) + " %" +
           (drawn   ? " (drawn)"
            : given ? " (given)"
                    : "");
  };
  std::string s = "simulated from ground truth (not measured), encoder faults " +
                  std::string(o.faults == EncoderFaults::kRealistic ? "realistic" : "none") +
                  ", seed " + std::to_string(o.seed) + ": differential drive, wheel radius " +
                  Num6(o.robot.wheel_radius_m) + " m, wheel base " + Num6(o.robot.wheel_base_m) +
                  " m, " + Num6(o.robot.ticks_per_rev) + " ticks/rev (integer ticks)";
  if (f.scale_error_left != 0 || f.scale_error_right != 0 || o.scale_error_left ||
      o.scale_error_right) {
    s += "; wheel scale error left " +
         fault(f.scale_error_left, f.scale_error_left_drawn, o.scale_error_left.has_value()) +
         ", right " +
         fault(f.scale_error_right, f.scale_error_right_drawn, o.scale_error_right.has_value()) +
         " (relative error of the distance each wheel counts, as if its radius were off by that "
         "much; a straight run integrates to an arc turning " +
         Num6((f.scale_error_right - f.scale_error_left) / o.robot.wheel_base_m) +
         " rad per metre)";
  } else {
    s += "; no per-wheel scale error";
  }
  if (f.turn_slip != 0 || o.turn_slip) {
    s += "; turn slip " + fault(f.turn_slip, f.turn_slip_drawn, o.turn_slip.has_value()) +
         " of the wheels' differential in turns (effective wheel base " +
         Num6(o.robot.wheel_base_m * (1.0 + f.turn_slip)) + " m)";
  } else {
    s += "; no turn slip";
  }
  if (f.slip_event_rate_hz > 0) {
    s += "; slip events " + Num6(f.slip_event_rate_hz) +
         " Hz (Poisson, while moving), each one wheel counting an extra " +
         Num6(0.5 * f.slip_event_m) + "-" + Num6(1.5 * f.slip_event_m) + " m";
  } else {
    s += "; no slip events";
  }
  s += "; common scale error " + Num6(o.scale_error) + "; noise " + Num6(o.noise_per_m) +
       " m per metre (per-wheel Gaussian per step, sigma = noise x step distance); sampled at ";
  s += o.rate_hz > 0 ? Num6(o.rate_hz) + " Hz (ground truth interpolated)" : "frame times";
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
  const SimulatedEncoderFaults faults = ResolveSimulatedEncoderFaults(options);  // validates
  const double m_per_tick = 2.0 * M_PI * options.robot.wheel_radius_m / options.robot.ticks_per_rev;
  const double factor_left = (1.0 + options.scale_error) * (1.0 + faults.scale_error_left);
  const double factor_right = (1.0 + options.scale_error) * (1.0 + faults.scale_error_right);
  std::vector<WheelOdometrySample> out;
  out.reserve(sample_t_ns.size());
  Gaussian gaussian(options.seed);
  std::mt19937_64 events(EventSeed(options.seed));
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
      double true_l, true_r;
      ArcToWheelTicks(options.robot, arc, dtheta, &true_l, &true_r);
      double dl = true_l, dr = true_r;
      // 1. Turn slip: the differential counted 1 + turn_slip times, the mean unchanged. (Skipped
      // at 0 so that faults kNone give exactly the ticks of the model before it.)
      if (faults.turn_slip != 0) {
        const double mean = 0.5 * (true_l + true_r);
        const double half_difference = 0.5 * (true_r - true_l) * (1.0 + faults.turn_slip);
        dl = mean - half_difference;
        dr = mean + half_difference;
      }
      // 2. Wheel scale, 3. noise (sigma from the true step distance).
      if (options.noise_per_m > 0) {
        const double sigma_l_ticks = options.noise_per_m * std::abs(true_l);
        const double sigma_r_ticks = options.noise_per_m * std::abs(true_r);
        dl = dl * factor_left + sigma_l_ticks * gaussian.Next();
        dr = dr * factor_right + sigma_r_ticks * gaussian.Next();
      } else {
        dl *= factor_left;
        dr *= factor_right;
      }
      // 4. Slip events: three draws every step, event or not, so that the events of a seed do
      // not depend on the rate or on the motion.
      const double event_draw = Uniform(&events);
      const double event_wheel = Uniform(&events);
      const double event_size = Uniform(&events);
      const double dt_s = 1e-9 * static_cast<double>(t - sample_t_ns[i - 1]);
      if (faults.slip_event_rate_hz > 0 &&
          event_draw < -std::expm1(-faults.slip_event_rate_hz * dt_s)) {
        const bool left = event_wheel < 0.5;
        const double wheel_true_ticks = left ? true_l : true_r;
        if (std::abs(wheel_true_ticks) * m_per_tick >= kSlipEventMinSpeedMps * dt_s) {
          const double extra_ticks = faults.slip_event_m * (0.5 + event_size) / m_per_tick;
          (left ? dl : dr) += wheel_true_ticks >= 0 ? extra_ticks : -extra_ticks;
        }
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
  const std::string& faults = params.GetString("encoder_faults");
  if (faults == "realistic") {
    o.faults = EncoderFaults::kRealistic;
  } else if (faults == "none") {
    o.faults = EncoderFaults::kNone;
  } else {
    throw Error(ErrorCode::kConfig,
                "simulated encoders: encoder_faults = '" + faults + "', must be realistic or none");
  }
  o.noise_per_m = params.GetDouble("encoder_noise_per_m");
  o.scale_error = params.GetDouble("encoder_scale_error");
  // -1 (the declared default) leaves a fault unset: per encoder_faults.
  auto unless_unset = [&](const char* name) -> std::optional<double> {
    const double v = params.GetDouble(name);
    if (v == -1.0) return std::nullopt;
    return v;
  };
  o.scale_error_left = unless_unset("encoder_scale_error_left");
  o.scale_error_right = unless_unset("encoder_scale_error_right");
  o.turn_slip = unless_unset("encoder_turn_slip");
  o.slip_event_rate_hz = unless_unset("encoder_slip_event_rate_hz");
  o.slip_event_m = params.GetDouble("encoder_slip_event_m");
  o.rate_hz = params.GetDouble("encoder_rate_hz");
  o.seed = static_cast<uint64_t>(params.GetInt("seed"));
  ValidateSimulatedEncoderOptions(o);
  return o;
}

}  // namespace stereobench
