// StereoRectifier: the numbers of cv::stereoRectify as the euroc and live sources used them, the
// CameraInfo path (R, P given) agreeing with it, the pass-through of rectified cameras, and the
// errors of pairs that are not a horizontal stereo rig; the equidistant (fisheye) cameras and the
// remap modes of the CameraInfo path, and the rosbag source's sensor_msgs/CameraInfo conversion.
#include "stereobench/datasets/rectification.h"

#include "stereobench/datasets/rosbag_rectify.h"
#include "stereobench/error.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <functional>
#include <string>

namespace stereobench {
namespace datasets {
namespace {

// A small distorted pair, slightly rotated against each other: what EuRoC's sensor.yaml gives.
RawStereo Distorted() {
  RawStereo raw;
  raw.left.K = cv::Matx33d(60, 0, 31.5, 0, 61, 23.5, 0, 0, 1);
  raw.left.D = {-0.28, 0.07, 0.0002, 0.00002};
  raw.left.width = 64;
  raw.left.height = 48;
  raw.right = raw.left;
  raw.right.K = cv::Matx33d(59, 0, 32.5, 0, 60, 24.5, 0, 0, 1);
  raw.right.D = {-0.27, 0.06, 0.0001, -0.00003};
  cv::Mat r;
  cv::Rodrigues(cv::Vec3d(0.01, -0.02, 0.005), r);
  raw.R = cv::Matx33d(r);
  raw.T = cv::Vec3d(-0.11, 0.001, 0.0005);
  return raw;
}

cv::Mat Pattern(int width, int height, int seed) {
  cv::Mat m(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x)
      m.at<uint8_t>(y, x) = uint8_t((x * 7 + y * 13 + seed * 31) % 251);
  }
  return m;
}

std::string Message(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInput);
    return e.what();
  }
  return "(no error)";
}

TEST(StereoRectifier, FromRawIsStereoRectifyAndItsMaps) {
  const RawStereo raw = Distorted();
  const StereoRectifier rect = StereoRectifier::FromRaw(raw, "calib.yaml");
  // What the euroc and live sources computed before they shared this class.
  const cv::Size size(64, 48);
  cv::Mat r1, r2, p1, p2, q;
  cv::stereoRectify(cv::Mat(raw.left.K), raw.left.D, cv::Mat(raw.right.K), raw.right.D, size,
                    cv::Mat(raw.R), cv::Mat(raw.T), r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY,
                    0.0, size);
  EXPECT_EQ(rect.rectified().fx, p1.at<double>(0, 0));
  EXPECT_EQ(rect.rectified().fy, p1.at<double>(1, 1));
  EXPECT_EQ(rect.rectified().cx, p1.at<double>(0, 2));
  EXPECT_EQ(rect.rectified().cy, p1.at<double>(1, 2));
  EXPECT_EQ(rect.rectified().baseline_m, -p2.at<double>(0, 3) / p2.at<double>(0, 0));
  EXPECT_NEAR(rect.rectified().baseline_m, 0.11, 0.001);
  EXPECT_EQ(rect.rectified().width, 64);
  EXPECT_EQ(rect.rectified().height, 48);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(rect.rect_from_raw_left()(r, c), r1.at<double>(r, c));
  }
  EXPECT_TRUE(rect.remaps());
  cv::Mat map1[2], map2[2];
  cv::initUndistortRectifyMap(cv::Mat(raw.left.K), raw.left.D, r1, p1, size, CV_16SC2, map1[0],
                              map2[0]);
  cv::initUndistortRectifyMap(cv::Mat(raw.right.K), raw.right.D, r2, p2, size, CV_16SC2, map1[1],
                              map2[1]);
  for (int camera = 0; camera < 2; ++camera) {
    const cv::Mat image = Pattern(64, 48, camera);
    cv::Mat expected, got;
    cv::remap(image, expected, map1[camera], map2[camera], cv::INTER_LINEAR);
    std::string reason;
    ASSERT_TRUE(rect.Rectify(camera, image, &got, &reason)) << reason;
    EXPECT_EQ(cv::norm(expected, got, cv::NORM_INF), 0.0) << camera;
  }
}

