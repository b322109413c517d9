// The data model shared by the host and every plugin.
//
// Conventions (see DESIGN.md):
// - timestamps are int64_t nanoseconds, named t_ns;
// - poses are Eigen::Isometry3d named by the frames they map: world_from_robot maps a point in the
//   robot frame into the world frame;
// - robot frame: x forward, y left, z up; camera frame: x right, y down, z forward.
#ifndef STEREOBENCH_TYPES_H_
#define STEREOBENCH_TYPES_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace stereobench {

// Rectified pinhole stereo model: both images share fx, fy, cx, cy; the right camera sits
// `baseline_m` along the left camera's +x axis. Disparity d = x_left - x_right > 0 and depth
// z = fx * baseline_m / d.
struct PinholeStereo {
  double fx = 0.0;          // px
  double fy = 0.0;          // px
  double cx = 0.0;          // px
  double cy = 0.0;          // px
  double baseline_m = 0.0;  // m, > 0
  int width = 0;            // px
  int height = 0;           // px
};

// One raw (unrectified) camera: intrinsics K and distortion D in OpenCV's model.
struct RawCamera {
  cv::Matx33d K = cv::Matx33d::eye();
  std::vector<double> D;  // k1 k2 p1 p2 [k3 ...]
  int width = 0;
  int height = 0;
};

// Unrectified stereo model from which the rectified one is derived with cv::stereoRectify.
// R, T map a point from the left camera frame into the right camera frame.
struct RawStereo {
  RawCamera left;
  RawCamera right;
  cv::Matx33d R = cv::Matx33d::eye();
  cv::Vec3d T{0, 0, 0};
};

struct StereoCalibration {
  PinholeStereo rectified;
  std::optional<RawStereo> raw;
  // Pose of the (rectified) left camera in the robot frame.
  Eigen::Isometry3d robot_from_cam = Eigen::Isometry3d::Identity();

  // The conventional mounting: camera looking along the robot's x axis, image x to the robot's
  // right, image y down.
  static Eigen::Isometry3d ForwardLookingRobotFromCam(double height_m = 0.0);
};

// Differential-drive wheel model.
struct RobotModel {
  double wheel_radius_m = 0.0;
  double wheel_base_m = 0.0;   // distance between the two wheels' contact points
  double ticks_per_rev = 0.0;  // encoder ticks per wheel revolution
};

// One encoder reading: cumulative tick counts of both wheels.
struct WheelOdometrySample {
  int64_t t_ns = 0;
  int64_t left_ticks = 0;
  int64_t right_ticks = 0;
};

// One odometry message as robots publish it (nav_msgs/Odometry): the robot's pose in the
// odometry frame (the frame the odometry started in, which drifts) and, when known, its velocity.
// Unlike WheelOdometrySample it needs no wheel model: whatever integrates the robot's motion
// (wheels, a legged robot's kinematics, a visual-inertial odometry) can publish it. The host turns
// consecutive samples into a relative motion (OdometryIncrement below).
struct PoseOdometrySample {
  int64_t t_ns = 0;
  Eigen::Isometry3d odom_from_robot = Eigen::Isometry3d::Identity();
  // Covariance of [translation (m); rotation vector (rad)] of odom_from_robot, both perturbations
  // in the odometry frame (t + dt, Exp(dw) R: nav_msgs/Odometry's pose covariance, rotations
  // about the fixed axes). It is absolute: a dead-reckoning odometry's grows with the distance.
  Eigen::Matrix<double, 6, 6> pose_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  bool has_pose_covariance = false;
  // Velocity of the robot in its own frame (nav_msgs/Odometry's twist, in child_frame_id), taken
  // as the mean velocity over the interval since the previous sample.
  bool has_twist = false;
  Eigen::Vector3d linear_velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity_radps = Eigen::Vector3d::Zero();
  // Covariance of [linear (m/s); angular (rad/s)] velocity, robot frame.
  Eigen::Matrix<double, 6, 6> twist_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  bool has_twist_covariance = false;
};

