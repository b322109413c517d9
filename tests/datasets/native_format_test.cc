// The native format: writer/reader round trip, every bad-input case with its file:line, the skip
// mode, and the crash-safety of the writer.
#include "stereobench/datasets/native_format.h"

#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace stereobench {
namespace {

namespace fs = std::filesystem;
using datasets::NativeReader;
using datasets::NativeReadOptions;
using datasets::NativeWriter;
using datasets::OnError;
using testing_util::ReadAll;
using testing_util::TempDir;
using testing_util::WriteAll;

constexpr int kW = 32, kH = 24;
constexpr int64_t kFrameStepNs = 100000000;  // 10 Hz

StereoCalibration TestCalibration() {
  StereoCalibration c;
  c.rectified.fx = 40.5;
  c.rectified.fy = 41.25;
  c.rectified.cx = 15.5;
  c.rectified.cy = 11.5;
  c.rectified.baseline_m = 0.25;
  c.rectified.width = kW;
  c.rectified.height = kH;
  c.robot_from_cam = StereoCalibration::ForwardLookingRobotFromCam(0.7);
  return c;
}

cv::Mat TestImage(int value) { return cv::Mat(kH, kW, CV_8UC1, cv::Scalar(value)); }

// Four frames at 0, 0.1, 0.2, 0.3 s; encoder samples every 20 ms with left = 2k, right = 3k ticks;
// ground truth at each frame (x = frame index metres). frames.csv lines 2..5 are frames 0..3.
void WriteSequence(const std::string& dir, bool close = true) {
  RobotModel robot{0.05, 0.3, 1000};
  datasets::NativeMetadata meta;
  meta.fields = {{"generator", "test"}, {"odometry_simulated", "true"}, {"odometry_note", "n"}};
  meta.parameters = {{"alpha", "1.5"}};
  NativeWriter writer(dir, TestCalibration(), robot, meta);
  int64_t sample_t = 0;
  for (int f = 0; f < 4; ++f) {
    const int64_t t = f * kFrameStepNs;
    for (; sample_t <= t; sample_t += 20000000) {
      const int64_t k = sample_t / 20000000;
      writer.AppendOdometry({sample_t, 2 * k, 3 * k});
    }
    TimedPose p;
    p.t_ns = t;
    p.pose.translation() = Eigen::Vector3d(f, 0, 0);
    writer.AppendGroundTruth(p);
    writer.AppendFrame(t, TestImage(10 * f), TestImage(10 * f + 1));
  }
  if (close) writer.Close();
}

// The message of the Error(kInput) that opening `dir` throws; "" when it opens.
std::string OpenError(const std::string& dir, const NativeReadOptions& options = {}) {
  try {
    NativeReader reader(dir, options);
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInput) << e.what();
    return e.what();
  }
  return "";
}

void ReplaceInFile(const std::string& path, const std::string& from, const std::string& to) {
  std::string text = ReadAll(path);
  const size_t pos = text.find(from);
  ASSERT_NE(pos, std::string::npos) << from << " not in " << path;
  text.replace(pos, from.size(), to);
  WriteAll(path, text);
}

