// The kitti source plugin on the real KITTI 06 extract and on small constructed sequences.
#include "source_test_support.h"
#include "stereobench/kinematics.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace stereobench {
namespace {

using testing_support::DataDir;
using testing_support::InputErrorOf;
using testing_support::MakeSource;
using testing_support::PatternImage;
using testing_support::ReadAll;
using testing_support::RecordingHost;
using testing_support::TempDir;
using testing_support::WritePng;
using testing_support::WriteText;

std::string KittiSequence() { return DataDir() + "/kitti-odometry/sequences/06"; }

// Independent, deliberately simple readers of the KITTI text files.
std::vector<std::vector<double>> ReadNumberLines(const std::string& path, bool skip_key) {
  std::ifstream in(path);
  std::vector<std::vector<double>> out;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    if (skip_key) {
      std::string key;
      s >> key;
    }
    std::vector<double> values;
    double v;
    while (s >> v) values.push_back(v);
    if (!values.empty()) out.push_back(values);
  }
  return out;
}

// robot_from_cam written out by hand: robot x = camera z, robot y = -camera x, robot z = -camera y,
// camera 1.65 m above the robot origin.
Eigen::Isometry3d HandRobotFromCam(double height_m) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  t.translation() << 0, 0, height_m;
  return t;
}

Eigen::Isometry3d PoseFromRow(const std::vector<double>& row) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) pose.linear()(r, c) = row[r * 4 + c];
    pose.translation()(r) = row[r * 4 + 3];
  }
  return pose;
}

TEST(KittiReal, LoadsFramesImagesAndTimes) {
  SB_REQUIRE_DATA_PATH(KittiSequence());
  auto source = MakeSource("kitti", ParamValues{}, DefaultHostServices());
  source->Open(KittiSequence());
  const std::vector<std::vector<double>> times =
      ReadNumberLines(KittiSequence() + "/times.txt", false);
  // The extract holds frames 0-50 (README): 51 rows in times.txt, one stereo pair each.
  ASSERT_EQ(times.size(), 51u);
  EXPECT_EQ(source->Info().num_frames, 51);
  EXPECT_EQ(source->Info().name, "kitti-06");
  const std::vector<SourceFrame> frames = ReadAll(source.get());
  ASSERT_EQ(frames.size(), times.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    const StereoFrame& f = frames[i].frame;
    EXPECT_EQ(f.index, static_cast<int64_t>(i));
    EXPECT_EQ(f.t_ns, std::llround(times[i][0] * 1e9));
    EXPECT_EQ(f.left.cols, 1226);
    EXPECT_EQ(f.left.rows, 370);
    EXPECT_EQ(f.left.type(), CV_8UC1);
    EXPECT_EQ(f.right.size(), f.left.size());
    EXPECT_EQ(f.calibration, &source->Info().calibration);
  }
  // Frames are the files: frame 7's left image equals image_0/000007.png.
  const cv::Mat seven = cv::imread(KittiSequence() + "/image_0/000007.png", cv::IMREAD_GRAYSCALE);
  EXPECT_EQ(cv::norm(frames[7].frame.left, seven, cv::NORM_INF), 0.0);
  EXPECT_TRUE(source->Skipped().empty());
}

TEST(KittiReal, CalibrationMatchesCalibTxt) {
  SB_REQUIRE_DATA_PATH(KittiSequence());
  auto source = MakeSource("kitti", ParamValues{}, DefaultHostServices());
  source->Open(KittiSequence());
  const auto rows = ReadNumberLines(KittiSequence() + "/calib.txt", true);
  ASSERT_GE(rows.size(), 2u);
  const std::vector<double>& p0 = rows[0];
  const std::vector<double>& p1 = rows[1];
  const PinholeStereo& rect = source->Info().calibration.rectified;
  EXPECT_DOUBLE_EQ(rect.fx, p0[0]);
  EXPECT_DOUBLE_EQ(rect.fy, p0[5]);
  EXPECT_DOUBLE_EQ(rect.cx, p0[2]);
  EXPECT_DOUBLE_EQ(rect.cy, p0[6]);
  EXPECT_DOUBLE_EQ(rect.baseline_m, -p1[3] / p1[0]);
  EXPECT_NEAR(rect.baseline_m, 0.537, 0.001);  // README: baseline 0.537 m
  EXPECT_EQ(rect.width, 1226);
  EXPECT_EQ(rect.height, 370);
  EXPECT_FALSE(source->Info().calibration.raw.has_value());
  EXPECT_TRUE(source->Info().calibration.robot_from_cam.isApprox(HandRobotFromCam(1.65), 1e-12));
}