TEST(StereoRectifier, CameraInfoOfTheSamePairGivesTheSameImages) {
  const StereoRectifier from_raw = StereoRectifier::FromRaw(Distorted(), "calib.yaml");
  const StereoRectifier from_info =
      StereoRectifier::FromCameraInfo(from_raw.camera(0), from_raw.camera(1), "camera_info");
  EXPECT_EQ(from_info.rectified().fx, from_raw.rectified().fx);
  EXPECT_EQ(from_info.rectified().baseline_m, from_raw.rectified().baseline_m);
  for (int camera = 0; camera < 2; ++camera) {
    const cv::Mat image = Pattern(64, 48, camera + 5);
    cv::Mat a, b;
    std::string reason;
    ASSERT_TRUE(from_raw.Rectify(camera, image, &a, &reason));
    ASSERT_TRUE(from_info.Rectify(camera, image, &b, &reason));
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  }
}

TEST(StereoRectifier, RectifiedCamerasPassThroughUnchanged) {
  CameraRectification left, right;
  left.K = cv::Matx33d(500, 0, 320, 0, 500, 240, 0, 0, 1);
  left.P = cv::Matx34d(500, 0, 320, 0, 0, 500, 240, 0, 0, 0, 1, 0);
  left.width = 640;
  left.height = 480;
  right = left;
  right.P(0, 3) = -500 * 0.12;  // Tx = -fx * baseline
  const StereoRectifier rect = StereoRectifier::FromCameraInfo(left, right, "camera_info");
  EXPECT_FALSE(rect.remaps());
  EXPECT_DOUBLE_EQ(rect.rectified().baseline_m, 0.12);
  const cv::Mat image = Pattern(640, 480, 1);
  cv::Mat out;
  std::string reason;
  ASSERT_TRUE(rect.Rectify(1, image, &out, &reason));
  EXPECT_EQ(out.data, image.data);  // no copy
}

TEST(StereoRectifier, EveryFrameGetsAFreshBuffer) {
  const StereoRectifier rect = StereoRectifier::FromRaw(Distorted(), "calib.yaml");
  cv::Mat out;
  std::string reason;
  ASSERT_TRUE(rect.Rectify(0, Pattern(64, 48, 1), &out, &reason));
  const cv::Mat previous = out;  // a pipeline still holding the previous frame
  const cv::Mat kept = previous.clone();
  ASSERT_TRUE(rect.Rectify(0, Pattern(64, 48, 2), &out, &reason));
  EXPECT_NE(out.data, previous.data);
  EXPECT_EQ(cv::norm(previous, kept, cv::NORM_INF), 0.0);
}

TEST(StereoRectifier, WrongImageSizeIsAReason) {
  const StereoRectifier rect = StereoRectifier::FromRaw(Distorted(), "calib.yaml");
  cv::Mat out;
  std::string reason;
  EXPECT_FALSE(rect.Rectify(1, Pattern(32, 48, 1), &out, &reason));
  EXPECT_EQ(reason, "32x48, expected 64x48");
  EXPECT_TRUE(out.empty());
}

TEST(StereoRectifier, RefusesPairsThatAreNotAHorizontalRig) {
  RawStereo swapped = Distorted();
  swapped.T = -swapped.T;  // right camera on the left
  EXPECT_NE(Message([&] {
              StereoRectifier::FromRaw(swapped, "a.yaml, b.yaml");
            }).find("a.yaml, b.yaml: the rectified pair has fx = "),
            std::string::npos);

  RawStereo sizes = Distorted();
  sizes.right.width = 80;
  EXPECT_EQ(Message([&] { StereoRectifier::FromRaw(sizes, "calib.yaml: raw"); }),
            "calib.yaml: raw: the right camera is 80x48, the left one 64x48: both cameras must "
            "have the same size");

  RawStereo bad = Distorted();
  bad.left.D = {1, 2, 3};  // OpenCV asserts on a distortion vector of 3
  EXPECT_NE(Message([&] {
              StereoRectifier::FromRaw(bad, "x.yaml");
            }).find("x.yaml: these calibrations cannot be rectified: "),
            std::string::npos);

  const StereoRectifier ok = StereoRectifier::FromRaw(Distorted(), "calib.yaml");
  CameraRectification right = ok.camera(1);
  right.P(0, 0) *= 1.01;  // not the left camera's focal length
  EXPECT_NE(Message([&] {
              StereoRectifier::FromCameraInfo(ok.camera(0), right, "info");
            }).find("info: the two projection matrices P do not describe one rectified pair"),
            std::string::npos);
}

