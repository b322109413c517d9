// Wheel encoders simulated from a ground-truth trajectory, for sequences recorded without them
// (KITTI, EuRoC). The robot is modelled as a differential drive moving along circular arcs between
// consecutive samples; its planar motion (x, y, heading of the robot frame projected on the ground
// plane) is turned into left/right wheel distances with ArcToWheelTicks (kinematics.h), corrupted
// with a stated noise model, and accumulated into integer tick counts.
//
// Noise model, per wheel and per step between two samples (d = the wheel's true distance):
//
//   d_measured = d * (1 + scale_error) + n,   n ~ N(0, (noise_per_m * |d|)^2)
//
// i.e. the standard deviation of the per-step error is `noise_per_m` metres per metre travelled,
// and `scale_error` is a systematic error of the wheel radius shared by both wheels. The random
// numbers come from std::mt19937_64 seeded with `seed` and a Box-Muller transform written here, so
// a seed gives the same ticks with every standard library. Ticks are accumulated as real numbers
// and rounded once per sample, so rounding never accumulates: with zero noise, integrating the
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

struct SimulatedEncoderOptions {
  // The differential-drive model the ticks are generated for (and that fusion must use).
  // wheel_radius_m > 0, wheel_base_m > 0, ticks_per_rev >= 1.
  RobotModel robot{0.3, 1.6, 2048.0};
  // Standard deviation of each wheel's per-step distance error, in metres per metre travelled by
  // that wheel in the step; >= 0. 0 gives exact ticks (up to rounding).
  double noise_per_m = 0.01;
  // Systematic relative error of both wheels' distances (a wrong wheel radius); > -1.
  double scale_error = 0.0;
  // Seed of the noise generator; the same seed gives the same ticks.
  uint64_t seed = 1;
  // Encoder sampling rate in Hz; 0 samples at the frame times, > 0 samples every 1/rate_hz
  // seconds from the first frame time, interpolating the ground truth.
  double rate_hz = 0.0;
};

// Throws Error(kConfig) naming the field, its value and the violated constraint.
void ValidateSimulatedEncoderOptions(const SimulatedEncoderOptions& options);

// The note a source puts into SequenceInfo::odometry_note and its metadata, e.g.
// "simulated from ground truth: wheel radius 0.3 m, wheel base 1.6 m, 2048 ticks/rev, noise 0.01
//  m per metre (per-wheel Gaussian per step), scale error 0, sampled at frame times, seed 1".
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
#define STEREOBENCH_SIMULATED_ENCODER_PARAMS(WHEEL_RADIUS_M, WHEEL_BASE_M)             \
  ::stereobench::BoolParam(                                                            \
      "simulate_encoders", true,                                                       \
      "derive wheel-encoder ticks from the ground truth (stated noise model)"),        \
      ::stereobench::DoubleParam("wheel_radius_m", WHEEL_RADIUS_M, 1e-3, 10.0, "m",    \
                                 "wheel radius of the simulated differential drive"),  \
      ::stereobench::DoubleParam("wheel_base_m", WHEEL_BASE_M, 1e-3, 100.0, "m",       \
                                 "distance between the simulated wheels"),             \
      ::stereobench::IntParam("ticks_per_rev", 2048, 1, 1e9, "",                       \
                              "simulated encoder ticks per wheel revolution"),         \
      ::stereobench::DoubleParam(                                                      \
          "encoder_noise_per_m", 0.01, 0.0, 1.0, "m/m",                                \
          "std of each wheel's per-step distance error per metre travelled"),          \
      ::stereobench::DoubleParam("encoder_scale_error", 0.0, -0.5, 0.5, "",            \
                                 "systematic relative distance error of both wheels"), \
      ::stereobench::DoubleParam("encoder_rate_hz", 0.0, 0.0, 10000.0, "Hz",           \
                                 "encoder sampling rate; 0 samples at frame times"),   \
      ::stereobench::IntParam("seed", 1, 0, 9007199254740992.0, "",                    \
                              "seed of the simulated encoder noise")

// The options from the parameters declared by STEREOBENCH_SIMULATED_ENCODER_PARAMS.
SimulatedEncoderOptions SimulatedEncoderOptionsFromParams(const ParamValues& params);

}  // namespace stereobench

#endif  // STEREOBENCH_DATASETS_SIMULATED_ENCODERS_H_