TEST(KittiReal, GroundTruthInRobotFrame) {
  SB_REQUIRE_DATA_PATH(KittiSequence());
  auto source = MakeSource("kitti", ParamValues{}, DefaultHostServices());
  source->Open(KittiSequence());
  ASSERT_TRUE(source->Info().has_groundtruth);
  const std::vector<SourceFrame> frames = ReadAll(source.get());
  const auto poses = ReadNumberLines(DataDir() + "/kitti-odometry/poses/06.txt", false);
  ASSERT_EQ(poses.size(), frames.size());

  ASSERT_TRUE(frames[0].world_from_robot_gt.has_value());
  EXPECT_TRUE(frames[0].world_from_robot_gt->isApprox(Eigen::Isometry3d::Identity(), 1e-9));

  // Frame 50, by hand: world_from_robot = A * cam0_from_cam50 * A^-1 with A = robot_from_cam (the
  // file's pose 0 is the identity). Its translation is M t + (I - M R M^T) h with M the axis
  // permutation, so robot x is the camera's forward travel (~59.8 m) and y its leftward one.
  const Eigen::Isometry3d world_from_cam50 = PoseFromRow(poses[50]);
  const Eigen::Isometry3d world_from_cam0 = PoseFromRow(poses[0]);
  const Eigen::Isometry3d a = HandRobotFromCam(1.65);
  const Eigen::Isometry3d expected = a * world_from_cam0.inverse() * world_from_cam50 * a.inverse();
  ASSERT_TRUE(frames[50].world_from_robot_gt.has_value());
  const Eigen::Isometry3d& got = *frames[50].world_from_robot_gt;
  // The file has 7 significant digits and the reader re-orthonormalises the rotation.
  EXPECT_TRUE(got.linear().isApprox(expected.linear(), 1e-5));
  EXPECT_NEAR((got.translation() - expected.translation()).norm(), 0.0, 1e-4);
  EXPECT_NEAR(got.translation().x(), poses[50][11], 0.1);  // forward = camera z
  EXPECT_NEAR(got.translation().y(), -poses[50][3], 0.1);  // left = -camera x
  EXPECT_GT(got.translation().x(), 50.0);
}

