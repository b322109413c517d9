// The `live` source plugin through the real loader: an image sequence from the synthetic
// generator as the camera, a pseudo-terminal as the encoder port, the recording it writes, the
// stop descriptor, side-by-side frames with a raw calibration, and its errors.
#include "live_test_support.h"
#include "stereobench/datasets/native_format.h"
#include "stereobench/error.h"
#include "stereobench/host/loader.h"
#include "stereobench/interfaces.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <thread>
#include <unistd.h>

namespace stereobench {
namespace {

using live_test::OdometryFeeder;
using live_test::PtyPair;

PluginRegistry& Registry() {
  static PluginRegistry* registry = [] {
    auto* r = new PluginRegistry;
    r->Scan({live_test::BuildDir() + "/lib/stereobench/plugins"});
    return r;
  }();
  return *registry;
}

PluginInstance<Source> MakeLive(const ParamValues& params) {
  return Registry().Create<Source>("live", params, DefaultHostServices());
}

std::string SequenceCamera(const std::string& seq) {
  return "left=" + seq + "/left/%06d.png,right=" + seq + "/right/%06d.png";
}

double MaxDiff(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return 1e9;
  return cv::norm(a, b, cv::NORM_INF);
}

TEST(LiveSource, DeliversTheSequenceWithItsEncoderWindowsAndRecordsIt) {
  const std::string dir = live_test::ScratchDir("source_record");
  const std::string seq = live_test::SynthSequence(dir + "/seq", 12);
  PtyPair pty;
  ParamValues p;
  p.Set("calib", seq + "/calib.yaml");
  p.Set("robot", seq + "/robot.yaml");
  p.Set("odometry", "serial:" + pty.slave_path() + "?baud=115200&protocol=binary");
  p.Set("realtime", false);
  p.Set("record", dir + "/rec");
  PluginInstance<Source> source = MakeLive(p);
  source->Open(SequenceCamera(seq));
  const SequenceInfo info = source->Info();
  ASSERT_TRUE(info.robot.has_value());
  EXPECT_DOUBLE_EQ(info.robot->ticks_per_rev, 4096);
  EXPECT_EQ(info.calibration.rectified.width, 160);
  EXPECT_NE(info.metadata.at("frame_policy").find("every frame"), std::string::npos);

  // Encoders at 50 Hz in real time; the test takes a frame every 30 ms, so samples fall between
  // frames.
  OdometryFeeder feeder(pty, seq, live::OdometryProtocol::kBinary, 0.0);
  const datasets::NativeReader original(seq);
  std::vector<SourceFrame> frames;
  SourceFrame frame;
  while (source->Next(&frame)) {
    frame.frame.left = frame.frame.left.clone();
    frame.frame.right = frame.frame.right.clone();
    frames.push_back(frame);
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  ASSERT_EQ(frames.size(), 12u);
  size_t samples = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const StereoFrame& f = frames[i].frame;
    EXPECT_EQ(f.index, static_cast<int64_t>(i));
    cv::Mat left, right;
    original.LoadImages(i, &left, &right);
    EXPECT_EQ(MaxDiff(f.left, left), 0) << "frame " << i;  // gray PNG -> BGR -> gray is exact
    EXPECT_EQ(MaxDiff(f.right, right), 0) << "frame " << i;
    if (i > 0) {
      EXPECT_GT(f.t_ns, frames[i - 1].frame.t_ns);
      for (const WheelOdometrySample& s : frames[i].odometry) {
        EXPECT_GT(s.t_ns, frames[i - 1].frame.t_ns);
      }
    }
    for (const WheelOdometrySample& s : frames[i].odometry) EXPECT_LE(s.t_ns, f.t_ns);
    samples += frames[i].odometry.size();
  }
  EXPECT_GT(samples, 5u);  // 12 frames x 30 ms at 50 Hz: about 18
  // The encoder samples are the feeder's, in order, unwrapped to the same cumulative ticks.
  std::vector<WheelOdometrySample> delivered;
  for (const SourceFrame& f : frames) {
    delivered.insert(delivered.end(), f.odometry.begin(), f.odometry.end());
  }
  for (size_t k = 0; k < delivered.size(); ++k) {
    EXPECT_EQ(delivered[k].left_ticks, original.odometry()[k].left_ticks);
    EXPECT_EQ(delivered[k].right_ticks, original.odometry()[k].right_ticks);
  }
  const std::vector<std::string> skipped = source->Skipped();
  ASSERT_GE(skipped.size(), 2u);
  EXPECT_NE(skipped[0].find("0 of 12 captured pairs dropped"), std::string::npos) << skipped[0];
  EXPECT_NE(skipped[1].find(" 0 dropped"), std::string::npos) << skipped[1];
  feeder.Join();

  // The recording replays the same frames with the same encoder windows.
  datasets::NativePlayer player(dir + "/rec", datasets::NativeReadOptions{});
  EXPECT_EQ(player.Info().num_frames, 12);
  ASSERT_TRUE(player.Info().robot.has_value());
  EXPECT_EQ(player.Info().calibration.rectified.fx, info.calibration.rectified.fx);
  EXPECT_TRUE(
      player.Info().calibration.robot_from_cam.isApprox(info.calibration.robot_from_cam, 0.0));
  for (size_t i = 0; i < frames.size(); ++i) {
    SourceFrame replayed;
    ASSERT_TRUE(player.Next(&replayed));
    EXPECT_EQ(replayed.frame.t_ns, frames[i].frame.t_ns);
    EXPECT_EQ(MaxDiff(replayed.frame.left, frames[i].frame.left), 0);
    EXPECT_EQ(MaxDiff(replayed.frame.right, frames[i].frame.right), 0);
    ASSERT_EQ(replayed.odometry.size(), frames[i].odometry.size()) << "frame " << i;
    for (size_t k = 0; k < replayed.odometry.size(); ++k) {
      EXPECT_EQ(replayed.odometry[k].t_ns, frames[i].odometry[k].t_ns);
      EXPECT_EQ(replayed.odometry[k].left_ticks, frames[i].odometry[k].left_ticks);
    }
  }
  SourceFrame end;
  EXPECT_FALSE(player.Next(&end));
}

TEST(LiveSource, AReadableStopDescriptorEndsTheSequence) {
  const std::string dir = live_test::ScratchDir("source_stop");
  const std::string seq = live_test::SynthSequence(dir + "/seq", 10);
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  ParamValues p;
  p.Set("calib", seq + "/calib.yaml");
  p.Set("realtime", false);
  p.Set("record", dir + "/rec");
  p.Set("stop_fd", static_cast<int64_t>(fds[0]));
  {
    PluginInstance<Source> source = MakeLive(p);
    source->Open(SequenceCamera(seq));
    SourceFrame frame;
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(source->Next(&frame));
    ASSERT_EQ(::write(fds[1], "x", 1), 1);
    EXPECT_FALSE(source->Next(&frame));
    EXPECT_FALSE(source->Next(&frame));  // and stays ended
  }
  ::close(fds[0]);
  ::close(fds[1]);
  const datasets::NativeReader recorded(dir + "/rec");
  EXPECT_EQ(recorded.frames().size(), 3u);
  EXPECT_FALSE(recorded.robot().has_value());  // no odometry: no robot model either
}

// Writes a calib.yaml whose raw model has the rectified intrinsics, no distortion, parallel
// cameras and the right one `baseline_m` to the right: its rectification is the identity.
void WriteRawCalibration(const std::string& path, const PinholeStereo& r) {
  std::ofstream out(path);
  out.precision(17);
  out << "fx: " << r.fx << "\nfy: " << r.fy << "\ncx: " << r.cx << "\ncy: " << r.cy
      << "\nbaseline_m: " << r.baseline_m << "\nwidth: " << r.width << "\nheight: " << r.height
      << "\nraw:\n";
  for (const char* side : {"left", "right"}) {
    out << "  " << side << ": {K: [" << r.fx << ", 0, " << r.cx << ", 0, " << r.fy << ", " << r.cy
        << ", 0, 0, 1], D: [0, 0, 0, 0, 0], width: " << r.width << ", height: " << r.height
        << "}\n";
  }
  out << "  R: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n  T: [" << -r.baseline_m << ", 0, 0]\n";
}

TEST(LiveSource, SplitsSideBySideFramesAndRectifiesARawModel) {
  const std::string dir = live_test::ScratchDir("source_sbs");
  const std::string seq = live_test::SynthSequence(dir + "/seq", 4);
  const datasets::NativeReader original(seq);
  std::filesystem::create_directories(dir + "/sbs");
  for (size_t i = 0; i < 4; ++i) {
    cv::Mat left, right, both;
    original.LoadImages(i, &left, &right);
    cv::hconcat(left, right, both);
    char name[64];
    std::snprintf(name, sizeof(name), "/sbs/%06zu.png", i);
    cv::imwrite(dir + name, both);
  }
  WriteRawCalibration(dir + "/calib.yaml", original.calibration().rectified);
  ParamValues p;
  p.Set("calib", dir + "/calib.yaml");
  p.Set("realtime", false);
  PluginInstance<Source> source = MakeLive(p);
  source->Open("sbs=" + dir + "/sbs/%06d.png");
  const PinholeStereo& rect = source->Info().calibration.rectified;
  EXPECT_NEAR(rect.fx, original.calibration().rectified.fx, 1e-6);
  EXPECT_NEAR(rect.cx, original.calibration().rectified.cx, 1e-6);
  EXPECT_NEAR(rect.baseline_m, original.calibration().rectified.baseline_m, 1e-9);
  EXPECT_FALSE(source->Info().calibration.raw.has_value());  // frames are handed out rectified
  EXPECT_NE(source->Info().metadata.at("rectification").find("stereoRectify"), std::string::npos);
  SourceFrame frame;
  for (size_t i = 0; i < 4; ++i) {
    ASSERT_TRUE(source->Next(&frame));
    cv::Mat left, right;
    original.LoadImages(i, &left, &right);
    ASSERT_EQ(frame.frame.left.size(), left.size());
    // An identity remap through OpenCV's fixed-point tables: equal up to one gray level.
    EXPECT_LE(MaxDiff(frame.frame.left, left), 1) << "frame " << i;
    EXPECT_LE(MaxDiff(frame.frame.right, right), 1) << "frame " << i;
  }
  EXPECT_FALSE(source->Next(&frame));
}

std::string OpenError(const ParamValues& p, const std::string& location) {
  try {
    PluginInstance<Source> source = MakeLive(p);
    source->Open(location);
    SourceFrame frame;
    source->Next(&frame);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

TEST(LiveSource, ErrorsNameTheProblemAndTheFix) {
  const std::string dir = live_test::ScratchDir("source_errors");
  const std::string seq = live_test::SynthSequence(dir + "/seq", 2);
  ParamValues none;
  EXPECT_NE(OpenError(none, SequenceCamera(seq)).find("calib parameter is required"),
            std::string::npos);
  ParamValues with_calib;
  with_calib.Set("calib", seq + "/calib.yaml");
  EXPECT_NE(OpenError(with_calib, "middle=x").find("expected left=STREAM,right=STREAM"),
            std::string::npos);
  ParamValues no_robot = with_calib;
  no_robot.Set("odometry", std::string("udp:127.0.0.1:5999"));
  EXPECT_NE(OpenError(no_robot, SequenceCamera(seq)).find("needs the robot model"),
            std::string::npos);
  // A calibration for another image size.
  std::string calib = live_test::ReadFile(seq + "/calib.yaml");
  calib.replace(calib.find("width: 160"), 10, "width: 200");
  std::ofstream(dir + "/wrong.yaml") << calib;
  ParamValues wrong;
  wrong.Set("calib", dir + "/wrong.yaml");
  wrong.Set("realtime", false);
  const std::string m = OpenError(wrong, SequenceCamera(seq));
  EXPECT_NE(m.find("delivers 160x120"), std::string::npos) << m;
  EXPECT_NE(m.find("200x120"), std::string::npos) << m;
}

}  // namespace
}  // namespace stereobench
