#include "stereobench/datasets/rectification.h"

#include "stereobench/error.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <string>

namespace stereobench {
namespace datasets {
namespace {

std::string Size(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

bool AllZero(const std::vector<double>& d) {
  for (double v : d) {
    if (v != 0.0) return false;
  }
  return true;
}

// The camera's images come out as they go in: no distortion, no rotation, the same intrinsics.
// An equidistant camera never is (with D zero it still maps the angle, not its tangent).
bool IsIdentity(const CameraRectification& c) {
  if (c.model == DistortionModel::kEquidistant) return false;
  if (!AllZero(c.D) || c.R != cv::Matx33d::eye()) return false;
  for (int r = 0; r < 3; ++r) {
    for (int col = 0; col < 3; ++col) {
      if (c.K(r, col) != c.P(r, col)) return false;
    }
  }
  return true;
}

bool Close(double a, double b) { return std::abs(a - b) <= 1e-6 * std::max(std::abs(a), 1.0); }

std::string Digits9(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", v);
  return text;
}

// The coefficient counts OpenCV takes for the model; "" when `c` has one of them.
std::string BadDistortion(const CameraRectification& c) {
  const size_t n = c.D.size();
  if (c.model == DistortionModel::kEquidistant) {
    if (n == 4) return "";
    return "equidistant distortion with " + std::to_string(n) + " coefficients, expected 4";
  }
  if (n == 0 || n == 4 || n == 5 || n == 8 || n == 12 || n == 14) return "";
  return std::to_string(n) +
         " distortion coefficients, expected 0, 4, 5, 8, 12 or 14 (radial-tangential: plumb_bob, "
         "rational_polynomial)";
}

}  // namespace

StereoRectifier StereoRectifier::FromRaw(const RawStereo& raw, const std::string& where) {
  if (raw.left.width != raw.right.width || raw.left.height != raw.right.height) {
    throw Error(ErrorCode::kInput, where + ": the right camera is " +
                                       Size(raw.right.width, raw.right.height) + ", the left one " +
                                       Size(raw.left.width, raw.left.height) +
                                       ": both cameras must have the same size");
  }
  const cv::Size size(raw.left.width, raw.left.height);
  cv::Mat r1, r2, p1, p2, q;
  try {
    cv::stereoRectify(cv::Mat(raw.left.K), raw.left.D, cv::Mat(raw.right.K), raw.right.D, size,
                      cv::Mat(raw.R), cv::Mat(raw.T), r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY,
                      0.0, size);
  } catch (const cv::Exception& e) {
    // OpenCV asserts on what a reader's checks do not cover (a rotation that is not one, ...).
    throw Error(ErrorCode::kInput, where + ": these calibrations cannot be rectified: " + e.what());
  }
  StereoRectifier out;
  out.raw_ = raw;
  const RawCamera* raws[2] = {&raw.left, &raw.right};
  const cv::Mat* rs[2] = {&r1, &r2};
  const cv::Mat* ps[2] = {&p1, &p2};
  for (int i = 0; i < 2; ++i) {
    CameraRectification& c = out.cameras_[i];
    c.K = raws[i]->K;
    c.D = raws[i]->D;
    c.width = raws[i]->width;
    c.height = raws[i]->height;
    for (int r = 0; r < 3; ++r) {
      for (int col = 0; col < 3; ++col) c.R(r, col) = rs[i]->at<double>(r, col);
      for (int col = 0; col < 4; ++col) c.P(r, col) = ps[i]->at<double>(r, col);
    }
  }
  out.Build(where, RemapMode::kAuto);
  return out;
}

StereoRectifier StereoRectifier::FromCameraInfo(const CameraRectification& left,
                                                const CameraRectification& right,
                                                const std::string& where, RemapMode mode) {
  if (left.width != right.width || left.height != right.height) {
    throw Error(ErrorCode::kInput, where + ": the right camera is " +
                                       Size(right.width, right.height) + ", the left one " +
                                       Size(left.width, left.height) +
                                       ": both cameras must have the same size");
  }
  const cv::Matx34d& a = left.P;
  const cv::Matx34d& b = right.P;
  if (!Close(a(0, 0), b(0, 0)) || !Close(a(1, 1), b(1, 1)) || !Close(a(0, 2), b(0, 2)) ||
      !Close(a(1, 2), b(1, 2)) || a(0, 3) != 0.0 || a(1, 3) != 0.0 || a(0, 1) != 0.0 ||
      b(0, 1) != 0.0) {
    throw Error(ErrorCode::kInput,
                where +
                    ": the two projection matrices P do not describe one rectified pair: "
                    "expected the same fx, fy, cx, cy (no skew), Tx = Ty = 0 on the left one, "
                    "got left fx fy cx cy = " +
                    Digits9(a(0, 0)) + " " + Digits9(a(1, 1)) + " " + Digits9(a(0, 2)) + " " +
                    Digits9(a(1, 2)) + " (skew " + Digits9(a(0, 1)) + ", Tx " + Digits9(a(0, 3)) +
                    ", Ty " + Digits9(a(1, 3)) + "), right " + Digits9(b(0, 0)) + " " +
                    Digits9(b(1, 1)) + " " + Digits9(b(0, 2)) + " " + Digits9(b(1, 2)) + " (skew " +
                    Digits9(b(0, 1)) + ")");
  }
  const double baseline = -b(0, 3) / b(0, 0);
  if (!(baseline > 0) || !std::isfinite(baseline)) {
    throw Error(ErrorCode::kInput, where + ": baseline from the right P (-P[3]/P[0]) is " +
                                       Digits9(baseline) +
                                       " m, expected > 0 (are left and right swapped?)");
  }
  StereoRectifier out;
  out.cameras_[0] = left;
  out.cameras_[1] = right;
  // The raw model the rotations and the baseline imply: x_rect = R x_raw per camera and
  // x_right_rect = x_left_rect - (B, 0, 0), so x_right = Rr^T (Rl x_left - (B, 0, 0)).
  RawStereo& raw = out.raw_;
  const CameraRectification* cams[2] = {&left, &right};
  RawCamera* raws[2] = {&raw.left, &raw.right};
  for (int i = 0; i < 2; ++i) {
    raws[i]->K = cams[i]->K;
    raws[i]->D = cams[i]->D;
    raws[i]->width = cams[i]->width;
    raws[i]->height = cams[i]->height;
  }
  raw.R = right.R.t() * left.R;
  raw.T = -(right.R.t() * cv::Vec3d(baseline, 0, 0));
  out.Build(where, mode);
  return out;
}

void StereoRectifier::Build(const std::string& where, RemapMode mode) {
  const cv::Matx34d& p1 = cameras_[0].P;
  const cv::Matx34d& p2 = cameras_[1].P;
  PinholeStereo& rect = rectified_;
  rect.fx = p1(0, 0);
  rect.fy = p1(1, 1);
  rect.cx = p1(0, 2);
  rect.cy = p1(1, 2);
  rect.baseline_m = -p2(0, 3) / p2(0, 0);
  rect.width = cameras_[0].width;
  rect.height = cameras_[0].height;
  if (!(rect.fx > 0) || !(rect.fy > 0) || !(rect.baseline_m > 0) ||
      !(std::abs(p2(1, 3)) <= 1e-6 * std::abs(p2(0, 3)))) {
    throw Error(ErrorCode::kInput,
                where + ": the rectified pair has fx = " + std::to_string(rect.fx) + ", fy = " +
                    std::to_string(rect.fy) + ", baseline = " + std::to_string(rect.baseline_m) +
                    " m; expected fx, fy > 0 and the right camera to the right of the left one "
                    "(horizontal stereo: the left-to-right translation T has x < 0 and no "
                    "vertical offset after rectification)");
  }
  const cv::Size size(rect.width, rect.height);
  for (int i = 0; i < 2; ++i) {
    const CameraRectification& c = cameras_[i];
    remap_[i] = mode == RemapMode::kAlways || (mode == RemapMode::kAuto && !IsIdentity(c));
    if (!remap_[i]) continue;
    // Checked here, not where the images are taken as they are (RemapMode::kNever): there D is
    // not used.
    const std::string bad = BadDistortion(c);
    if (!bad.empty()) {
      throw Error(ErrorCode::kInput,
                  where + ": the " + (i == 0 ? "left" : "right") + " camera has " + bad);
    }
    try {
      if (c.model == DistortionModel::kEquidistant) {
        // cv::fisheye takes the new camera matrix as 3x3 (P's left block; Tx only shifts the
        // rectified model, not the remap).
        const cv::Matx33d new_k = c.P.get_minor<3, 3>(0, 0);
        cv::fisheye::initUndistortRectifyMap(cv::Mat(c.K), c.D, cv::Mat(c.R), cv::Mat(new_k), size,
                                             CV_16SC2, map1_[i], map2_[i]);
      } else {
        cv::initUndistortRectifyMap(cv::Mat(c.K), c.D, cv::Mat(c.R), cv::Mat(c.P), size, CV_16SC2,
                                    map1_[i], map2_[i]);
      }
    } catch (const cv::Exception& e) {
      throw Error(ErrorCode::kInput, where + ": cannot build the rectification maps: " + e.what());
    }
  }
}

bool StereoRectifier::Rectify(int camera, const cv::Mat& raw, cv::Mat* out,
                              std::string* reason) const {
  const CameraRectification& c = cameras_[camera];
  if (raw.cols != c.width || raw.rows != c.height) {
    *reason = Size(raw.cols, raw.rows) + ", expected " + Size(c.width, c.height);
    return false;
  }
  if (!remap_[camera]) {
    *out = raw;
    return true;
  }
  // A fresh buffer every frame: remapping into the caller's previous image would change a frame
  // the pipeline may still hold (a tracker's previous image).
  cv::Mat rectified;
  cv::remap(raw, rectified, map1_[camera], map2_[camera], cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  *out = rectified;
  return true;
}

}  // namespace datasets
}  // namespace stereobench