TEST(KittiReal, SimulatedEncodersFollowGroundTruth) {
  SB_REQUIRE_DATA_PATH(KittiSequence());
  ParamValues params;
  params.Set("encoder_noise_per_m", 0.0);
  params.Set("encoder_faults", std::string("none"));  // exact ticks
  params.Set("ticks_per_rev", int64_t{100000});
  auto source = MakeSource("kitti", params, DefaultHostServices());
  source->Open(KittiSequence());
  const SequenceInfo& info = source->Info();
  ASSERT_TRUE(info.robot.has_value());
  EXPECT_TRUE(info.odometry_simulated);
  EXPECT_NE(info.odometry_note.find("simulated from ground truth"), std::string::npos);
  EXPECT_NE(info.odometry_note.find("noise 0 m per metre"), std::string::npos);
  EXPECT_NE(info.odometry_note.find("seed 1"), std::string::npos);
  EXPECT_EQ(info.metadata.at("odometry"), info.odometry_note);

  const std::vector<SourceFrame> frames = ReadAll(source.get());
  ASSERT_EQ(frames[0].odometry.size(), 1u);
  EXPECT_EQ(frames[0].odometry[0].left_ticks, 0);
  EXPECT_EQ(frames[0].odometry[0].right_ticks, 0);
  WheelOdometrySample last = frames[0].odometry[0];
  Eigen::Isometry3d world_from_robot = Eigen::Isometry3d::Identity();
  double distance_m = 0, max_error_m = 0;
  for (size_t i = 1; i < frames.size(); ++i) {
    ASSERT_EQ(frames[i].odometry.size(), 1u) << i;  // one sample per frame, at its time
    EXPECT_EQ(frames[i].odometry[0].t_ns, frames[i].frame.t_ns);
    world_from_robot = world_from_robot * IntegrateOdometry(*info.robot, last, frames[i].odometry);
    last = frames[i].odometry.back();
    double x, y, theta, gx, gy, gtheta;
    PlanarFromPose(world_from_robot, &x, &y, &theta);
    PlanarFromPose(*frames[i].world_from_robot_gt, &gx, &gy, &gtheta);
    double px, py, ptheta;
    PlanarFromPose(*frames[i - 1].world_from_robot_gt, &px, &py, &ptheta);
    distance_m += std::hypot(gx - px, gy - py);
    // The heading is the difference of the cumulative counts: exact to one tick of wheel base.
    const double m_per_tick = 2 * M_PI * info.robot->wheel_radius_m / info.robot->ticks_per_rev;
    EXPECT_NEAR(std::remainder(theta - gtheta, 2 * M_PI), 0.0,
                m_per_tick / info.robot->wheel_base_m + 1e-12);
    // A car does not move exactly on arcs of the camera's heading (a camera yawed by a few mrad
    // against the direction of travel, sideslip, 3D motion projected on the
    // ground), so the integrated position follows the ground truth to within 1 % of the path.
    EXPECT_NEAR(std::hypot(x - gx, y - gy), 0.0, 0.01 * distance_m + 1e-3) << "frame " << i;
    max_error_m = std::max(max_error_m, std::hypot(x - gx, y - gy));
  }
  std::printf(
      "kitti 06: zero-noise encoders vs ground truth: max planar error %.4f m over %.1f m\n",
      max_error_m, distance_m);
  EXPECT_GT(distance_m, 55.0);  // README: about 60 m of driving
}

TEST(KittiReal, EncodersOffAndNoiseSeeded) {
  SB_REQUIRE_DATA_PATH(KittiSequence());
  ParamValues off;
  off.Set("simulate_encoders", false);
  auto plain = MakeSource("kitti", off, DefaultHostServices());
  plain->Open(KittiSequence());
  EXPECT_FALSE(plain->Info().robot.has_value());
  EXPECT_FALSE(plain->Info().odometry_simulated);
  SourceFrame frame;
  ASSERT_TRUE(plain->Next(&frame));
  EXPECT_TRUE(frame.odometry.empty());

  // The same seed gives the same noisy ticks; another seed other ones.
  auto last_ticks = [](int64_t seed) {
    ParamValues p;
    p.Set("seed", seed);
    p.Set("encoder_noise_per_m", 0.05);
    auto s = MakeSource("kitti", p, DefaultHostServices());
    s->Open(KittiSequence());
    WheelOdometrySample last;
    for (const SourceFrame& f : ReadAll(s.get())) last = f.odometry.back();
    return std::make_pair(last.left_ticks, last.right_ticks);
  };
  EXPECT_EQ(last_ticks(3), last_ticks(3));
  EXPECT_NE(last_ticks(3), last_ticks(4));
}

// ---------------------------------------------------------------------------------------------
// Constructed sequences: PATH/sequences/00 with three 16x8 frames.

constexpr char kCalib[] =
    "P0: 100 0 8 0 0 100 4 0 0 0 1 0\n"
    "P1: 100 0 8 -50 0 100 4 0 0 0 1 0\n";

class KittiConstructed : public ::testing::Test {
 protected:
  void SetUp() override {
    seq_ = tmp_.path() + "/sequences/00";
    for (int i = 0; i < 3; ++i) {
      char name[32];
      std::snprintf(name, sizeof(name), "%06d.png", i);
      WritePng(seq_ + "/image_0/" + name, PatternImage(16, 8, i));
      WritePng(seq_ + "/image_1/" + name, PatternImage(16, 8, i + 10));
    }
    WriteText(seq_ + "/calib.txt", kCalib);
    WriteText(seq_ + "/times.txt", "0.0\n0.1\n0.2\n");
    // Straight ahead 1 m per frame along the camera's z axis.
    WriteText(tmp_.path() + "/poses/00.txt",
              "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 1\n1 0 0 0 0 1 0 0 0 0 1 2\n");
  }