TEST(NativeFormat, RoundTrip) {
  TempDir tmp;
  WriteSequence(tmp.path());
  NativeReader reader(tmp.path());
  ASSERT_EQ(reader.frames().size(), 4u);
  EXPECT_TRUE(reader.skipped().empty());
  const PinholeStereo& r = reader.calibration().rectified;
  EXPECT_EQ(r.fx, 40.5);
  EXPECT_EQ(r.fy, 41.25);
  EXPECT_EQ(r.cx, 15.5);
  EXPECT_EQ(r.cy, 11.5);
  EXPECT_EQ(r.baseline_m, 0.25);
  EXPECT_EQ(r.width, kW);
  EXPECT_EQ(r.height, kH);
  EXPECT_TRUE(reader.calibration().robot_from_cam.isApprox(
      StereoCalibration::ForwardLookingRobotFromCam(0.7), 1e-12));
  ASSERT_TRUE(reader.robot().has_value());
  EXPECT_EQ(reader.robot()->wheel_radius_m, 0.05);
  EXPECT_EQ(reader.robot()->ticks_per_rev, 1000);
  EXPECT_EQ(reader.metadata().at("generator"), "test");
  EXPECT_EQ(reader.metadata().at("parameters.alpha"), "1.5");
  EXPECT_EQ(reader.frames()[2].t_ns, 2 * kFrameStepNs);
  EXPECT_EQ(reader.frames()[2].left, "left/000002.png");
  EXPECT_EQ(reader.odometry().size(), 16u);  // 0..300 ms every 20 ms
  cv::Mat left, right;
  reader.LoadImages(3, &left, &right);
  EXPECT_EQ(left.at<uchar>(5, 5), 30);
  EXPECT_EQ(right.at<uchar>(5, 5), 31);
  // Ground truth: exact at frame times, interpolated between them.
  EXPECT_NEAR(reader.GroundTruthAt(kFrameStepNs)->translation().x(), 1.0, 1e-12);
  EXPECT_NEAR(reader.GroundTruthAt(kFrameStepNs + kFrameStepNs / 4)->translation().x(), 1.25, 1e-9);
  EXPECT_FALSE(reader.GroundTruthAt(4 * kFrameStepNs).has_value());
}

TEST(NativeFormat, PlayerOdometryWindows) {
  TempDir tmp;
  WriteSequence(tmp.path());
  datasets::NativePlayer player(tmp.path(), {});
  EXPECT_TRUE(player.Info().odometry_simulated);
  EXPECT_EQ(player.Info().odometry_note, "n");
  EXPECT_EQ(player.Info().num_frames, 4);
  EXPECT_TRUE(player.Info().has_groundtruth);
  ASSERT_TRUE(player.Info().robot.has_value());
  SourceFrame frame;
  int64_t prev_t = -1;
  size_t total = 0;
  int n = 0;
  while (player.Next(&frame)) {
    EXPECT_EQ(frame.frame.index, n);
    EXPECT_EQ(frame.frame.t_ns, n * kFrameStepNs);
    // The first frame gets the sample at t = 0; each later one the five in (prev, t].
    EXPECT_EQ(frame.odometry.size(), n == 0 ? 1u : 5u);
    for (const WheelOdometrySample& s : frame.odometry) {
      EXPECT_GT(s.t_ns, prev_t);
      EXPECT_LE(s.t_ns, frame.frame.t_ns);
      EXPECT_EQ(s.right_ticks, 3 * (s.t_ns / 20000000));
    }
    ASSERT_TRUE(frame.world_from_robot_gt.has_value());
    EXPECT_NEAR(frame.world_from_robot_gt->translation().x(), n, 1e-12);
    total += frame.odometry.size();
    prev_t = frame.frame.t_ns;
    ++n;
  }
  EXPECT_EQ(n, 4);
  EXPECT_EQ(total, 16u);
}

TEST(NativeFormat, CalibrationYamlForms) {
  const std::string text =
      "fx: 500\nfy: 501\ncx: 320\ncy: 240\nbaseline_m: 0.1\nwidth: 640\nheight: 480\n"
      "robot_from_cam: [1, 0, 0, 0.1,  0, 1, 0, 0.2,  0, 0, 1, 0.3,  0, 0, 0, 1]\n"
      "raw:\n  left: {K: [500, 0, 320, 0, 500, 240, 0, 0, 1], D: [0.1, -0.2, 0, 0], "
      "width: 640, height: 480}\n"
      "  right: {K: [502, 0, 321, 0, 502, 241, 0, 0, 1], D: [0.1, -0.2, 0, 0], width: 640, "
      "height: 480}\n"
      "  R: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n  T: [-0.1, 0, 0]\n";
  const StereoCalibration c = datasets::ParseCalibrationYaml(text, "calib.yaml");
  EXPECT_EQ(c.robot_from_cam.translation(), Eigen::Vector3d(0.1, 0.2, 0.3));
  ASSERT_TRUE(c.raw.has_value());
  EXPECT_EQ(c.raw->right.K(0, 0), 502);
  EXPECT_EQ(c.raw->left.D.size(), 4u);
  EXPECT_EQ(c.raw->T[0], -0.1);
  // Written and parsed again, the values survive exactly.
  const StereoCalibration again =
      datasets::ParseCalibrationYaml(datasets::CalibrationToYaml(c), "x.yaml");
  EXPECT_EQ(again.rectified.fy, 501);
  ASSERT_TRUE(again.raw.has_value());
  EXPECT_EQ(again.raw->right.K(1, 2), 241);
  EXPECT_TRUE(again.robot_from_cam.isApprox(c.robot_from_cam, 1e-12));
}

