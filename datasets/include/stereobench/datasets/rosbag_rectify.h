// The stereo calibration of a ROS camera pair from its two sensor_msgs/CameraInfo messages, and
// the rectification of raw images with it. Kept apart on purpose: a shared rectification for every
// source is being built in datasets/, and this file is what switches to it.
#ifndef STEREOBENCH_DATASETS_ROSBAG_RECTIFY_H_
#define STEREOBENCH_DATASETS_ROSBAG_RECTIFY_H_

#include "stereobench/datasets/rosbag_messages.h"
#include "stereobench/types.h"

#include <opencv2/core.hpp>

#include <string>

namespace stereobench {
namespace datasets {

enum class RectifyMode {
  kAuto,  // remap when either camera has distortion or a rectification rotation R != I
  kYes,   // always remap with K, D, R, P
  kNo,    // the images are rectified already (image_rect topics): use P as it is
};

// "auto" | "yes" | "no" (any case); throws Error(kConfig).
RectifyMode ParseRectifyMode(const std::string& text);

struct CameraInfoStereo {
  // Rectified model from the P matrices (fx, fy, cx, cy of P_left; baseline -P_right[3] /
  // P_right[0]), image size from the camera_info; robot_from_cam left at identity (the caller
  // knows the mounting). `raw` is filled when the images are remapped.
  StereoCalibration calibration;
  bool remap = false;
  // cv::remap maps (CV_16SC2 + CV_16UC1) of each camera, when remap.
  cv::Mat left_map1, left_map2, right_map1, right_map2;
  // Rotation of the rectified left camera in the raw left camera's frame (R_left^T): turns a
  // mounting given for the raw camera (tf) into the rectified one.
  cv::Matx33d raw_from_rectified = cv::Matx33d::eye();
};

// Builds the model of a pair. `where` names the two topics in messages. Throws Error(kInput) when
// P is missing (all zeros), when the two P matrices do not describe one rectified pair (fx, fy,
// cx, cy differ, or right P[3] does not give a positive baseline), or when K/D are unusable.
CameraInfoStereo StereoFromCameraInfo(const RosCameraInfo& left, const RosCameraInfo& right,
                                      RectifyMode mode, const std::string& where);

// The rectified image of one camera (`left` picks the maps); `gray` as it is when no remap.
cv::Mat RectifyImage(const CameraInfoStereo& stereo, bool left, const cv::Mat& gray);

}  // namespace datasets
}  // namespace stereobench

#endif  // STEREOBENCH_DATASETS_ROSBAG_RECTIFY_H_