  PluginInstance<Source> Open(ParamValues params = {}) {
    auto source = MakeSource("kitti", params, host_.services);
    source->Open(seq_);
    return source;
  }
  ParamValues Skip() {
    ParamValues p;
    p.Set("on_error", std::string("skip"));
    return p;
  }

  TempDir tmp_;
  std::string seq_;
  RecordingHost host_;
};

TEST_F(KittiConstructed, LoadsWithGroundTruth) {
  auto source = Open();
  EXPECT_EQ(source->Info().num_frames, 3);
  EXPECT_DOUBLE_EQ(source->Info().calibration.rectified.baseline_m, 0.5);
  EXPECT_EQ(source->Info().calibration.rectified.width, 16);
  const auto frames = ReadAll(source.get());
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[2].frame.t_ns, 200000000);
  EXPECT_TRUE(frames[2].world_from_robot_gt->translation().isApprox(Eigen::Vector3d(2, 0, 0)));
  EXPECT_EQ(cv::norm(frames[1].frame.right, PatternImage(16, 8, 11), cv::NORM_INF), 0.0);
}

TEST_F(KittiConstructed, EncoderRateSamplesBetweenFrames) {
  ParamValues p;
  p.Set("encoder_rate_hz", 50.0);
  p.Set("encoder_noise_per_m", 0.0);
  p.Set("encoder_faults", std::string("none"));  // exact ticks
  auto source = Open(p);
  EXPECT_NE(source->Info().odometry_note.find("sampled at 50 Hz"), std::string::npos);
  const auto frames = ReadAll(source.get());
  ASSERT_EQ(frames.size(), 3u);
  // Frames 0.1 s apart, samples every 20 ms from frame 0: 1, then 5 per frame, in
  // (previous frame time, frame time].
  ASSERT_EQ(frames[0].odometry.size(), 1u);
  for (size_t i = 1; i < frames.size(); ++i) {
    ASSERT_EQ(frames[i].odometry.size(), 5u) << i;
    EXPECT_GT(frames[i].odometry.front().t_ns, frames[i - 1].frame.t_ns);
    EXPECT_EQ(frames[i].odometry.back().t_ns, frames[i].frame.t_ns);
  }
  // 1 m per frame straight ahead: 0.2 m per 20 ms sample on both wheels.
  const RobotModel& robot = *source->Info().robot;
  const double m_per_tick = 2 * M_PI * robot.wheel_radius_m / robot.ticks_per_rev;
  EXPECT_NEAR(frames[1].odometry[0].left_ticks * m_per_tick, 0.2, m_per_tick);
  EXPECT_NEAR(frames[2].odometry[4].right_ticks * m_per_tick, 2.0, m_per_tick);
}

TEST_F(KittiConstructed, ToleratesExtraCalibRowsAndNoPoses) {
  WriteText(seq_ + "/calib.txt", std::string(kCalib) +
                                     "P2: 100 0 8 1 0 100 4 0 0 0 1 0\n"
                                     "Tr: 1 0 0 0 0 1 0 0 0 0 1 0\n");
  std::filesystem::remove(tmp_.path() + "/poses/00.txt");
  auto source = Open();
  EXPECT_FALSE(source->Info().has_groundtruth);
  EXPECT_FALSE(source->Info().robot.has_value());
  EXPECT_TRUE(host_.logger.Contains(LogLevel::kWarning, "no ground-truth poses"));
  SourceFrame frame;
  ASSERT_TRUE(source->Next(&frame));
  EXPECT_FALSE(frame.world_from_robot_gt.has_value());
}

TEST_F(KittiConstructed, MissingImageFileNamesTimesLine) {
  std::filesystem::remove(seq_ + "/image_1/000001.png");
  const std::string message = InputErrorOf([&] { Open(); });
  EXPECT_NE(message.find("times.txt:2"), std::string::npos) << message;
  EXPECT_NE(message.find("image_1/000001.png is missing"), std::string::npos) << message;
}