TEST(NativeFormat, RejectsMissingImage) {
  TempDir tmp;
  WriteSequence(tmp.path());
  fs::remove(tmp / "right/000001.png");
  const std::string e = OpenError(tmp.path());
  EXPECT_NE(e.find("frames.csv:3"), std::string::npos) << e;
  EXPECT_NE(e.find("right image 'right/000001.png' is missing"), std::string::npos) << e;
}

TEST(NativeFormat, RejectsUnreadableImage) {
  TempDir tmp;
  WriteSequence(tmp.path());
  WriteAll(tmp / "left/000002.png", "this is not a png");
  const std::string e = OpenError(tmp.path());
  EXPECT_NE(e.find("frames.csv:4"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot read image"), std::string::npos) << e;
}

TEST(NativeFormat, RejectsTruncatedPngWhenDecoding) {
  TempDir tmp;
  WriteSequence(tmp.path());
  const std::string png = ReadAll(tmp / "left/000001.png");
  WriteAll(tmp / "left/000001.png", png.substr(0, 40));  // header intact, data cut
  NativeReader reader(tmp.path());
  cv::Mat l, r;
  try {
    reader.LoadImages(1, &l, &r);
    FAIL() << "expected a decode error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frames.csv:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot decode"), std::string::npos) << e.what();
  }
  // The skip mode drops it and goes on with the next frame.
  NativeReadOptions skip;
  skip.on_error = OnError::kSkip;
  datasets::NativePlayer player(tmp.path(), skip);
  SourceFrame frame;
  std::vector<int64_t> times;
  size_t samples = 0;
  while (player.Next(&frame)) {
    times.push_back(frame.frame.t_ns);
    samples += frame.odometry.size();
  }
  EXPECT_EQ(times, (std::vector<int64_t>{0, 2 * kFrameStepNs, 3 * kFrameStepNs}));
  EXPECT_EQ(samples, 16u);  // the dropped frame's samples go to the next one
  ASSERT_EQ(player.Skipped().size(), 1u);
  EXPECT_NE(player.Skipped()[0].find("frames.csv:3"), std::string::npos);
}

TEST(NativeFormat, RejectsLeftRightSizeMismatch) {
  TempDir tmp;
  WriteSequence(tmp.path());
  cv::imwrite(tmp / "right/000003.png", cv::Mat(kH, kW + 2, CV_8UC1, cv::Scalar(0)));
  const std::string e = OpenError(tmp.path());
  EXPECT_NE(e.find("frames.csv:5"), std::string::npos) << e;
  EXPECT_NE(e.find("left image is 32x24 but right image is 34x24"), std::string::npos) << e;
}

TEST(NativeFormat, RejectsSizeDifferentFromCalibration) {
  TempDir tmp;
  WriteSequence(tmp.path());
  ReplaceInFile(tmp / "calib.yaml", "width: 32", "width: 64");
  const std::string e = OpenError(tmp.path());
  EXPECT_NE(e.find("frames.csv:2"), std::string::npos) << e;
  EXPECT_NE(e.find("calib.yaml says 64x24"), std::string::npos) << e;
}

