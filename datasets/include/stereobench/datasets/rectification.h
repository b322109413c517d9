// Stereo rectification shared by the sources that read unrectified cameras (euroc, live, and any
// source whose calibration comes as ROS sensor_msgs/CameraInfo).
//
// A pair is rectified in one of two ways, and both end in the same per-camera description
// (CameraInfo's fields):
//
//   K  3x3 intrinsics of the raw (distorted) image,
//   D  distortion: radial-tangential ("plumb_bob", "rational_polynomial") k1 k2 p1 p2 [k3 ...],
//      or equidistant (fisheye, "equidistant") k1 k2 k3 k4,
//   R  rotation from the raw camera frame into the rectified one,
//   P  3x4 projection of the rectified camera: [fx 0 cx Tx; 0 fy cy 0; 0 0 1 0], Tx = -fx * B for
//      the right camera (B the baseline in m), 0 for the left one.
//
// - FromRaw: an unrectified model (K, D per camera, R and T between them, as calib.yaml's `raw` or
//   EuRoC's sensor.yaml give it) rectified with cv::stereoRectify (alpha 0: only valid pixels,
//   CALIB_ZERO_DISPARITY, the output size is the input size). This is what the euroc and live
//   sources have always done; the numbers are bit-identical to that.
// - FromCameraInfo: R and P given per camera (a calibrated ROS driver publishes them), so nothing
//   is estimated: the rectified model is read off P (the rosbag source; rosbag_rectify.h turns a
//   sensor_msgs/CameraInfo into a CameraRectification).
//
// Either way the remap tables (cv::initUndistortRectifyMap, or cv::fisheye::initUndistortRectifyMap
// for equidistant cameras; CV_16SC2, bilinear, constant border) are built once, and Rectify costs
// one cv::remap per image. When an image needs no remapping (radial-tangential D zero, R identity,
// K the left 3x3 of P), Rectify hands the image through unchanged; RemapMode can force either way.
//
// Errors are Error(kInput) whose message starts with the `where` given (the calibration file(s)),
// says what is wrong and what was expected; OpenCV's assertions are turned into such errors too.
#ifndef STEREOBENCH_DATASETS_RECTIFICATION_H_
#define STEREOBENCH_DATASETS_RECTIFICATION_H_

#include "stereobench/types.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace stereobench {
namespace datasets {

enum class DistortionModel {
  kRadialTangential,  // OpenCV's model: 0, 4, 5, 8, 12 or 14 coefficients
  kEquidistant,       // cv::fisheye: 4 coefficients; never the identity, even with D zero
};

// Which images FromCameraInfo remaps (FromRaw always behaves as kAuto).
enum class RemapMode {
  kAuto,    // a camera whose images change under K, D, R, P (see the top of this file)
  kAlways,  // both cameras, whatever K, D, R, P
  kNever,   // neither: the images are rectified already (ROS image_rect topics); P is used as is
};

// One camera as sensor_msgs/CameraInfo describes it (see the top of this file).
struct CameraRectification {
  cv::Matx33d K = cv::Matx33d::eye();
  DistortionModel model = DistortionModel::kRadialTangential;
  std::vector<double> D;  // see DistortionModel; empty = no distortion
  cv::Matx33d R = cv::Matx33d::eye();
  cv::Matx34d P = cv::Matx34d::eye();
  int width = 0;   // px, of the raw image (and of the rectified one)
  int height = 0;  // px
};

class StereoRectifier {
 public:
  // An unrectified model rectified with cv::stereoRectify (alpha 0, CALIB_ZERO_DISPARITY). Both
  // cameras must have the same size. Throws Error(kInput) "where: ..." when the pair cannot be
  // rectified or the result is not a horizontal pair with the right camera on the right
  // (fx, fy > 0, baseline > 0, no vertical offset).
  static StereoRectifier FromRaw(const RawStereo& raw, const std::string& where);

  // Rectification given per camera (CameraInfo's K, D, R, P). The two P must share fx, fy, cx, cy
  // (to 1e-6 relative), the left one have Tx = 0 and neither a Ty; baseline_m = -Tx / fx of the
  // right one, > 0. A remapped camera's D must have a count its model takes. `mode` picks the
  // images remapped (no maps are built with kNever). Throws Error(kInput) "where: ..." otherwise.
  static StereoRectifier FromCameraInfo(const CameraRectification& left,
                                        const CameraRectification& right, const std::string& where,
                                        RemapMode mode = RemapMode::kAuto);

  // The rectified pinhole model of the images Rectify returns.
  const PinholeStereo& rectified() const { return rectified_; }
  // `camera` 0 (left) or 1 (right): its K, D, R, P (FromRaw: R1/P1, R2/P2 of cv::stereoRectify).
  const CameraRectification& camera(int camera) const { return cameras_[camera]; }
  // R of the left camera: maps points of the raw left camera frame into the rectified left
  // camera's (the rotation a source applies to the mounting of the rectified camera).
  const cv::Matx33d& rect_from_raw_left() const { return cameras_[0].R; }
  // Its inverse (R_left^T): the rectified left camera in the raw left camera's frame; turns a
  // mounting given for the raw camera (a ROS tf) into the rectified camera's.
  cv::Matx33d raw_from_rect_left() const { return cameras_[0].R.t(); }
  // The unrectified model: FromRaw's input as it was given; FromCameraInfo's K, D per camera with
  // the R, T between the raw cameras that R_left, R_right and the baseline imply (R = R_right^T
  // R_left, T = -R_right^T (B, 0, 0)). RawCamera has no distortion model: an equidistant camera's
  // D is stored as it is (check camera(i).model before undistorting with it).
  const RawStereo& raw() const { return raw_; }
  // True when at least one camera's images are remapped (false: Rectify hands images through).
  bool remaps() const { return remap_[0] || remap_[1]; }

  // The rectified image of `camera` into `*out`, always a fresh buffer when remapping (the caller
  // may still hold the previous frame's image), else `raw` itself. `raw` must be 8-bit and of the
  // camera's raw size; otherwise returns false with `*reason` ("WxH, expected WxH") and leaves
  // `*out` alone.
  bool Rectify(int camera, const cv::Mat& raw, cv::Mat* out, std::string* reason) const;

 private:
  StereoRectifier() = default;
  // Checks the rectified model read off the two P and builds the maps of the cameras `mode`
  // remaps.
  void Build(const std::string& where, RemapMode mode);

  CameraRectification cameras_[2];
  RawStereo raw_;
  PinholeStereo rectified_;
  bool remap_[2] = {false, false};
  cv::Mat map1_[2], map2_[2];
};

}  // namespace datasets
}  // namespace stereobench

#endif  // STEREOBENCH_DATASETS_RECTIFICATION_H_
