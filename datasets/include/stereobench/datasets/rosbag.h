// A ROS recording (rosbag_file.h) as a stereobench sequence: the stereo image topics paired by
// time stamp, the calibration from their camera_info, odometry (cumulative wheel ticks, or the
// poses of a nav_msgs/Odometry topic), and ground truth. The `rosbag` source plugin is a thin
// wrapper over RosbagSequence; docs/rosbag.md says what is read and how topics are chosen.
#ifndef STEREOBENCH_DATASETS_ROSBAG_H_
#define STEREOBENCH_DATASETS_ROSBAG_H_

#include "stereobench/datasets/native_format.h"
#include "stereobench/datasets/rosbag_file.h"
#include "stereobench/datasets/rosbag_messages.h"
#include "stereobench/datasets/rosbag_rectify.h"
#include "stereobench/interfaces.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace stereobench {
namespace datasets {

// How a nav_msgs/Odometry topic becomes odometry poses (PoseOdometrySample).
enum class OdometryFrom {
  kPose,   // the messages' poses and pose covariances, as published
  kTwist,  // the twists integrated (MotionFromTwist over each interval), twist covariances kept
};
// "pose" | "twist" (case-insensitive); throws Error(kConfig) naming the valid names.
OdometryFrom ParseOdometryFrom(const std::string& text);

struct RosbagOptions {
  // Topics; empty = picked automatically when unambiguous (PickRosbagTopics).
  std::string left;  // sensor_msgs/Image or CompressedImage
  std::string right;
  std::string left_info;  // sensor_msgs/CameraInfo; empty: beside the image topic
  std::string right_info;
  std::string odometry;  // JointState, Int32/Int64MultiArray ticks, or nav_msgs/Odometry
  OdometryFrom odometry_from = OdometryFrom::kPose;  // for a nav_msgs/Odometry topic
  std::string groundtruth;  // geometry_msgs/PoseStamped or nav_msgs/Odometry
  // A TUM file (t x y z qx qy qz qw, t in s) instead of a topic; with neither, BAG.tum,
  // STEM.tum or groundtruth.tum beside the bag when present.
  std::string groundtruth_file;
  // Left and right images whose stamps differ by more than this are not a pair (counted as
  // unpaired), ns, >= 0.
  int64_t pair_tolerance_ns = 5000000;
  RemapMode rectify = RemapMode::kAuto;
  // Wheel model; 0 = from robot_file (else robot.yaml beside the bag, in the native format).
  double wheel_radius_m = 0;
  double wheel_base_m = 0;
  double ticks_per_rev = 0;  // for JointState: the resolution positions are rounded to
  std::string robot_file;
  // JointState joint names of the wheels; empty = the one name containing "left" / "right".
  std::string left_wheel_joint;
  std::string right_wheel_joint;
  // Mounting: from /tf_static (base_frame -> the left camera_info's frame_id) when the bag has
  // it, else StereoCalibration::ForwardLookingRobotFromCam(camera_height_m).
  std::string base_frame = "base_link";
  double camera_height_m = 0;
  // Bad frame (undecodable image, wrong size, stamp out of order): fail, or skip and record.
  // Also what a damaged bag does (BagOpenOptions::skip_damaged).
  OnError on_error = OnError::kFail;
};

// The topics a sequence is read from, with why each was picked.
struct RosbagTopics {
  std::string left, right, left_info, right_info;
  std::string odometry;            // empty: none
  std::string groundtruth;         // empty: none (or groundtruth_file)
  std::vector<std::string> notes;  // "left = /cam0/image_raw (the only stereo pair)", ...
};

// The topics per `options` (given ones checked for existence and type) and, where not given, the
// unambiguous choice: exactly one pair of image topics that have camera_info (left/right told by
// the right P's baseline, else by "left"/"right" in the names), exactly one JointState or ticks
// topic, exactly one PoseStamped topic. Throws Error(kConfig) naming the candidates and the spec
// key to set when a choice is ambiguous or a topic has the wrong type.
RosbagTopics PickRosbagTopics(const BagFile& bag, const RosbagOptions& options);

// One nav_msgs/Odometry message, decoded (pose and twist), as it is in the bag; what the
// pipelines get of it is RosbagSequence::pose_odometry().
struct RosbagOdometryPose {
  int64_t t_ns = 0;  // header stamp
  RosOdometry message;
};

class RosbagSequence {
 public:
  // Opens the bag, picks the topics, reads the calibration and the stamps of every image, pairs
  // them, reads odometry and ground truth. Throws Error(kInput) naming the bag, topic and
  // message index of the first problem (kConfig for an ambiguous or wrong topic choice).
  RosbagSequence(const std::string& path, const RosbagOptions& options);

  const SequenceInfo& Info() const { return info_; }
  // The next stereo pair (decoded, grey, rectified when needed) with its odometry and ground
  // truth, as NativePlayer does; false at the end.
  bool Next(SourceFrame* out);
  // Unpaired images, out-of-order stamps and (on_error: skip) dropped frames, one line each.
  std::vector<std::string> Skipped() const { return skipped_; }

  const BagFile& bag() const { return *bag_; }
  const RosbagTopics& topics() const { return topics_; }
  int64_t unpaired_left() const { return unpaired_left_; }
  int64_t unpaired_right() const { return unpaired_right_; }
  // Odometry as ticks (JointState, ticks topics: what the pipelines get) or, for a
  // nav_msgs/Odometry topic, every message decoded and the odometry poses the pipelines get
  // (odometry_from: the poses, or the twists integrated).
  const std::vector<WheelOdometrySample>& ticks() const { return ticks_; }
  const std::vector<RosbagOdometryPose>& odometry_poses() const { return odometry_poses_; }
  const std::vector<PoseOdometrySample>& pose_odometry() const { return pose_odometry_; }
  const std::vector<TimedPose>& groundtruth() const { return groundtruth_; }

 private:
  struct Pair {
    size_t left_message = 0;  // index into bag messages
    size_t right_message = 0;
    int64_t t_ns = 0;  // the left stamp
  };

  std::string Where(size_t message) const;
  void Problem(const std::string& message);
  void ReadCalibration();
  void ReadImages();
  void ReadOdometry();
  void ReadNavOdometry(int topic);
  void ReadGroundTruth();
  cv::Mat LoadImage(size_t message, bool left) const;
  std::optional<Eigen::Isometry3d> GroundTruthAt(int64_t t_ns) const;

  std::string path_;
  RosbagOptions options_;
  std::unique_ptr<BagFile> bag_;
  RosbagTopics topics_;
  std::optional<StereoRectifier> rectifier_;  // set by ReadCalibration
  StereoCalibration calibration_;
  SequenceInfo info_;
  std::vector<Pair> pairs_;
  std::vector<WheelOdometrySample> ticks_;
  std::vector<RosbagOdometryPose> odometry_poses_;
  std::vector<PoseOdometrySample> pose_odometry_;
  std::vector<TimedPose> groundtruth_;
  std::vector<std::string> skipped_;
  int64_t unpaired_left_ = 0, unpaired_right_ = 0;
  size_t next_ = 0;
  int64_t emitted_ = 0;
  bool have_prev_ = false;
  int64_t prev_t_ns_ = 0;
};

// `dataset info` of a bag: format, duration, every topic with its type, count and rate, and the
// topics a rosbag: spec would read (or why the choice is ambiguous). Throws what OpenBag throws.
std::string DescribeRosbag(const std::string& path, const RosbagOptions& options = {});

}  // namespace datasets
}  // namespace stereobench

#endif  // STEREOBENCH_DATASETS_ROSBAG_H_