TEST_F(KittiConstructed, SkipDropsFrameLogsAndReports) {
  std::filesystem::remove(seq_ + "/image_1/000001.png");
  auto source = Open(Skip());
  EXPECT_EQ(source->Info().num_frames, 2);
  const auto frames = ReadAll(source.get());
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].frame.t_ns, 200000000);
  EXPECT_EQ(frames[1].frame.index, 1);
  ASSERT_EQ(source->Skipped().size(), 1u);
  EXPECT_NE(source->Skipped()[0].find("000001.png"), std::string::npos);
  EXPECT_TRUE(host_.logger.Contains(LogLevel::kWarning, "000001.png"));
  // The encoder samples of the dropped frame's time are not lost: the last frame's ticks still
  // cover the whole 2 m.
  const RobotModel& robot = *source->Info().robot;
  const double m = 2 * M_PI * robot.wheel_radius_m / robot.ticks_per_rev;
  EXPECT_NEAR(frames[1].odometry.back().left_ticks * m, 2.0, 0.2);  // default noise 1 % per m
}

TEST_F(KittiConstructed, UnreadableImageFailsOrSkipsAtNext) {
  WriteText(seq_ + "/image_0/000002.png", "not a png");
  {
    auto source = Open();
    SourceFrame frame;
    ASSERT_TRUE(source->Next(&frame));
    ASSERT_TRUE(source->Next(&frame));
    const std::string message = InputErrorOf([&] { source->Next(&frame); });
    EXPECT_NE(message.find("image_0/000002.png: cannot read or decode"), std::string::npos)
        << message;
  }
  auto source = Open(Skip());
  EXPECT_EQ(ReadAll(source.get()).size(), 2u);
  ASSERT_EQ(source->Skipped().size(), 1u);
  EXPECT_NE(source->Skipped()[0].find("000002.png"), std::string::npos);
}

TEST_F(KittiConstructed, LeftRightSizeMismatch) {
  WritePng(seq_ + "/image_1/000000.png", PatternImage(16, 9, 0));
  const std::string message = InputErrorOf([&] { Open(); });
  EXPECT_NE(message.find("image_1/000000.png: size 16x9 differs from the left image's 16x8"),
            std::string::npos)
      << message;
}

TEST_F(KittiConstructed, LaterFrameOfAnotherSize) {
  WritePng(seq_ + "/image_0/000002.png", PatternImage(15, 8, 0));
  WritePng(seq_ + "/image_1/000002.png", PatternImage(15, 8, 0));
  auto source = Open();
  SourceFrame frame;
  source->Next(&frame);
  source->Next(&frame);
  const std::string message = InputErrorOf([&] { source->Next(&frame); });
  EXPECT_NE(message.find("000002.png: size 15x8, expected 16x8"), std::string::npos) << message;
}

TEST_F(KittiConstructed, TimestampErrors) {
  struct Case {
    const char* times;
    const char* expected;
  };
  const Case cases[] = {
      {"0.0\n0.2\n0.1\n", "times.txt:3: time 0.1 s is not after the previous frame's"},
      {"0.0\n0.1\n0.1\n", "times.txt:3: time 0.1 s is not after"},
      {"0.0\nabc\n0.2\n", "times.txt:2: column 1 (time in seconds): expected a number, got 'abc'"},
      {"0.0\n0.1 0.2\n0.2\n", "times.txt:2: expected 1 columns (time in seconds), got 2"},
      {"", "times.txt: no frames (empty sequence)"},
  };
  for (const Case& c : cases) {
    WriteText(seq_ + "/times.txt", c.times);
    const std::string message = InputErrorOf([&] { Open(); });
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.times << " -> " << message;
  }
  // With skip, a bad row only drops its frame.
  WriteText(seq_ + "/times.txt", "0.0\nabc\n0.2\n");
  auto source = Open(Skip());
  EXPECT_EQ(source->Info().num_frames, 2);
  EXPECT_EQ(source->Skipped().size(), 1u);
}