TEST(StereoRectifier, CameraInfoGivesBackTheRawModel) {
  const RawStereo raw = Distorted();
  const StereoRectifier from_raw = StereoRectifier::FromRaw(raw, "calib.yaml");
  const StereoRectifier from_info =
      StereoRectifier::FromCameraInfo(from_raw.camera(0), from_raw.camera(1), "camera_info");
  // R = R2^T R1 and T = -R2^T (B, 0, 0) undo what cv::stereoRectify did.
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(from_info.raw().R(r, c), raw.R(r, c), 1e-12);
    EXPECT_NEAR(from_info.raw().T[r], raw.T[r], 1e-12);
  }
  EXPECT_EQ(from_info.raw().left.D, raw.left.D);
  EXPECT_EQ(from_info.raw().right.K, raw.right.K);
  const cv::Matx33d i = from_info.raw_from_rect_left() * from_info.rect_from_raw_left();
  EXPECT_LT(cv::norm(i - cv::Matx33d::eye(), cv::NORM_INF), 1e-12);
  // FromRaw keeps its input as it is.
  EXPECT_EQ(from_raw.raw().R, raw.R);
  EXPECT_EQ(from_raw.raw().T, raw.T);
}

// A fisheye pair: rectified with cv::fisheye's maps, even with D zero (the equidistant projection
// is not the pinhole one).
TEST(StereoRectifier, EquidistantCamerasUseTheFisheyeMaps) {
  CameraRectification left, right;
  left.K = cv::Matx33d(30, 0, 32, 0, 30, 24, 0, 0, 1);
  left.model = DistortionModel::kEquidistant;
  left.D = {0.05, -0.01, 0.002, 0};
  left.P = cv::Matx34d(25, 0, 32, 0, 0, 25, 24, 0, 0, 0, 1, 0);
  left.width = 64;
  left.height = 48;
  right = left;
  right.D = {0, 0, 0, 0};
  right.P(0, 3) = -25 * 0.2;
  const StereoRectifier rect = StereoRectifier::FromCameraInfo(left, right, "fisheye");
  EXPECT_TRUE(rect.remaps());
  EXPECT_DOUBLE_EQ(rect.rectified().baseline_m, 0.2);
  for (int camera = 0; camera < 2; ++camera) {
    const CameraRectification& c = camera == 0 ? left : right;
    cv::Mat map1, map2, expected, got, pinhole1, pinhole2, pinhole;
    cv::fisheye::initUndistortRectifyMap(cv::Mat(c.K), c.D, cv::Mat(c.R),
                                         cv::Mat(cv::Matx33d(25, 0, 32, 0, 25, 24, 0, 0, 1)),
                                         cv::Size(64, 48), CV_16SC2, map1, map2);
    const cv::Mat image = Pattern(64, 48, camera + 3);
    cv::remap(image, expected, map1, map2, cv::INTER_LINEAR);
    std::string reason;
    ASSERT_TRUE(rect.Rectify(camera, image, &got, &reason)) << reason;
    EXPECT_EQ(cv::norm(expected, got, cv::NORM_INF), 0.0) << camera;
    // Not what the radial-tangential model makes of the same numbers.
    cv::initUndistortRectifyMap(cv::Mat(c.K), c.D, cv::Mat(c.R), cv::Mat(c.P), cv::Size(64, 48),
                                CV_16SC2, pinhole1, pinhole2);
    cv::remap(image, pinhole, pinhole1, pinhole2, cv::INTER_LINEAR);
    EXPECT_GT(cv::norm(pinhole, got, cv::NORM_L1), 64.0 * 48) << camera;
  }

  CameraRectification five = left;
  five.D = {0.05, -0.01, 0.002, 0, 0};
  EXPECT_EQ(Message([&] { StereoRectifier::FromCameraInfo(five, right, "info"); }),
            "info: the left camera has equidistant distortion with 5 coefficients, expected 4");
  // Images taken as they are: D is not used, so not checked.
  const StereoRectifier as_is =
      StereoRectifier::FromCameraInfo(five, right, "info", RemapMode::kNever);
  EXPECT_FALSE(as_is.remaps());
}

