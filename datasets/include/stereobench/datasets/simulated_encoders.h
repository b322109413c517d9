// Wheel encoders simulated from a ground-truth trajectory, for sequences recorded without them
// (KITTI, EuRoC). The robot is modelled as a differential drive moving along circular arcs between
// consecutive samples; its planar motion (x, y, heading of the robot frame projected on the ground
// plane) is turned into left/right wheel distances with ArcToWheelTicks (kinematics.h), corrupted
// with the stated faults below, and accumulated into integer tick counts.
//
// Fault model. The odometry is NOT measured: it is the ground truth corrupted with the faults
// below, all drawn from the one `seed`, so that encoder-only dead reckoning is as bad as real
// wheel odometry (whose random error is small and whose systematic error is what hurts). Per step
// between two samples, with l, r the wheels' true distances and dtheta the true heading change:
//
//   1. turn slip:   the wheels' differential r - l = wheel_base * dtheta is counted
//                   (1 + turn_slip) times, their mean (l + r) / 2 unchanged: an effective wheel
//                   base 1 + turn_slip times the nominal one (tyre scrub and lateral slip), so the
//                   heading integrated from the ticks is off by turn_slip * dtheta;
//   2. wheel scale: each wheel counts (1 + scale_error) (1 + scale_error_side) times its travel
//                   (a wheel radius off by that much: worn or under-inflated tyres); a left/right
//                   difference turns a straight run into an arc of curvature
//                   (scale_error_right - scale_error_left) / wheel_base;
//   3. noise:       + n,  n ~ N(0, (noise_per_m * |d|)^2) per wheel, d its true step distance;
//   4. slip events: with probability 1 - exp(-slip_event_rate_hz * dt) per step (a Poisson
//                   process, at most one event a step), one wheel, chosen with equal odds, counts
//                   an extra slip_event_m * U(0.5, 1.5) in its direction of travel (a spin on
//                   loose ground); only while that wheel moves at 1 cm/s or more;
//   5. quantisation: the real-valued cumulative counts are rounded to integer ticks at every
//                   sample (ticks_per_rev is the resolution); rounding never accumulates.
//
// With faults kRealistic (the default) the fields left unset take: per-wheel scale errors of the
// same sign (drawn, either sign), each 1-3 % off, differing by at most 0.3 % (0.3 % turns a car
// with a 1.6 m wheel base by 6.4 degrees over 60 m of straight road and ends it 3.4 m to the side,
// 5.6 % of the distance: the worst case of these draws); a turn slip of 2-4 % of either sign; slip
// events at 0.1 Hz of 0.02 m mean (the synthetic generator's values). With kNone they are 0, which
// leaves the model before these faults: noise_per_m and the common scale_error only (the same seed
// then gives the same ticks as that model did). Values given explicitly override both. The default
// noise is 0.2 % of the step distance, a fifth of the former 1 %: real encoders' random error is a
// fraction of a tick plus tyre-road jitter; the systematic faults now dominate.
//
// The random numbers come from std::mt19937_64 (the noise stream seeded with `seed`, the drawn
// faults and the slip events from two streams derived from it) and uniform and Box-Muller
// transforms written here, so a seed gives the same ticks with every standard library. The fault
// stream draws all its values whatever is given, the event stream three numbers every step and the
// noise stream two every step (when noise_per_m > 0), so that changing one parameter does not
// shift the others' draws. With faults kNone and zero noise, integrating the
// ticks (IntegrateOdometry) reproduces the ground-truth arcs up to one tick per wheel.
//
// Usage (what the kitti and euroc sources do):
//
//   SimulatedEncoderOptions options = SimulatedEncoderOptionsFromParams(params);
//   std::vector<int64_t> t_ns = EncoderSampleTimes(frame_times, options.rate_hz);
//   std::vector<WheelOdometrySample> ticks = SimulateEncoders(world_from_robot_gt, t_ns, options);
//   info.robot = options.robot;
//   info.odometry_simulated = true;
//   info.odometry_note = DescribeSimulatedEncoders(options);
#ifndef STEREOBENCH_DATASETS_SIMULATED_ENCODERS_H_
#define STEREOBENCH_DATASETS_SIMULATED_ENCODERS_H_

#include "stereobench/params.h"
#include "stereobench/types.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace stereobench {

// Which systematic faults the simulated encoders carry where SimulatedEncoderOptions leaves them
// unset: kRealistic draws them from the seed (see the fault model above), kNone sets them to 0.
enum class EncoderFaults { kRealistic, kNone };