TEST_F(KittiConstructed, CalibrationErrors) {
  struct Case {
    std::string calib;
    const char* expected;
  };
  const Case cases[] = {
      {"P0: 100 0 8 0 0 100 4 0 0 0 1 0\n", "calib.txt: missing key 'P1:'"},
      {"P1: 100 0 8 -50 0 100 4 0 0 0 1 0\n", "calib.txt: missing key 'P0:'"},
      {"P0: 0 0 8 0 0 100 4 0 0 0 1 0\nP1: 100 0 8 -50 0 100 4 0 0 0 1 0\n",
       "calib.txt:1: P0: focal length fx = 0"},
      {"P0: 100 0 8 0 0 100 4 0 0 0 1 0\nP1: 100 0 8 50 0 100 4 0 0 0 1 0\n",
       "calib.txt:2: P1: baseline -P1[0][3]/P1[0][0] = -0.5"},
      {"P0: 100 0 8 0 0 100 4 0 0 0 1 0\nP1: 100 0 8 -50 0 100 4 0 0 0 1\n",
       "calib.txt:2: expected 13 columns"},
      {"P0: 100 0 8 0 0 100 4 0 0 0 1 0\nP1: 100 0 8 x 0 100 4 0 0 0 1 0\n",
       "calib.txt:2: column 5 (P1:): expected a number, got 'x'"},
  };
  for (const Case& c : cases) {
    WriteText(seq_ + "/calib.txt", c.calib);
    const std::string message = InputErrorOf([&] { Open(Skip()); });  // never skippable
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.calib << " -> " << message;
  }
  std::filesystem::remove(seq_ + "/calib.txt");
  const std::string message = InputErrorOf([&] { Open(); });
  EXPECT_NE(message.find("calib.txt: cannot open"), std::string::npos) << message;
}

TEST_F(KittiConstructed, PosesErrors) {
  WriteText(tmp_.path() + "/poses/00.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n");
  std::string message = InputErrorOf([&] { Open(); });
  EXPECT_NE(message.find("poses/00.txt: 1 poses for the 3 frames"), std::string::npos) << message;
  WriteText(tmp_.path() + "/poses/00.txt",
            "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n1 0 0 0 0 1 0 0 0 0 1 2\n");
  message = InputErrorOf([&] { Open(); });
  EXPECT_NE(message.find("poses/00.txt:2: expected 12 columns"), std::string::npos) << message;
}

// 1e12 s is 1e21 ns: llround overflowed to INT64_MIN and the sequence loaded (exit 0).
TEST_F(KittiConstructed, TimeOutOfTheNanosecondRangeNamesItsLine) {
  for (const char* huge : {"1e12", "-9.3e9", "9.2e9"}) {
    WriteText(seq_ + "/times.txt", std::string(huge) + "\n0.1\n0.2\n");
    const std::string message = InputErrorOf([&] { Open(); });
    EXPECT_NE(message.find("times.txt:1: time " + std::string(huge) +
                           " s is out of range: expected a finite time with |t| < 9.2e9 s"),
              std::string::npos)
        << message;
  }
  // The largest times that fit still load.
  WriteText(seq_ + "/times.txt", "9.1e9\n9.1000000001e9\n9.1000000002e9\n");
  EXPECT_EQ(Open()->Info().num_frames, 3);
}

// The frame number is the line's position: a skipped blank line shifted every later image to the
// time of the line before (without poses nothing noticed, and the last image was dropped).
TEST_F(KittiConstructed, BlankLineInTimesOrPosesNamesItsLine) {
  std::filesystem::remove(tmp_.path() + "/poses/00.txt");
  WriteText(seq_ + "/times.txt", "0.0\n\n0.1\n");
  for (const ParamValues& params : {ParamValues{}, Skip()}) {
    const std::string message = InputErrorOf([&] { Open(params); });
    EXPECT_NE(message.find("times.txt:2: blank line (or a comment): expected one time in seconds "
                           "on every line"),
              std::string::npos)
        << message;
  }
  WriteText(seq_ + "/times.txt", "\n0.0\n0.1\n0.2\n");
  EXPECT_NE(InputErrorOf([&] { Open(); }).find("times.txt:1: blank line"), std::string::npos);
  WriteText(seq_ + "/times.txt", "0.0\n   \n0.1\n0.2\n");
  EXPECT_NE(InputErrorOf([&] { Open(); }).find("times.txt:2: blank line"), std::string::npos);
  // Blank lines at the end are no frame's.
  WriteText(seq_ + "/times.txt", "0.0\n0.1\n0.2\n\n\n");
  EXPECT_EQ(Open()->Info().num_frames, 3);

  WriteText(tmp_.path() + "/poses/00.txt",
            "1 0 0 0 0 1 0 0 0 0 1 0\n\n1 0 0 0 0 1 0 0 0 0 1 1\n1 0 0 0 0 1 0 0 0 0 1 2\n");
  const std::string message = InputErrorOf([&] { Open(); });
  EXPECT_NE(message.find("poses/00.txt:2: blank line (or a comment): expected one pose"),
            std::string::npos)
      << message;
}

