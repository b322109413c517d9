// Fusion `dead_reckoning`: the pose as the composition of per-frame motion increments, taken from
// the vision estimate, the wheel encoders, or the vision estimate with the encoders as fallback.
//
// source: auto      vision increment when the frame's estimate is valid, else the odometry one;
//         encoders  the odometry increment only (the encoder-only baseline);
//         vision    the vision increment only (identity when it is invalid).
// The odometry increment, with wheel ticks, is IntegrateOdometry() (exact arcs) from the last
// sample of the previous frame through this frame's samples; without ticks it is the host's
// FusionInput::odometry_increment (a sequence with odometry poses, e.g. nav_msgs/Odometry), the
// motion between the last poses of the two frames. By default the increments are composed in SE(3),
// so a vision-only run follows slopes and flying vehicles; with planar: true every increment is
// projected onto the ground plane (x, y, yaw) before it is composed, so the pose stays at z = 0
// with no roll or pitch: the model of a ground robot on a flat floor (the thesis's), which
// removes the vision estimate's out-of-plane noise there and is wrong anywhere else.
//
// No uncertainty model: covariance_xy_theta stays zero (the ekf plugin propagates one).
#include "stereobench/kinematics.h"
#include "stereobench/plugin.h"

#include <string>

namespace stereobench {
namespace {

enum class Source { kAuto, kEncoders, kVision };

Eigen::Isometry3d Planar(const Eigen::Isometry3d& motion) {
  double x, y, theta;
  PlanarFromPose(motion, &x, &y, &theta);
  return PlanarPose(x, y, theta);
}

class DeadReckoning : public Fusion {
 public:
  DeadReckoning(const ParamValues& p, const HostServices& host) : host_(host) {
    const std::string& s = p.GetString("source");
    source_ = s == "encoders" ? Source::kEncoders : s == "vision" ? Source::kVision : Source::kAuto;
    planar_ = p.GetBool("planar");
  }

  // source: encoders integrates the odometry alone (ticks or poses): refused before the first
  // frame on a sequence without either.
  uint32_t Needs() const override {
    return source_ == Source::kEncoders ? SB_FLAG_NEEDS_ODOMETRY : SB_FLAG_NONE;
  }

  FusionOutput Update(const FusionInput& input) override {
    FusionOutput out;
    const bool has_samples =
        input.robot != nullptr && input.odometry != nullptr && !input.odometry->empty();
    // Neither ticks nor poses: the host refuses such a sequence before the first frame
    // (Needs()); a sequence whose odometry starts late holds the pose until it does (the
    // warning below).
    // The encoder increment since the previous frame; the first sample ever seen is the origin.
    Eigen::Isometry3d encoder_motion = Eigen::Isometry3d::Identity();
    bool encoder_valid = false;
    if (has_samples) {
      const WheelOdometrySample& base = has_last_ ? last_ : input.odometry->front();
      encoder_motion = IntegrateOdometry(*input.robot, base, *input.odometry);
      last_ = input.odometry->back();
      has_last_ = true;
      encoder_valid = true;
    } else if (input.robot != nullptr && has_last_) {
      encoder_valid = true;  // no new samples: the robot did not move
    } else if (input.robot == nullptr && input.odometry_increment != nullptr) {
      encoder_motion = input.odometry_increment->robot_prev_from_robot_cur;
      encoder_valid = true;
    }
    if (input.first_frame) {
      world_from_robot_ = Eigen::Isometry3d::Identity();
      out.world_from_robot = world_from_robot_;
      return out;
    }

    const bool vision_valid = input.vision != nullptr && input.vision->valid;
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    if (source_ == Source::kVision || (source_ == Source::kAuto && vision_valid)) {
      if (vision_valid) {
        motion = input.vision->robot_prev_from_robot_cur;
        out.vision_used = true;
      }
    } else if (encoder_valid) {
      motion = encoder_motion;
    } else if (!warned_) {
      host_.Warn("dead_reckoning: neither a valid vision estimate nor odometry at t_ns " +
                 std::to_string(input.t_ns) + "; holding the pose");
      warned_ = true;
    }
    if (planar_) motion = Planar(motion);
    world_from_robot_ = world_from_robot_ * motion;
    if (planar_) world_from_robot_ = Planar(world_from_robot_);
    out.world_from_robot = world_from_robot_;
    return out;
  }

 private:
  const HostServices& host_;
  Source source_;
  bool planar_;
  Eigen::Isometry3d world_from_robot_ = Eigen::Isometry3d::Identity();
  WheelOdometrySample last_;
  bool has_last_ = false;
  bool warned_ = false;
};

const StereobenchParamSpec kParams[] = {
    EnumParam("source", "auto", "auto,encoders,vision",
              "increments from: vision with encoder fallback, encoders only, vision only"),
    BoolParam("planar", false,
              "project every increment onto the ground plane (x, y, yaw): a ground robot's model"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::DeadReckoning, "dead_reckoning", "1.1.0",
                            "pose by composing vision or odometry (ticks or poses) increments",
                            stereobench::kParams, SB_FLAG_NONE)