struct SimulatedEncoderOptions {
  // The differential-drive model the ticks are generated for (and that fusion must use).
  // wheel_radius_m > 0, wheel_base_m > 0, ticks_per_rev >= 1.
  RobotModel robot{0.3, 1.6, 2048.0};
  // What the unset faults below become: drawn from `seed` (kRealistic) or 0 (kNone).
  EncoderFaults faults = EncoderFaults::kRealistic;
  // Standard deviation of each wheel's per-step distance error, in metres per metre travelled by
  // that wheel in the step; >= 0. 0 gives exact ticks (up to rounding) when faults are kNone.
  double noise_per_m = 0.002;
  // Systematic relative error of both wheels' distances (a wrong wheel radius, 0.01 = counts 1 %
  // more); > -1. Multiplies with the per-wheel errors below.
  double scale_error = 0.0;
  // Relative distance error of the left / right wheel (0.02 = counts 2 % more); > -1. nullopt:
  // drawn from `seed` (kRealistic: same sign, 1-3 % each, at most 0.3 % apart) or 0 (kNone).
  std::optional<double> scale_error_left;
  std::optional<double> scale_error_right;
  // Relative error of the wheels' differential counted in turns (an effective wheel base
  // 1 + turn_slip times the nominal one; 0.03 = the heading from the ticks turns 3 % too far);
  // > -1. nullopt: drawn from `seed` (kRealistic: 2-4 % of either sign) or 0 (kNone).
  std::optional<double> turn_slip;
  // Rate of random slip events (Poisson) in 1/s; >= 0; an event on a standing wheel is dropped.
  // nullopt: 0.1 (kRealistic) or 0 (kNone).
  std::optional<double> slip_event_rate_hz;
  // Mean extra travel one wheel counts in a slip event, in metres (each event: U(0.5, 1.5) times
  // this); >= 0.
  double slip_event_m = 0.02;
  // Seed of the noise generator and of the drawn faults; the same seed gives the same ticks.
  uint64_t seed = 1;
  // Encoder sampling rate in Hz; 0 samples at the frame times, > 0 samples every 1/rate_hz
  // seconds from the first frame time, interpolating the ground truth.
  double rate_hz = 0.0;
};

// The faults a simulation with given options applies: the given values, the ones drawn from the
// seed, or 0, with where each came from.
struct SimulatedEncoderFaults {
  double scale_error_left = 0.0;        // relative, > -1 (per-wheel only; times 1 + scale_error)
  double scale_error_right = 0.0;       // relative, > -1
  double turn_slip = 0.0;               // relative error of the differential in turns, > -1
  double slip_event_rate_hz = 0.0;      // 1/s, >= 0
  double slip_event_m = 0.0;            // mean size of a slip event, m, >= 0
  bool scale_error_left_drawn = false;  // true when drawn from the seed, false when given or 0
  bool scale_error_right_drawn = false;
  bool turn_slip_drawn = false;
};

// Throws Error(kConfig) naming the field, its value and the violated constraint.
void ValidateSimulatedEncoderOptions(const SimulatedEncoderOptions& options);

// The faults SimulateEncoders applies with `options` (validated first): a function of the
// options and the seed only, the same for every trajectory.
SimulatedEncoderFaults ResolveSimulatedEncoderFaults(const SimulatedEncoderOptions& options);

// The note a source puts into SequenceInfo::odometry_note and its metadata: that the odometry is
// simulated from the ground truth, the robot model, every fault with its value (drawn or given),
// the noise, the sampling and the seed, e.g. for the defaults "simulated from ground truth (not
// measured), encoder faults realistic, seed 1: differential drive, wheel radius 0.3 m, ...; wheel
// scale error left -2.0575 % (drawn), right -2.23831 % (drawn) (...); turn slip -3.593 % (drawn)
// ...; slip events 0.1 Hz (...); common scale error 0; noise 0.002 m per metre (...); sampled at
// frame times".
std::string DescribeSimulatedEncoders(const SimulatedEncoderOptions& options);

// The encoder sample times for frames at `frame_t_ns` (increasing): the frame times themselves
// when rate_hz == 0, otherwise first + k / rate_hz up to the last frame time (inclusive).
std::vector<int64_t> EncoderSampleTimes(const std::vector<int64_t>& frame_t_ns, double rate_hz);

// Cumulative ticks at `sample_t_ns` (increasing, inside the span of `world_from_robot`, which is
// time-ordered) starting from 0/0 at the first sample. Poses between trajectory samples are
// interpolated (InterpolateTrajectory). Throws Error(kInput) when a sample time is outside the
// trajectory or the times are not increasing. Validates `options` first.
std::vector<WheelOdometrySample> SimulateEncoders(const std::vector<TimedPose>& world_from_robot,
                                                  const std::vector<int64_t>& sample_t_ns,
                                                  const SimulatedEncoderOptions& options);

