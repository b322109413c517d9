#include "stereobench/datasets/rosbag_rectify.h"

#include "stereobench/error.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

namespace stereobench {
namespace datasets {
namespace {

cv::Matx33d Mat3(const std::array<double, 9>& a) {
  return cv::Matx33d(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8]);
}

bool IsIdentity(const std::array<double, 9>& r) {
  const cv::Matx33d m = Mat3(r);
  return cv::norm(m - cv::Matx33d::eye(), cv::NORM_INF) < 1e-12 || cv::norm(m) == 0.0;
}

bool Close(double a, double b) { return std::abs(a - b) <= 1e-6 * std::max(1.0, std::abs(a)); }

std::string Num(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", v);
  return text;
}

void Maps(const RosCameraInfo& info, const std::string& where, cv::Mat* map1, cv::Mat* map2) {
  cv::Matx33d r = Mat3(info.R);
  if (cv::norm(r) == 0.0) r = cv::Matx33d::eye();  // an unset R means none
  const cv::Matx33d new_k(info.P[0], info.P[1], info.P[2], info.P[4], info.P[5], info.P[6],
                          info.P[8], info.P[9], info.P[10]);
  const cv::Size size(static_cast<int>(info.width), static_cast<int>(info.height));
  try {
    if (info.distortion_model == "equidistant") {
      if (info.D.size() != 4) {
        throw Error(ErrorCode::kInput, where + ": equidistant distortion with " +
                                           std::to_string(info.D.size()) +
                                           " coefficients, expected 4");
      }
      cv::fisheye::initUndistortRectifyMap(Mat3(info.K), info.D, r, new_k, size, CV_16SC2, *map1,
                                           *map2);
    } else {
      const size_t n = info.D.size();
      if (n != 0 && n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
        throw Error(ErrorCode::kInput, where + ": " + std::to_string(n) +
                                           " distortion coefficients (expected 0, 4, 5, 8, 12 "
                                           "or 14 for " +
                                           (info.distortion_model.empty() ? std::string("plumb_bob")
                                                                          : info.distortion_model) +
                                           ")");
      }
      cv::initUndistortRectifyMap(Mat3(info.K), info.D, r, new_k, size, CV_16SC2, *map1, *map2);
    }
  } catch (const cv::Exception& e) {
    throw Error(ErrorCode::kInput, where + ": cannot build the rectification maps: " + e.what());
  }
}

}  // namespace

RectifyMode ParseRectifyMode(const std::string& text) {
  std::string t = text;
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return std::tolower(c); });
  if (t == "auto") return RectifyMode::kAuto;
  if (t == "yes") return RectifyMode::kYes;
  if (t == "no") return RectifyMode::kNo;
  throw Error(ErrorCode::kConfig, "rectify: expected one of auto, yes, no, got '" + text + "'");
}

CameraInfoStereo StereoFromCameraInfo(const RosCameraInfo& left, const RosCameraInfo& right,
                                      RectifyMode mode, const std::string& where) {
  for (const RosCameraInfo* info : {&left, &right}) {
    const char* side = info == &left ? "left" : "right";
    if (info->P[0] == 0.0 || info->P[5] == 0.0) {
      throw Error(ErrorCode::kInput,
                  where + ": the " + side +
                      " camera_info has no projection matrix P (fx = P[0] = " + Num(info->P[0]) +
                      "): calibrate the pair as a stereo pair (camera_calibration) first");
    }
    for (double v : info->P) {
      if (!std::isfinite(v)) {
        throw Error(ErrorCode::kInput, where + ": the " + side + " P has a non-finite entry");
      }
    }
    if (info->width == 0 || info->height == 0 || info->width > 65535 || info->height > 65535) {
      throw Error(ErrorCode::kInput, where + ": the " + side + " camera_info gives a size of " +
                                         std::to_string(info->width) + "x" +
                                         std::to_string(info->height));
    }
  }
  const auto& pl = left.P;
  const auto& pr = right.P;
  if (!Close(pl[0], pr[0]) || !Close(pl[5], pr[5]) || !Close(pl[2], pr[2]) ||
      !Close(pl[6], pr[6])) {
    throw Error(ErrorCode::kInput,
                where + ": the two P matrices are not one rectified pair: left fx fy cx cy = " +
                    Num(pl[0]) + " " + Num(pl[5]) + " " + Num(pl[2]) + " " + Num(pl[6]) +
                    ", right " + Num(pr[0]) + " " + Num(pr[5]) + " " + Num(pr[2]) + " " +
                    Num(pr[6]));
  }
  if (left.width != right.width || left.height != right.height) {
    throw Error(ErrorCode::kInput, where + ": left camera_info is " + std::to_string(left.width) +
                                       "x" + std::to_string(left.height) + ", right " +
                                       std::to_string(right.width) + "x" +
                                       std::to_string(right.height));
  }
  CameraInfoStereo out;
  PinholeStereo& rect = out.calibration.rectified;
  rect.fx = pl[0];
  rect.fy = pl[5];
  rect.cx = pl[2];
  rect.cy = pl[6];
  // P[3] = -fx * x of the camera in the rectified left frame (0 for the left one).
  rect.baseline_m = -pr[3] / pr[0] + pl[3] / pl[0];
  rect.width = static_cast<int>(left.width);
  rect.height = static_cast<int>(left.height);
  if (!(rect.baseline_m > 0) || !std::isfinite(rect.baseline_m)) {
    throw Error(ErrorCode::kInput,
                where + ": baseline from the right P (-P[3]/P[0]) is " + Num(rect.baseline_m) +
                    " m, expected > 0 (are left and right swapped? set left= and right=)");
  }

  auto distorted = [](const RosCameraInfo& i) {
    for (double d : i.D) {
      if (d != 0.0) return true;
    }
    return false;
  };
  out.remap = mode == RectifyMode::kYes ||
              (mode == RectifyMode::kAuto && (distorted(left) || distorted(right) ||
                                              !IsIdentity(left.R) || !IsIdentity(right.R)));
  if (out.remap) {
    Maps(left, where + " (left)", &out.left_map1, &out.left_map2);
    Maps(right, where + " (right)", &out.right_map1, &out.right_map2);
    cv::Matx33d rl = Mat3(left.R), rr = Mat3(right.R);
    if (cv::norm(rl) == 0.0) rl = cv::Matx33d::eye();
    if (cv::norm(rr) == 0.0) rr = cv::Matx33d::eye();
    RawStereo raw;
    raw.left.K = Mat3(left.K);
    raw.left.D = left.D;
    raw.left.width = static_cast<int>(left.width);
    raw.left.height = static_cast<int>(left.height);
    raw.right.K = Mat3(right.K);
    raw.right.D = right.D;
    raw.right.width = static_cast<int>(right.width);
    raw.right.height = static_cast<int>(right.height);
    // x_right_rect = x_left_rect - (B, 0, 0): x_right = Rr^T (Rl x_left - (B, 0, 0)).
    raw.R = rr.t() * rl;
    raw.T = -(rr.t() * cv::Vec3d(rect.baseline_m, 0, 0));
    out.calibration.raw = raw;
    out.raw_from_rectified = rl.t();
  }
  return out;
}

cv::Mat RectifyImage(const CameraInfoStereo& stereo, bool left, const cv::Mat& gray) {
  if (!stereo.remap) return gray;
  cv::Mat out;
  cv::remap(gray, out, left ? stereo.left_map1 : stereo.right_map1,
            left ? stereo.left_map2 : stereo.right_map2, cv::INTER_LINEAR);
  return out;
}

}  // namespace datasets
}  // namespace stereobench
