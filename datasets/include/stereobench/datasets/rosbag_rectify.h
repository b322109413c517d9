// The stereo calibration of a ROS camera pair from its two sensor_msgs/CameraInfo messages: the
// conversion into the shared StereoRectifier (rectification.h), which every source uses.
#ifndef STEREOBENCH_DATASETS_ROSBAG_RECTIFY_H_
#define STEREOBENCH_DATASETS_ROSBAG_RECTIFY_H_

#include "stereobench/datasets/rectification.h"
#include "stereobench/datasets/rosbag_messages.h"

#include <string>

namespace stereobench {
namespace datasets {

// The rosbag source's `rectify` parameter: "auto" | "yes" (kAlways) | "no" (kNever), any case;
// throws Error(kConfig).
RemapMode ParseRectifyMode(const std::string& text);

// One camera_info as the rectifier takes it: distortion_model "equidistant" is
// DistortionModel::kEquidistant, any other (plumb_bob, rational_polynomial, empty) radial-
// tangential; an all-zero R (unset) is the identity. `side` ("left", "right") names it in
// messages. Throws Error(kInput) "where: ..." when P is missing (all zeros: an uncalibrated
// camera), has a non-finite entry, or the size is 0 or over 65535.
CameraRectification CameraRectificationFromInfo(const RosCameraInfo& info, const std::string& side,
                                                const std::string& where);

// Both conversions and StereoRectifier::FromCameraInfo (its checks of the pair, then the maps of
// the cameras `mode` remaps). `where` names the two topics in messages.
StereoRectifier StereoFromCameraInfo(const RosCameraInfo& left, const RosCameraInfo& right,
                                     RemapMode mode, const std::string& where);

}  // namespace datasets
}  // namespace stereobench

#endif  // STEREOBENCH_DATASETS_ROSBAG_RECTIFY_H_