// The pose at `t_ns` between two timed poses: translation interpolated linearly, rotation by
// quaternion slerp. `t_ns` outside [a.t_ns, b.t_ns] extrapolates; a.t_ns == b.t_ns returns a.
Eigen::Isometry3d InterpolatePose(const TimedPose& a, const TimedPose& b, int64_t t_ns);

// The pose of a time-ordered trajectory at `t_ns`, interpolated between the two nearest samples;
// nullopt when `t_ns` is outside [front().t_ns, back().t_ns] or the trajectory is empty.
std::optional<Eigen::Isometry3d> InterpolateTrajectory(const std::vector<TimedPose>& trajectory,
                                                       int64_t t_ns);

// ---------------------------------------------------------------------------------------------
// The parameters every source that simulates encoders declares, so that they are spelled the
// same everywhere. Expand inside the plugin's StereobenchParamSpec array with the plugin's
// default wheel radius and wheel base (metres):
//
//   const StereobenchParamSpec kParams[] = {
//       stereobench::EnumParam("on_error", ...),
//       STEREOBENCH_SIMULATED_ENCODER_PARAMS(0.3, 1.6),
//   };
#define STEREOBENCH_SIMULATED_ENCODER_PARAMS(WHEEL_RADIUS_M, WHEEL_BASE_M)                        \
  ::stereobench::BoolParam(                                                                       \
      "simulate_encoders", true,                                                                  \
      "derive wheel-encoder ticks from the ground truth (stated fault model)"),                   \
      ::stereobench::DoubleParam("wheel_radius_m", WHEEL_RADIUS_M, 1e-3, 10.0, "m",               \
                                 "wheel radius of the simulated differential drive"),             \
      ::stereobench::DoubleParam("wheel_base_m", WHEEL_BASE_M, 1e-3, 100.0, "m",                  \
                                 "distance between the simulated wheels"),                        \
      ::stereobench::IntParam("ticks_per_rev", 2048, 1, 1e9, "",                                  \
                              "simulated encoder ticks per wheel revolution"),                    \
      ::stereobench::EnumParam("encoder_faults", "realistic", "realistic,none",                   \
                               "systematic encoder faults left at -1 below: drawn from the "      \
                               "seed (realistic) or 0 (none)"),                                   \
      ::stereobench::DoubleParam(                                                                 \
          "encoder_noise_per_m", 0.002, 0.0, 1.0, "m/m",                                          \
          "std of each wheel's per-step distance error per metre travelled"),                     \
      ::stereobench::DoubleParam("encoder_scale_error", 0.0, -0.5, 0.5, "",                       \
                                 "systematic relative distance error of both wheels"),            \
      ::stereobench::DoubleParam("encoder_scale_error_left", -1.0, -1.0, 0.5, "",                 \
                                 "relative distance error of the left wheel (0.02 = counts 2% "   \
                                 "more); -1: per encoder_faults (drawn 1-3% or 0)"),              \
      ::stereobench::DoubleParam("encoder_scale_error_right", -1.0, -1.0, 0.5, "",                \
                                 "relative distance error of the right wheel; -1: per "           \
                                 "encoder_faults (drawn, within 0.3% of the left, or 0)"),        \
      ::stereobench::DoubleParam("encoder_turn_slip", -1.0, -1.0, 2.0, "",                        \
                                 "relative error of the wheels' differential in turns "           \
                                 "(effective wheel base); -1: per encoder_faults (+-2-4% or 0)"), \
      ::stereobench::DoubleParam("encoder_slip_event_rate_hz", -1.0, -1.0, 100.0, "Hz",           \
                                 "rate of random one-wheel slip events (Poisson); -1: per "       \
                                 "encoder_faults (0.1 Hz or 0)"),                                 \
      ::stereobench::DoubleParam("encoder_slip_event_m", 0.02, 0.0, 10.0, "m",                    \
                                 "mean extra travel one wheel counts in a slip event"),           \
      ::stereobench::DoubleParam("encoder_rate_hz", 0.0, 0.0, 10000.0, "Hz",                      \
                                 "encoder sampling rate; 0 samples at frame times"),              \
      ::stereobench::IntParam("seed", 1, 0, 9007199254740992.0, "",                               \
                              "seed of the simulated encoder faults and noise")

// The options from the parameters declared by STEREOBENCH_SIMULATED_ENCODER_PARAMS (-1 in the
// per-wheel scale errors, the turn slip and the slip event rate: unset, i.e. per encoder_faults).
SimulatedEncoderOptions SimulatedEncoderOptionsFromParams(const ParamValues& params);

}  // namespace stereobench

#endif  // STEREOBENCH_DATASETS_SIMULATED_ENCODERS_H_