// The robot's motion since the previous frame as the odometry measured it, whichever kind the
// sequence has (the host's conversion: PoseOdometryIncrement in kinematics.h for poses):
//   - ticks: IntegrateOdometry() from the previous frame's last sample (exact arcs), no
//     covariance (a fusion plugin has the wheel model and its own per-wheel noise);
//   - poses: odom_from_robot(previous frame's last sample)^-1 * odom_from_robot(this frame's last
//     sample), identity when the frame brought no sample; covariance from the messages when they
//     carry usable ones (IncrementCovarianceFromPoses, IncrementCovarianceFromTwists in
//     kinematics.h), else none and the fusion plugin's own noise model applies.
struct OdometryIncrement {
  Eigen::Isometry3d robot_prev_from_robot_cur = Eigen::Isometry3d::Identity();
  // Covariance of [translation (m); rotation vector (rad)] in the previous robot frame, the
  // convention of RobotMotionEstimate::covariance.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  bool has_covariance = false;
  enum class Kind { kTicks, kPoses } kind = Kind::kTicks;
  int samples = 0;  // odometry samples of this frame (0: the identity, the robot did not move)
};

struct StereoFrame {
  int64_t index = 0;  // 0-based position in the sequence
  int64_t t_ns = 0;
  cv::Mat left;   // CV_8UC1, rectified
  cv::Mat right;  // CV_8UC1, rectified
  const StereoCalibration* calibration = nullptr;
};

// Where a feature's current state came from.
enum class FeatureOrigin : int {
  kDetected = 0,       // found by the detector this frame, not yet matched
  kTracked = 1,        // carried over from the previous frame by the tracker
  kStereoMatched = 2,  // right correspondence from a feature/descriptor matcher
  kBlockMatched = 3,   // right correspondence recovered by block matching
};
const char* ToString(FeatureOrigin origin);

struct Feature {
  int64_t id = -1;         // stable across frames while tracked
  cv::Point2f left;        // px, in the rectified left image
  cv::Point2f right;       // px, valid when has_right
  bool has_right = false;  // a right correspondence was found
  float disparity_px = 0;  // left.x - right.x (rectified), valid when has_right
  float response = 0;      // detector score (larger is stronger)
  // Disparity predicted for this feature from a prior (odometry + its previous 3D point);
  // <= 0 when unknown.
  float predicted_disparity_px = 0;
  Eigen::Vector3d cam_point = Eigen::Vector3d::Zero();  // m, left camera frame
  bool has_point = false;
  int track_length = 0;  // number of frames this id has been seen before this one
  bool tracked = false;  // continues a feature of the previous frame
  int matched_by = -1;   // index of the stereo-chain plugin that matched it, -1 if none
  FeatureOrigin origin = FeatureOrigin::kDetected;
  int descriptor_row = -1;  // row in FeatureSet::descriptors, -1 if none
};

struct FeatureSet {
  std::vector<Feature> features;
  cv::Mat descriptors;  // one row per descriptor; Feature::descriptor_row indexes it

  size_t size() const { return features.size(); }
  void clear() {
    features.clear();
    descriptors.release();
  }
};

// Relative motion of the camera measured by an estimator.
struct MotionEstimate {
  bool valid = false;
  // Pose of the current camera in the previous camera's frame.
  Eigen::Isometry3d cam_prev_from_cam_cur = Eigen::Isometry3d::Identity();
  // Covariance of [translation (m); rotation vector (rad)] in the previous camera frame.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  bool has_covariance = false;
  int used = 0;                                               // features that entered the estimate
  int inliers = 0;                                            // features consistent with it
  double fitness = std::numeric_limits<double>::quiet_NaN();  // estimator-specific residual
  std::string reason;                                         // why it is invalid, when it is
};

struct TimedPose {
  int64_t t_ns = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

}  // namespace stereobench

#endif  // STEREOBENCH_TYPES_H_