TEST(NativeFormat, RejectsNonMonotonicAndDuplicateTimestamps) {
  {
    TempDir tmp;
    WriteSequence(tmp.path());
    ReplaceInFile(tmp / "frames.csv", "300000000,", "150000000,");
    const std::string e = OpenError(tmp.path());
    EXPECT_NE(e.find("frames.csv:5: t_ns 150000000 is before"), std::string::npos) << e;
  }
  {
    TempDir tmp;
    WriteSequence(tmp.path());
    ReplaceInFile(tmp / "frames.csv", "200000000,", "100000000,");
    const std::string e = OpenError(tmp.path());
    EXPECT_NE(e.find("frames.csv:4: t_ns 100000000 duplicates"), std::string::npos) << e;
  }
  {
    TempDir tmp;
    WriteSequence(tmp.path());
    ReplaceInFile(tmp / "odometry.csv", "\n60000000,", "\n40000000,");
    const std::string e = OpenError(tmp.path());
    EXPECT_NE(e.find("odometry.csv:5: t_ns 40000000 duplicates"), std::string::npos) << e;
  }
}

TEST(NativeFormat, RejectsWrongColumnCountAndNonNumbers) {
  {
    TempDir tmp;
    WriteSequence(tmp.path());
    ReplaceInFile(tmp / "frames.csv", "100000000,left/000001.png,right/000001.png",
                  "100000000,left/000001.png");
    const std::string e = OpenError(tmp.path());
    EXPECT_NE(e.find("frames.csv:3: expected 3 columns"), std::string::npos) << e;
  }
  {
    TempDir tmp;
    WriteSequence(tmp.path());
    ReplaceInFile(tmp / "frames.csv", "100000000,", "1e8x,");
    const std::string e = OpenError(tmp.path());
    EXPECT_NE(e.find("frames.csv:3"), std::string::npos) << e;
    EXPECT_NE(e.find("expected a"), std::string::npos) << e;
  }
  {
    TempDir tmp;
    WriteSequence(tmp.path());
    ReplaceInFile(tmp / "odometry.csv", "20000000,2,3", "20000000,two,3");
    const std::string e = OpenError(tmp.path());
    EXPECT_NE(e.find("odometry.csv:3"), std::string::npos) << e;
    EXPECT_NE(e.find("left_ticks"), std::string::npos) << e;
  }
  {
    TempDir tmp;
    WriteSequence(tmp.path());
    ReplaceInFile(tmp / "groundtruth.csv", "\n100000000,1.000000000,0.000000000,",
                  "\n100000000,1.000000000,");
    const std::string e = OpenError(tmp.path());
    EXPECT_NE(e.find("groundtruth.csv:3: expected 8 columns"), std::string::npos) << e;
  }
}

TEST(NativeFormat, RejectsBadCalibration) {
  {
    TempDir tmp;
    WriteSequence(tmp.path());
    ReplaceInFile(tmp / "calib.yaml", "fx: 40.5", "fx: -40.5");
    const std::string e = OpenError(tmp.path());
    EXPECT_NE(e.find("calib.yaml:2: fx: expected a number > 0, got -40.5"), std::string::npos) << e;
  }
  {
    TempDir tmp;
    WriteSequence(tmp.path());
    ReplaceInFile(tmp / "calib.yaml", "baseline_m: 0.25", "baseline_m: 0");
    const std::string e = OpenError(tmp.path());
    EXPECT_NE(e.find("calib.yaml:6: baseline_m: expected a number > 0, got 0"), std::string::npos)
        << e;
  }
}

TEST(NativeFormat, RejectsEmptySequence) {
  TempDir tmp;
  WriteSequence(tmp.path());
  WriteAll(tmp / "frames.csv", "t_ns,left,right\n");
  const std::string e = OpenError(tmp.path());
  EXPECT_NE(e.find("frames.csv: the sequence is empty"), std::string::npos) << e;
}