TEST(StereoRectifier, RemapModes) {
  CameraRectification left;
  left.K = cv::Matx33d(50, 0, 32, 0, 50, 24, 0, 0, 1);
  left.P = cv::Matx34d(50, 0, 32, 0, 0, 50, 24, 0, 0, 0, 1, 0);
  left.width = 64;
  left.height = 48;
  CameraRectification right = left;
  right.P(0, 3) = -5;
  right.D = {-0.3, 0.1, 0, 0, 0};
  const cv::Mat image = Pattern(64, 48, 4);
  cv::Mat out;
  std::string reason;

  // auto: only the distorted camera is remapped.
  const StereoRectifier automatic = StereoRectifier::FromCameraInfo(left, right, "info");
  EXPECT_TRUE(automatic.remaps());
  ASSERT_TRUE(automatic.Rectify(0, image, &out, &reason));
  EXPECT_EQ(out.data, image.data);
  ASSERT_TRUE(automatic.Rectify(1, image, &out, &reason));
  EXPECT_NE(out.data, image.data);
  // A barrel-distorted image's centre stays, its border moves.
  EXPECT_EQ(out.at<uint8_t>(24, 32), image.at<uint8_t>(24, 32));
  EXPECT_GT(cv::norm(out, image, cv::NORM_L1), 64.0 * 48);

  // always: the undistorted camera too (its maps are the identity).
  const StereoRectifier always =
      StereoRectifier::FromCameraInfo(left, right, "info", RemapMode::kAlways);
  ASSERT_TRUE(always.Rectify(0, image, &out, &reason));
  EXPECT_NE(out.data, image.data);
  EXPECT_EQ(cv::norm(out, image, cv::NORM_INF), 0.0);

  // never: neither, whatever D says.
  const StereoRectifier never =
      StereoRectifier::FromCameraInfo(left, right, "info", RemapMode::kNever);
  EXPECT_FALSE(never.remaps());
  ASSERT_TRUE(never.Rectify(1, image, &out, &reason));
  EXPECT_EQ(out.data, image.data);
  EXPECT_DOUBLE_EQ(never.rectified().baseline_m, 0.1);

  CameraRectification three = right;
  three.D = {-0.3, 0.1, 0};
  EXPECT_EQ(Message([&] { StereoRectifier::FromCameraInfo(left, three, "info"); }),
            "info: the right camera has 3 distortion coefficients, expected 0, 4, 5, 8, 12 or 14 "
            "(radial-tangential: plumb_bob, rational_polynomial)");
}

TEST(StereoRectifier, SwappedCameraInfoRefused) {
  CameraRectification left;
  left.K = cv::Matx33d(50, 0, 32, 0, 50, 24, 0, 0, 1);
  left.P = cv::Matx34d(50, 0, 32, 0, 0, 50, 24, 0, 0, 0, 1, 0);
  left.width = 64;
  left.height = 48;
  CameraRectification right = left;
  right.P(0, 3) = 5;  // the right camera on the left
  EXPECT_EQ(Message([&] { StereoRectifier::FromCameraInfo(left, right, "info"); }),
            "info: baseline from the right P (-P[3]/P[0]) is -0.1 m, expected > 0 (are left and "
            "right swapped?)");
}

// --------------------------------------------------------------------------------------------
// sensor_msgs/CameraInfo (the rosbag source) into the rectifier.

