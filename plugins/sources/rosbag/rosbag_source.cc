// The `rosbag` source plugin: location = a ROS 1 .bag file, a ROS 2 bag folder or its .db3 file;
// every choice of topics and models is a spec key (docs/rosbag.md). A thin wrapper over
// stereobench::datasets::RosbagSequence.
#include "stereobench/datasets/rosbag.h"
#include "stereobench/plugin.h"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace {

using stereobench::Error;
using stereobench::ErrorCode;
namespace ds = stereobench::datasets;

class RosbagSource : public stereobench::Source {
 public:
  RosbagSource(const stereobench::ParamValues& p, const stereobench::HostServices& host)
      : host_(host) {
    options_.left = p.GetString("left");
    options_.right = p.GetString("right");
    options_.left_info = p.GetString("left_info");
    options_.right_info = p.GetString("right_info");
    options_.odometry = p.GetString("odometry");
    options_.odometry_from = ds::ParseOdometryFrom(p.GetString("odometry_from"));
    options_.groundtruth = p.GetString("groundtruth");
    options_.groundtruth_file = p.GetString("groundtruth_file");
    options_.pair_tolerance_ns = std::llround(p.GetDouble("pair_tolerance_ms") * 1e6);
    options_.rectify = ds::ParseRectifyMode(p.GetString("rectify"));
    options_.wheel_radius_m = p.GetDouble("wheel_radius_m");
    options_.wheel_base_m = p.GetDouble("wheel_base_m");
    options_.ticks_per_rev = p.GetDouble("ticks_per_rev");
    options_.robot_file = p.GetString("robot_file");
    options_.left_wheel_joint = p.GetString("left_wheel_joint");
    options_.right_wheel_joint = p.GetString("right_wheel_joint");
    options_.base_frame = p.GetString("base_frame");
    options_.camera_height_m = p.GetDouble("camera_height_m");
    options_.on_error = ds::ParseOnError(p.GetString("on_error"));
  }

  void Open(const std::string& location) override {
    if (location.empty()) {
      throw Error(ErrorCode::kConfig,
                  "rosbag: expected a bag, e.g. rosbag:/data/run1.bag or rosbag:/data/run1 (a ROS "
                  "2 bag folder)");
    }
    sequence_ = std::make_unique<ds::RosbagSequence>(location, options_);
    for (const std::string& note : sequence_->topics().notes) host_.Info("rosbag: " + note);
    if (sequence_->unpaired_left() + sequence_->unpaired_right() > 0) {
      host_.Warn("rosbag: " + std::to_string(sequence_->unpaired_left()) + " left and " +
                 std::to_string(sequence_->unpaired_right()) +
                 " right images without a partner within pair_tolerance_ms are not used");
    }
    for (const std::string& s : sequence_->Skipped()) host_.Warn("rosbag: " + s);
  }

  const stereobench::SequenceInfo& Info() const override { return Sequence().Info(); }
  bool Next(stereobench::SourceFrame* out) override { return Sequence().Next(out); }
  std::vector<std::string> Skipped() const override {
    return sequence_ ? sequence_->Skipped() : std::vector<std::string>{};
  }

 private:
  ds::RosbagSequence& Sequence() const {
    if (!sequence_) throw Error(ErrorCode::kInternal, "rosbag: Open() was not called");
    return *sequence_;
  }

  stereobench::HostServices host_;
  ds::RosbagOptions options_;
  std::unique_ptr<ds::RosbagSequence> sequence_;
};

const StereobenchParamSpec kParams[] = {
    stereobench::StringParam("left", "",
                             "left image topic (Image or CompressedImage); empty: "
                             "the only stereo pair with camera_info"),
    stereobench::StringParam("right", "", "right image topic; empty: picked with left"),
    stereobench::StringParam("left_info", "", "left CameraInfo topic; empty: beside the image"),
    stereobench::StringParam("right_info", "", "right CameraInfo topic; empty: beside the image"),
    stereobench::StringParam("odometry", "",
                             "JointState (positions or velocities), Int32/Int64MultiArray ticks "
                             "or nav_msgs/Odometry topic; empty: the only JointState or ticks one"),
    stereobench::EnumParam("odometry_from", "pose", "pose,twist",
                           "nav_msgs/Odometry: its poses (and pose covariances), or its twists "
                           "integrated (and twist covariances)"),
    stereobench::StringParam("groundtruth", "",
                             "PoseStamped or nav_msgs/Odometry topic of world_from_robot; "
                             "empty: the only PoseStamped topic"),
    stereobench::StringParam("groundtruth_file", "",
                             "TUM file (t x y z qx qy qz qw) of world_from_robot instead"),
    stereobench::DoubleParam("pair_tolerance_ms", 5.0, 0.0, 1000.0, "ms",
                             "largest left/right stamp difference of a stereo pair"),
    stereobench::EnumParam("rectify", "auto", "auto,yes,no",
                           "remap with K, D, R, P: auto = when D != 0 or R != I"),
    stereobench::DoubleParam("wheel_radius_m", 0.0, 0.0, 100.0, "m",
                             "wheel radius; 0: from robot.yaml beside the bag"),
    stereobench::DoubleParam("wheel_base_m", 0.0, 0.0, 100.0, "m",
                             "distance between the wheels; 0: from robot.yaml"),
    stereobench::DoubleParam("ticks_per_rev", 0.0, 0.0, 1e9, "",
                             "encoder ticks per revolution (JointState: resolution, default "
                             "2^20); 0: from robot.yaml"),
    stereobench::StringParam("robot_file", "",
                             "wheel model (native robot.yaml); empty: "
                             "robot.yaml beside the bag when present"),
    stereobench::StringParam("left_wheel_joint", "",
                             "JointState name of the left wheel; empty: the one with 'left'"),
    stereobench::StringParam("right_wheel_joint", "",
                             "JointState name of the right wheel; empty: the one with 'right'"),
    stereobench::StringParam("base_frame", "base_link",
                             "robot frame for /tf_static (robot_from_cam)"),
    stereobench::DoubleParam("camera_height_m", 0.0, 0.0, 10.0, "m",
                             "without /tf_static: forward-looking camera at this height"),
    stereobench::EnumParam("on_error", "fail", "fail,skip",
                           "bad frame or damaged bag: fail naming bag/topic/message, or skip "
                           "and record it"),
};

}  // namespace

STEREOBENCH_REGISTER_PLUGIN(RosbagSource, "rosbag", "1.1.0",
                            "stereo images, camera_info, wheel odometry and ground truth from a "
                            "ROS 1 bag or a ROS 2 sqlite3 bag",
                            kParams, SB_FLAG_NONE)