TEST(NativeFormat, SkipModeDropsBadFramesWithReasons) {
  TempDir tmp;
  WriteSequence(tmp.path());
  fs::remove(tmp / "left/000001.png");
  ReplaceInFile(tmp / "frames.csv", "300000000,left/000003.png,right/000003.png",
                "300000000,left/000003.png");
  NativeReadOptions skip;
  skip.on_error = OnError::kSkip;
  NativeReader reader(tmp.path(), skip);
  ASSERT_EQ(reader.frames().size(), 2u);
  EXPECT_EQ(reader.frames()[0].t_ns, 0);
  EXPECT_EQ(reader.frames()[1].t_ns, 2 * kFrameStepNs);
  ASSERT_EQ(reader.skipped().size(), 2u);
  EXPECT_NE(reader.skipped()[0].find("frames.csv:3"), std::string::npos) << reader.skipped()[0];
  EXPECT_NE(reader.skipped()[1].find("frames.csv:5"), std::string::npos) << reader.skipped()[1];
}

TEST(NativeFormat, KilledRecordingReplaysAllButTheLastFrame) {
  TempDir tmp;
  // The writer is never closed: what is on disk after each AppendFrame must already be readable.
  auto writer = std::make_unique<NativeWriter>(
      tmp.path(), TestCalibration(), RobotModel{0.05, 0.3, 1000}, datasets::NativeMetadata{});
  for (int f = 0; f < 3; ++f) {
    writer->AppendOdometry({f * kFrameStepNs, f, f});
    writer->AppendFrame(f * kFrameStepNs, TestImage(f), TestImage(f));
  }
  {
    NativeReader reader(tmp.path());
    EXPECT_EQ(reader.frames().size(), 3u);
    EXPECT_EQ(reader.odometry().size(), 3u);
  }
  // A kill in the middle of the fourth frame: its images half written (temporary name) and its
  // frames.csv line cut short.
  WriteAll(tmp / "left/000003.png.tmp", "partial");
  {
    std::FILE* f = std::fopen((tmp / "frames.csv").c_str(), "ab");
    std::fputs("300000000,left/000003.png,right/0000", f);
    std::fclose(f);
  }
  NativeReader reader(tmp.path());
  EXPECT_EQ(reader.frames().size(), 3u);
  ASSERT_EQ(reader.skipped().size(), 1u);
  EXPECT_NE(reader.skipped()[0].find("frames.csv:5: truncated last line ignored"),
            std::string::npos)
      << reader.skipped()[0];
  // The same cut in the middle of the file is an error, not a truncation.
  ReplaceInFile(tmp / "frames.csv", "100000000,left/000001.png,right/000001.png",
                "100000000,left/000001.png,right/0000");
  EXPECT_NE(OpenError(tmp.path()).find("frames.csv:3"), std::string::npos);
}

TEST(NativeFormat, WriterRefusesBadInput) {
  TempDir tmp;
  NativeWriter writer(tmp.path(), TestCalibration(), std::nullopt, {});
  EXPECT_THROW(writer.AppendFrame(0, TestImage(0), cv::Mat(kH, kW - 1, CV_8UC1)), Error);
  writer.AppendFrame(5, TestImage(0), TestImage(0));
  EXPECT_THROW(writer.AppendFrame(5, TestImage(0), TestImage(0)), Error);
  EXPECT_THROW(writer.AppendOdometry({6, 0, 0}), Error);  // no robot model
  writer.Close();
  EXPECT_THROW(NativeWriter(tmp.path(), TestCalibration(), std::nullopt, {}), Error);
}

TEST(NativeFormat, ParseOnError) {
  EXPECT_EQ(datasets::ParseOnError("SKIP"), OnError::kSkip);
  EXPECT_EQ(datasets::ParseOnError("fail"), OnError::kFail);
  EXPECT_THROW(datasets::ParseOnError("ignore"), Error);
}