RosCameraInfo Info(double tx, std::vector<double> d = {}) {
  RosCameraInfo c;
  c.width = 64;
  c.height = 48;
  c.K = {50, 0, 32, 0, 50, 24, 0, 0, 1};
  c.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  c.P = {50, 0, 32, tx, 0, 50, 24, 0, 0, 0, 1, 0};
  c.D = d;
  return c;
}

TEST(RosbagRectify, RectifiedPairUsesP) {
  const StereoRectifier s = StereoFromCameraInfo(Info(0), Info(-5), RemapMode::kAuto, "test");
  EXPECT_FALSE(s.remaps());
  EXPECT_DOUBLE_EQ(s.rectified().baseline_m, 0.1);
  EXPECT_EQ(s.rectified().width, 64);
}

TEST(RosbagRectify, DistortionIsRemovedWithKDRP) {
  const StereoRectifier s = StereoFromCameraInfo(
      Info(0, {-0.3, 0.1, 0, 0, 0}), Info(-5, {-0.3, 0.1, 0, 0, 0}), RemapMode::kAuto, "t");
  ASSERT_TRUE(s.remaps());
  EXPECT_NEAR(s.raw().T[0], -0.1, 1e-12);
  // A barrel-distorted image's centre stays, its corner pulls in: the remap is not the identity.
  cv::Mat img(48, 64, CV_8UC1);
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) img.at<uint8_t>(y, x) = static_cast<uint8_t>(x * 4);
  }
  cv::Mat out;
  std::string reason;
  ASSERT_TRUE(s.Rectify(0, img, &out, &reason));
  EXPECT_EQ(out.at<uint8_t>(24, 32), img.at<uint8_t>(24, 32));
  EXPECT_NE(out.at<uint8_t>(24, 2), img.at<uint8_t>(24, 2));
}

TEST(RosbagRectify, EquidistantModelAndUnsetR) {
  RosCameraInfo fisheye = Info(0, {0.05, -0.01, 0.002, 0});
  fisheye.distortion_model = "equidistant";
  fisheye.R = {};  // unset: no rotation
  const CameraRectification c = CameraRectificationFromInfo(fisheye, "left", "t");
  EXPECT_EQ(c.model, DistortionModel::kEquidistant);
  EXPECT_EQ(c.R, cv::Matx33d::eye());
  EXPECT_EQ(CameraRectificationFromInfo(Info(0), "left", "t").model,
            DistortionModel::kRadialTangential);
  RosCameraInfo right = fisheye;
  right.P[3] = -5;
  const StereoRectifier s = StereoFromCameraInfo(fisheye, right, RemapMode::kAuto, "t");
  EXPECT_TRUE(s.remaps());
  EXPECT_EQ(s.camera(1).model, DistortionModel::kEquidistant);
}

TEST(RosbagRectify, InconsistentPairsRefused) {
  EXPECT_NE(Message([] {
              StereoFromCameraInfo(Info(-5), Info(0), RemapMode::kAuto, "t");
            }).find("t: the two projection matrices P do not describe one rectified pair"),
            std::string::npos);
  RosCameraInfo other = Info(-5);
  other.P[0] = 60;
  EXPECT_NE(Message([&] {
              StereoFromCameraInfo(Info(0), other, RemapMode::kAuto, "t");
            }).find("got left fx fy cx cy = 50 50 32 24"),
            std::string::npos);
  RosCameraInfo none = Info(0);
  none.P = {};
  EXPECT_NE(Message([&] {
              StereoFromCameraInfo(none, Info(-5), RemapMode::kAuto, "t");
            }).find("t: the left camera_info has no projection matrix P"),
            std::string::npos);
  EXPECT_THROW(ParseRectifyMode("maybe"), Error);
  EXPECT_EQ(ParseRectifyMode("YES"), RemapMode::kAlways);
  EXPECT_EQ(ParseRectifyMode("no"), RemapMode::kNever);
}

}  // namespace
}  // namespace datasets
}  // namespace stereobench
