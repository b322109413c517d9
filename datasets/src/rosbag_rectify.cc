#include "stereobench/datasets/rosbag_rectify.h"

#include "rosbag_internal.h"
#include "stereobench/error.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <string>

namespace stereobench {
namespace datasets {
namespace {

using internal::Num;

}  // namespace

RemapMode ParseRectifyMode(const std::string& text) {
  std::string t = text;
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return std::tolower(c); });
  if (t == "auto") return RemapMode::kAuto;
  if (t == "yes") return RemapMode::kAlways;
  if (t == "no") return RemapMode::kNever;
  throw Error(ErrorCode::kConfig, "rectify: expected one of auto, yes, no, got '" + text + "'");
}

CameraRectification CameraRectificationFromInfo(const RosCameraInfo& info, const std::string& side,
                                                const std::string& where) {
  if (info.P[0] == 0.0 || info.P[5] == 0.0) {
    throw Error(ErrorCode::kInput,
                where + ": the " + side +
                    " camera_info has no projection matrix P (fx = P[0] = " + Num(info.P[0]) +
                    "): calibrate the pair as a stereo pair (camera_calibration) first");
  }
  for (double v : info.P) {
    if (!std::isfinite(v)) {
      throw Error(ErrorCode::kInput, where + ": the " + side + " P has a non-finite entry");
    }
  }
  if (info.width == 0 || info.height == 0 || info.width > 65535 || info.height > 65535) {
    throw Error(ErrorCode::kInput, where + ": the " + side + " camera_info gives a size of " +
                                       std::to_string(info.width) + "x" +
                                       std::to_string(info.height));
  }
  CameraRectification c;
  c.K = cv::Matx33d(info.K.data());
  c.model = info.distortion_model == "equidistant" ? DistortionModel::kEquidistant
                                                   : DistortionModel::kRadialTangential;
  c.D = info.D;
  const cv::Matx33d r(info.R.data());
  c.R = cv::norm(r) == 0.0 ? cv::Matx33d::eye() : r;  // an unset R means none
  c.P = cv::Matx34d(info.P.data());
  c.width = static_cast<int>(info.width);
  c.height = static_cast<int>(info.height);
  return c;
}

StereoRectifier StereoFromCameraInfo(const RosCameraInfo& left, const RosCameraInfo& right,
                                     RemapMode mode, const std::string& where) {
  return StereoRectifier::FromCameraInfo(CameraRectificationFromInfo(left, "left", where),
                                         CameraRectificationFromInfo(right, "right", where), where,
                                         mode);
}

}  // namespace datasets
}  // namespace stereobench