// Finite but absurd numbers ran to garbage (cx = 1e300: exit 0).
TEST_F(KittiConstructed, AbsurdCalibrationIsRefusedNamingTheLine) {
  struct Case {
    const char* calib;
    const char* expected;
  };
  const Case cases[] = {
      {"P0: 100 0 1e300 0 0 100 4 0 0 0 1 0\nP1: 100 0 8 -50 0 100 4 0 0 0 1 0\n",
       "calib.txt:1: P0: principal point (cx, cy) = (1e+300, 4) px lies outside the 16x8 images "
       "of image_0/: expected 0 <= cx <= 16 and 0 <= cy <= 8"},
      {"P0: 100 0 8 0 0 100 -3 0 0 0 1 0\nP1: 100 0 8 -50 0 100 4 0 0 0 1 0\n",
       "calib.txt:1: P0: principal point (cx, cy) = (8, -3) px lies outside"},
      {"P0: 1e6 0 8 0 0 100 4 0 0 0 1 0\nP1: 100 0 8 -50 0 100 4 0 0 0 1 0\n",
       "calib.txt:1: P0: fx = 1000000 px, expected at most 100 times the image width (1600 px for "
       "the 16x8 images of image_0/)"},
      {"P0: 100 0 8 0 0 1e300 4 0 0 0 1 0\nP1: 100 0 8 -50 0 100 4 0 0 0 1 0\n",
       "calib.txt:1: P0: fy = 1e+300 px, expected at most 100 times the image width"},
      {"P0: 100 0 8 0 0 100 4 0 0 0 1 0\nP1: 1e5 0 8 -5e4 0 100 4 0 0 0 1 0\n",
       "calib.txt:2: P1: fx (P1[0][0]) = 100000 px, expected at most 100 times"},
      {"P0: 100 0 8 0 0 100 4 0 0 0 1 0\nP1: 100 0 8 -1e300 0 100 4 0 0 0 1 0\n",
       "calib.txt:2: P1: baseline -P1[0][3]/P1[0][0] = 1e+298 m, expected at most 1000 m"},
      {"P0: 100 0 8 0 0 100 4 0 0 0 1 0\nP1: 1e-300 0 8 -1e300 0 100 4 0 0 0 1 0\n",
       "calib.txt:2: P1: baseline -P1[0][3]/P1[0][0] = inf m, expected at most 1000 m"},
  };
  for (const Case& c : cases) {
    WriteText(seq_ + "/calib.txt", c.calib);
    const std::string message = InputErrorOf([&] { Open(Skip()); });  // never skippable
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.calib << " -> " << message;
  }
}

TEST_F(KittiConstructed, AbsurdPoseTranslationIsRefusedNamingTheLine) {
  WriteText(tmp_.path() + "/poses/00.txt",
            "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1e300 0 1 0 0 0 0 1 1\n1 0 0 0 0 1 0 0 0 0 1 2\n");
  const std::string message = InputErrorOf([&] { Open(); });
  EXPECT_NE(message.find("poses/00.txt:2: translation (1e+300, 0, 1) m, expected each |t| <= "
                         "1000000 m"),
            std::string::npos)
      << message;
}

TEST_F(KittiConstructed, MissingSequenceDirectory) {
  auto source = MakeSource("kitti", ParamValues{}, host_.services);
  const std::string message = InputErrorOf([&] { source->Open(tmp_.path() + "/nope"); });
  EXPECT_NE(message.find("no such directory"), std::string::npos) << message;
}

}  // namespace
}  // namespace stereobench
