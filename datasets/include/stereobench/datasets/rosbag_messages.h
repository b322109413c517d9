// Decoders of the ROS messages a stereo + odometry recording carries, from either serialization
// (ROS 1 or ROS 2 CDR, rosbag_file.h). Each Decode* checks every length against the bytes
// present and throws Error(kInput) with what is wrong ("field 'data': 921600 bytes declared,
// 512 left"); the caller prefixes the bag, topic and message index.
#ifndef STEREOBENCH_DATASETS_ROSBAG_MESSAGES_H_
#define STEREOBENCH_DATASETS_ROSBAG_MESSAGES_H_

#include "stereobench/datasets/rosbag_file.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace stereobench {
namespace datasets {

// std_msgs/Header: the stamp in ns (ROS 1 time or ROS 2 builtin_interfaces/Time) and frame_id.
struct RosHeader {
  int64_t stamp_ns = 0;
  std::string frame_id;
};

// sensor_msgs/Image.
struct RosImage {
  RosHeader header;
  uint32_t height = 0;
  uint32_t width = 0;
  std::string encoding;  // "mono8", "bgr8", "rgb8", "mono16", ...
  uint8_t is_bigendian = 0;
  uint32_t step = 0;  // bytes per row
  std::vector<uint8_t> data;
};

// sensor_msgs/CompressedImage.
struct RosCompressedImage {
  RosHeader header;
  std::string format;  // "png", "jpeg", "mono8; png compressed", ...
  std::vector<uint8_t> data;
};

// sensor_msgs/CameraInfo (the fields a rectification needs).
struct RosCameraInfo {
  RosHeader header;
  uint32_t height = 0;
  uint32_t width = 0;
  std::string distortion_model;  // "plumb_bob", "rational_polynomial", "equidistant"
  std::vector<double> D;
  std::array<double, 9> K{};   // row-major 3x3
  std::array<double, 9> R{};   // rectification rotation, row-major 3x3
  std::array<double, 12> P{};  // rectified projection, row-major 3x4
};

// sensor_msgs/JointState.
struct RosJointState {
  RosHeader header;
  std::vector<std::string> name;
  std::vector<double> position;  // rad for revolute joints
  std::vector<double> velocity;
  std::vector<double> effort;
};

// nav_msgs/Odometry: pose in header.frame_id, twist in child_frame_id.
struct RosOdometry {
  RosHeader header;
  std::string child_frame_id;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();      // frame_id from child_frame_id
  std::array<double, 36> pose_covariance{};                    // row-major, (x y z rotx roty rotz)
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();   // m/s, child frame
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // rad/s, child frame
  std::array<double, 36> twist_covariance{};
};

// geometry_msgs/PoseStamped.
struct RosPoseStamped {
  RosHeader header;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

// geometry_msgs/TransformStamped (an element of tf2_msgs/TFMessage).
struct RosTransform {
  RosHeader header;            // header.frame_id: the parent
  std::string child_frame_id;  // parent_from_child = transform
  Eigen::Isometry3d parent_from_child = Eigen::Isometry3d::Identity();
};

// A wheel-ticks message: std_msgs/Int32MultiArray or Int64MultiArray holding [left, right]
// cumulative ticks. These have no header: the sample takes the bag's record time.
struct RosTicks {
  std::vector<int64_t> data;
};

// The header at the start of a message whose first field is a std_msgs/Header (Image,
// CompressedImage, CameraInfo, ...), without decoding the rest.
RosHeader DecodeHeaderOnly(const std::vector<uint8_t>& bytes, BagEncoding encoding);
RosImage DecodeImage(const std::vector<uint8_t>& bytes, BagEncoding encoding);
RosCompressedImage DecodeCompressedImage(const std::vector<uint8_t>& bytes, BagEncoding encoding);
RosCameraInfo DecodeCameraInfo(const std::vector<uint8_t>& bytes, BagEncoding encoding);
RosJointState DecodeJointState(const std::vector<uint8_t>& bytes, BagEncoding encoding);
RosOdometry DecodeOdometry(const std::vector<uint8_t>& bytes, BagEncoding encoding);
RosPoseStamped DecodePoseStamped(const std::vector<uint8_t>& bytes, BagEncoding encoding);
std::vector<RosTransform> DecodeTfMessage(const std::vector<uint8_t>& bytes, BagEncoding encoding);
// `type` is the normalised type name: std_msgs/Int32MultiArray or std_msgs/Int64MultiArray.
RosTicks DecodeTicks(const std::vector<uint8_t>& bytes, BagEncoding encoding,
                     const std::string& type);

// An 8-bit grey image of `image`: mono8 as it is, bgr8/rgb8/bgra8/rgba8 through OpenCV's grey
// conversion. Throws Error(kInput) for 16-bit and float encodings ("16-bit images are not read:
// convert to mono8"), unknown encodings, or a step/data size that does not match.
cv::Mat ImageToGray(const RosImage& image);
// Decodes a CompressedImage (PNG, JPEG, anything cv::imdecode reads) to 8-bit grey; a 16-bit PNG
// is refused like a 16-bit Image.
cv::Mat CompressedImageToGray(const RosCompressedImage& image);

}  // namespace datasets
}  // namespace stereobench

#endif  // STEREOBENCH_DATASETS_ROSBAG_MESSAGES_H_