// Found by tests/fuzz/native_yaml_fuzz: a complex key (`? [a, b]`) in metadata.yaml escaped as
// yaml-cpp's own bad-conversion exception, without the file; it is an Error naming file:line.
TEST(NativeFormat, MetadataComplexKeyIsAnErrorNamingTheLine) {
  const std::map<std::string, std::string> ok =
      datasets::ParseMetadataYaml("name: a\nparameters:\n  width: \"640\"\n", "metadata.yaml");
  EXPECT_EQ(ok.at("name"), "a");
  EXPECT_EQ(ok.at("parameters.width"), "640");
  for (const auto& [text, message] :
       {std::pair<std::string, std::string>{
            "name: a\n? [x, y]\n: b\n", "metadata.yaml:2: expected a plain key, got a sequence"},
        {"name: a\nparameters:\n  ? {k: 1}\n  : v\n",
         "metadata.yaml:3: expected a plain key, got a mapping"}}) {
    try {
      datasets::ParseMetadataYaml(text, "metadata.yaml");
      ADD_FAILURE() << "parsed: " << text;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInput);
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

// ---------------------------------------------------------------------------------------------
// odometry_pose.csv: odometry poses as nav_msgs/Odometry gives them.

// A pose sample k (every 20 ms): a turn about an oblique axis (a rotation whose quaternion does
// not give the matrix back bit for bit), a full pose covariance on even samples, a twist on all
// but every third, its covariance on every second.
PoseOdometrySample TestPoseSample(int64_t k) {
  PoseOdometrySample s;
  s.t_ns = k * 20000000;
  s.odom_from_robot.linear() =
      Eigen::AngleAxisd(0.1 * k + 0.3, Eigen::Vector3d(0.2, -0.3, 1.0).normalized())
          .toRotationMatrix();
  s.odom_from_robot.translation() = Eigen::Vector3d(0.1 * k, 0.01 * k * k, 1.0 / 3.0);
  if (k % 2 == 0) {
    s.has_pose_covariance = true;
    for (int i = 0; i < 36; ++i) s.pose_covariance(i / 6, i % 6) = 1e-3 * (i + 1) + k / 7.0;
  }
  if (k % 3 != 0) {
    s.has_twist = true;
    s.linear_velocity_mps = Eigen::Vector3d(0.5 + k, -0.1, 1e-17);
    s.angular_velocity_radps = Eigen::Vector3d(0.0, 0.2 / 3, -0.7);
    if (k % 2 == 1) {
      s.has_twist_covariance = true;
      s.twist_covariance = Eigen::Matrix<double, 6, 6>::Identity() * (0.01 + k * 1e-5);
      s.twist_covariance(0, 5) = 1.0 / 9;
    }
  }
  return s;
}

void ExpectSameSample(const PoseOdometrySample& a, const PoseOdometrySample& b) {
  EXPECT_EQ(a.t_ns, b.t_ns);
  EXPECT_TRUE(a.odom_from_robot.matrix() == b.odom_from_robot.matrix()) << a.t_ns;
  EXPECT_EQ(a.has_pose_covariance, b.has_pose_covariance) << a.t_ns;
  EXPECT_TRUE(a.pose_covariance == b.pose_covariance) << a.t_ns;
  EXPECT_EQ(a.has_twist, b.has_twist) << a.t_ns;
  EXPECT_TRUE(a.linear_velocity_mps == b.linear_velocity_mps) << a.t_ns;
  EXPECT_TRUE(a.angular_velocity_radps == b.angular_velocity_radps) << a.t_ns;
  EXPECT_EQ(a.has_twist_covariance, b.has_twist_covariance) << a.t_ns;
  EXPECT_TRUE(a.twist_covariance == b.twist_covariance) << a.t_ns;
}

// Four frames at 0..0.3 s, pose samples every 20 ms, no robot model (no ticks).
// odometry_pose.csv lines 2..17 are samples 0..15.
void WritePoseSequence(const std::string& dir) {
  datasets::NativeMetadata meta;
  meta.fields = {{"generator", "test"}};
  NativeWriter writer(dir, TestCalibration(), std::nullopt, meta);
  int64_t k = 0;
  for (int f = 0; f < 4; ++f) {
    const int64_t t = f * kFrameStepNs;
    for (; k * 20000000 <= t; ++k) writer.AppendPoseOdometry(TestPoseSample(k));
    writer.AppendFrame(t, TestImage(10 * f), TestImage(10 * f + 1));
  }
  writer.Close();
}

TEST(NativeFormat, PoseOdometryRoundTripsExactlyAndIsWindowedLikeTicks) {
  TempDir tmp;
  WritePoseSequence(tmp.path());
  EXPECT_FALSE(fs::exists(tmp.path() + "/odometry.csv"));
  const std::string text = ReadAll(tmp.path() + "/odometry_pose.csv");
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "t_ns,x,y,z,qx,qy,qz,qw,r00,r01,r02,r10,r11,r12,r20,r21,r22,pose_covariance,vx,vy,vz,"
            "wx,wy,wz,twist_covariance");
  NativeReader reader(tmp.path());
  ASSERT_EQ(reader.pose_odometry().size(), 16u);
  for (int64_t k = 0; k < 16; ++k) ExpectSameSample(reader.pose_odometry()[k], TestPoseSample(k));
  datasets::NativePlayer player(tmp.path(), {});
  EXPECT_TRUE(player.Info().has_pose_odometry);
  EXPECT_FALSE(player.Info().robot.has_value());
  SourceFrame frame;
  int n = 0;
  int64_t next = 0;
  while (player.Next(&frame)) {
    EXPECT_TRUE(frame.odometry.empty());
    // The first frame gets the sample at t = 0; each later one the five in (prev, t].
    ASSERT_EQ(frame.pose_odometry.size(), n == 0 ? 1u : 5u);
    for (const PoseOdometrySample& s : frame.pose_odometry)
      ExpectSameSample(s, TestPoseSample(next++));
    ++n;
  }
  EXPECT_EQ(n, 4);
  EXPECT_EQ(next, 16);
  // A ticks sequence has none.
  TempDir ticks;
  WriteSequence(ticks.path());
  EXPECT_FALSE(fs::exists(ticks.path() + "/odometry_pose.csv"));
  EXPECT_FALSE(datasets::NativePlayer(ticks.path(), {}).Info().has_pose_odometry);
}

// The hand-written forms: quaternion only (r00..r22 empty), 21 upper-triangle covariance values.
TEST(NativeFormat, PoseOdometryQuaternionOnlyAndUpperTriangleCovariance) {
  TempDir tmp;
  WritePoseSequence(tmp.path());
  std::string tri;
  for (int i = 0; i < 21; ++i) tri += (i ? " " : "") + std::to_string(i + 1);
  WriteAll(tmp.path() + "/odometry_pose.csv",
           "t_ns,x,y,z,qx,qy,qz,qw,r00,r01,r02,r10,r11,r12,r20,r21,r22,pose_covariance,vx,vy,vz,"
           "wx,wy,wz,twist_covariance\n"
           "0,1,2,3,0,0,0.70710678118654752,0.70710678118654752,,,,,,,,,," +
               tri + ",,,,,,,\n");
  NativeReader reader(tmp.path());
  ASSERT_EQ(reader.pose_odometry().size(), 1u);
  const PoseOdometrySample& s = reader.pose_odometry()[0];
  EXPECT_TRUE(s.odom_from_robot.translation() == Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(s.odom_from_robot.linear()(1, 0), 1.0, 1e-12);  // 90 degrees about z
  ASSERT_TRUE(s.has_pose_covariance);
  EXPECT_EQ(s.pose_covariance(0, 0), 1);
  EXPECT_EQ(s.pose_covariance(0, 5), 6);
  EXPECT_EQ(s.pose_covariance(5, 0), 6);
  EXPECT_EQ(s.pose_covariance(1, 1), 7);
  EXPECT_EQ(s.pose_covariance(5, 5), 21);
  EXPECT_FALSE(s.has_twist);
  EXPECT_FALSE(s.has_twist_covariance);
}

TEST(NativeFormat, BadPoseOdometryNamesFileAndLine) {
  TempDir tmp;
  WritePoseSequence(tmp.path());
  const std::string path = tmp.path() + "/odometry_pose.csv";
  const std::string good = ReadAll(path);
  std::vector<std::string> lines;
  for (size_t at = 0; at < good.size();) {
    const size_t end = good.find('\n', at);
    lines.push_back(good.substr(at, end - at));
    at = end + 1;
  }
  ASSERT_EQ(lines.size(), 17u);
  auto field = [](const std::string& line, int column) {  // [start, end) of a 0-based column
    size_t start = 0;
    for (int i = 0; i < column; ++i) start = line.find(',', start) + 1;
    return std::make_pair(start, line.find(',', start));
  };
  auto with = [&](int line_index, int column, const std::string& value) {
    std::vector<std::string> l = lines;
    const auto [a, b] = field(l[line_index], column);
    l[line_index].replace(a, (b == std::string::npos ? l[line_index].size() : b) - a, value);
    std::string text;
    for (const std::string& x : l) text += x + "\n";
    WriteAll(path, text);
    return OpenError(tmp.path());
  };
  const std::string file = path + ":";
  // Line 3 is sample 1: no pose covariance, a twist with covariance.
  EXPECT_NE(with(2, 7, "0.5").find(file + "3: qx..qw: expected a unit quaternion"),
            std::string::npos);
  EXPECT_NE(with(2, 8, "0.5").find(file + "3: r00..r22: expected the rotation matrix"),
            std::string::npos);
  EXPECT_NE(with(2, 8, "").find(file + "3: r00..r22: expected all nine or none"),
            std::string::npos);
  EXPECT_NE(with(2, 17, "1 2 3").find(file + "3: column 18 (pose_covariance): expected 36 numbers"),
            std::string::npos);
  EXPECT_NE(with(2, 17, std::string(35 * 2, ' ') + "x")
                .find(file + "3: column 18 (pose_covariance): expected a finite number, got 'x'"),
            std::string::npos);
  EXPECT_NE(with(2, 24, "1 2").find(file + "3: column 25 (twist_covariance): expected 36 numbers"),
            std::string::npos);
  EXPECT_NE(with(2, 19, "").find(file + "3: vx..wz: expected all six twist components or none"),
            std::string::npos);
  // Line 4 is sample 2: a twist, no twist covariance; emptied twist with a covariance left.
  {
    std::vector<std::string> l = lines;
    const auto [a, b] = field(l[1], 18);  // sample 0: no twist
    l[1] = l[1].substr(0, a) + ",,,,,,1";
    std::string text;
    for (const std::string& x : l) text += x + "\n";
    WriteAll(path, text);
    EXPECT_NE(OpenError(tmp.path()).find(file + "2: twist_covariance without a twist"),
              std::string::npos)
        << OpenError(tmp.path());
    (void)b;
  }
  EXPECT_NE(with(3, 0, "20000000").find(file + "4: t_ns 20000000 duplicates the previous"),
            std::string::npos);
  EXPECT_NE(with(3, 1, "abc").find(file + "4: column 2 (x)"), std::string::npos);
  WriteAll(path, lines[0] + "\n" + lines[1].substr(0, lines[1].rfind(',')) + "\n");
  EXPECT_NE(OpenError(tmp.path()).find(file + "2: expected 25 columns"), std::string::npos)
      << OpenError(tmp.path());
  WriteAll(path, "t_ns,x,y,z\n");
  EXPECT_NE(OpenError(tmp.path()).find(file + "1: expected the header 't_ns,x,y,z,qx"),
            std::string::npos);
  // Ticks and poses in one sequence.
  WriteAll(path, good);
  TempDir ticks;
  WriteSequence(ticks.path());
  fs::copy_file(path, ticks.path() + "/odometry_pose.csv");
  EXPECT_NE(OpenError(ticks.path()).find("odometry_pose.csv: the sequence has wheel ticks"),
            std::string::npos);
  EXPECT_EQ(OpenError(tmp.path()), "");
}

TEST(NativeFormat, WriterRefusesBadPoseOdometry) {
  TempDir tmp;
  datasets::NativeMetadata meta;
  NativeWriter writer(tmp.path(), TestCalibration(), std::nullopt, meta);
  writer.AppendPoseOdometry(TestPoseSample(1));
  EXPECT_THROW(writer.AppendPoseOdometry(TestPoseSample(1)), Error);
  PoseOdometrySample nan = TestPoseSample(2);
  nan.linear_velocity_mps.x() = std::nan("");
  EXPECT_THROW(writer.AppendPoseOdometry(nan), Error);
}

}  // namespace
}  // namespace stereobench
