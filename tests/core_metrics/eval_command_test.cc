// `stereobench eval` run as a process on trajectories written to a temporary folder.
#include "stereobench/host/atomic_file.h"
#include "stereobench/host/metrics.h"
#include "stereobench/host/trajectory_io.h"
#include "stereobench/types.h"
#include "tests/common/data_dir.h"
#include "tests/common/run_command.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <string>
#include <sys/wait.h>
#include <vector>

namespace stereobench {
namespace {

using test::DataDir;

using EvalRun = ::stereobench::test::CommandResult;

EvalRun RunEval(const std::string& args) {
  const char* env = std::getenv("STEREOBENCH_BUILD_DIR");
  const std::string build = env && *env ? env : STEREOBENCH_DEFAULT_BUILD_DIR;
  return ::stereobench::test::RunCommand(build + "/bin/stereobench eval " + args);
}

// The number after `"key": ` following the first occurrence of `section`.
double JsonNumber(const std::string& json, const std::string& section, const std::string& key) {
  size_t pos = json.find("\"" + section + "\"");
  if (pos == std::string::npos) return -1e300;
  pos = json.find("\"" + key + "\": ", pos);
  if (pos == std::string::npos) return -1e300;
  return std::strtod(json.c_str() + pos + key.size() + 4, nullptr);
}

// The number after `"key": ` found by walking `path` (keys in order, each searched after the last).
double JsonNumberAt(const std::string& json, std::initializer_list<std::string> path) {
  size_t pos = 0;
  for (const std::string& key : path) {
    pos = json.find("\"" + key + "\": ", pos);
    if (pos == std::string::npos) return -1e300;
    pos += key.size() + 4;
  }
  return std::strtod(json.c_str() + pos, nullptr);
}

// Skips the test when the real data is missing, or fails it when STEREOBENCH_REQUIRE_DATA=1.
#define EVAL_SKIP_WITHOUT(path)                                                \
  do {                                                                         \
    if (!std::ifstream(path).good()) {                                         \
      const char* req = std::getenv("STEREOBENCH_REQUIRE_DATA");               \
      if (req && std::string(req) == "1") FAIL() << "missing data: " << path;  \
      GTEST_SKIP() << "data not found: " << path << " (set STEREOBENCH_DATA)"; \
    }                                                                          \
  } while (0)

std::string KittiPoses06() { return DataDir() + "/kitti-odometry/poses/06.txt"; }

class EvalCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "/sb_eval_" + std::to_string(getpid());
    EnsureWritableDir(dir_);
    // A planar S-curve at 10 Hz.
    for (int i = 0; i < 60; ++i) {
      TimedPose p;
      p.t_ns = 1'000'000'000 + i * 100'000'000LL;
      const double yaw = 0.5 * std::sin(0.1 * i);
      p.pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).matrix();
      p.pose.translation() << 0.5 * i, 2.0 * std::sin(0.1 * i), 0.05 * std::cos(0.2 * i);
      gt_.push_back(p);
    }
    WriteFileAtomic(dir_ + "/gt.tum", FormatTum(gt_));
  }
  void TearDown() override { std::system(("rm -rf '" + dir_ + "'").c_str()); }

  std::string dir_;
  std::vector<TimedPose> gt_;
};

TEST_F(EvalCommand, Sim3JsonRecoversScale) {
  // est = 1.5 x (rigid motion of gt): SE(3) leaves error, Sim(3) removes it with scale 1/1.5.
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 0.1, 1).normalized()).matrix();
  t.translation() << 4, -2, 1;
  std::vector<TimedPose> est = gt_;
  for (TimedPose& p : est) {
    p.pose = t * p.pose;
    p.pose.translation() *= 1.5;
  }
  WriteFileAtomic(dir_ + "/est.kitti", FormatKitti(est));
  // KITTI files carry no time: index x 100 ms, so shift gt to start at 0 via TUM with times.
  std::vector<TimedPose> gt0 = gt_;
  for (TimedPose& p : gt0) p.t_ns -= 1'000'000'000;
  WriteFileAtomic(dir_ + "/gt0.tum", FormatTum(gt0));

  const EvalRun sim3 = RunEval("--gt " + dir_ + "/gt0.tum --est " + dir_ +
                               "/est.kitti --est-format kitti --align sim3 --json");
  ASSERT_EQ(sim3.exit_code, 0) << sim3.output;
  EXPECT_NEAR(JsonNumber(sim3.output, "ate", "scale"), 1.0 / 1.5, 1e-9) << sim3.output;
  EXPECT_NEAR(JsonNumber(sim3.output, "ate", "rmse"), 0.0, 1e-8) << sim3.output;
  EXPECT_NEAR(JsonNumber(sim3.output, "association", "matched"), 60, 0);
  // RPE uses the Sim(3) scale, so it vanishes too.
  EXPECT_NEAR(JsonNumber(sim3.output, "rpe", "rmse"), 0.0, 1e-8) << sim3.output;

  const EvalRun se3 = RunEval("--gt " + dir_ + "/gt0.tum --est " + dir_ + "/est.kitti --json");
  ASSERT_EQ(se3.exit_code, 0) << se3.output;
  EXPECT_GT(JsonNumber(se3.output, "ate", "rmse"), 1.0) << se3.output;
}

TEST_F(EvalCommand, TextReportOnIdenticalTrajectories) {
  const EvalRun r = RunEval("--gt " + dir_ + "/gt.tum --est " + dir_ +
                            "/gt.tum --kitti-lengths 5,10 --kitti-step 5 --rpe-distance 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("60 matched, 0 gt and 0 est unmatched"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("t_err 0.0000 %"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("RPE, delta 2 m along gt"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Per-axis errors"), std::string::npos) << r.output;
  // With the devkit's 100-800 m segments nothing fits the ~31 m path, and it says so.
  const EvalRun d = RunEval("--gt " + dir_ + "/gt.tum --est " + dir_ + "/gt.tum");
  EXPECT_NE(d.output.find("no segment fits"), std::string::npos) << d.output;
}

TEST_F(EvalCommand, UsageAndInputErrors) {
  EXPECT_EQ(RunEval("--gt " + dir_ + "/gt.tum").exit_code, 2);
  EXPECT_EQ(RunEval("--gt a --est b --align affine").exit_code, 2);
  EXPECT_EQ(RunEval("--gt a --est b --max-dt soon").exit_code, 2);
  EXPECT_EQ(RunEval("--gt a --est b --bogus 1").exit_code, 2);
  EXPECT_EQ(RunEval("--gt a --est b --body-frame sideways").exit_code, 2);
  WriteFileAtomic(dir_ + "/bad.tum", "0 0 0 0 0 0 0 1\n0.1 0 0 zero 0 0 0 1\n");
  const EvalRun bad = RunEval("--gt " + dir_ + "/gt.tum --est " + dir_ + "/bad.tum");
  EXPECT_EQ(bad.exit_code, 3) << bad.output;  // ErrorCode::kInput
  EXPECT_NE(bad.output.find("bad.tum:2: column 4 (z)"), std::string::npos) << bad.output;
}

// A pose 1e300 m away squares to inf: the metrics were printed as inf with exit 0.
TEST_F(EvalCommand, RefusesNonFiniteMetricsNamingTheLikelyBadPose) {
  std::vector<TimedPose> est = gt_;
  est[30].pose.translation().x() = 1e300;
  WriteFileAtomic(dir_ + "/huge.tum", FormatTum(est));
  for (const char* options : {"", " --align none", " --json"}) {
    const EvalRun r = RunEval("--gt " + dir_ + "/gt.tum --est " + dir_ + "/huge.tum" + options);
    SCOPED_TRACE(options);
    EXPECT_EQ(r.exit_code, 3) << r.output;  // ErrorCode::kInput
    EXPECT_NE(r.output.find("ATE translation [m] rmse = inf: the metrics are not finite numbers"),
              std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("the pose farthest from its origin is --est " + dir_ +
                            "/huge.tum: pose 31 of 60 (t = 4 s) at (1e+300, "),
              std::string::npos)
        << r.output;
    EXPECT_EQ(r.output.find("rmse\": "), std::string::npos) << r.output;  // nothing printed
  }
  // Large but finite coordinates still evaluate.
  est = gt_;
  est[30].pose.translation().x() = 1e6;
  WriteFileAtomic(dir_ + "/large.tum", FormatTum(est));
  const EvalRun r = RunEval("--gt " + dir_ + "/gt.tum --est " + dir_ + "/large.tum --json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST_F(EvalCommand, RefusesRobotFramePosesAgainstKittiCameraPoses) {
  const std::string cam_path = KittiPoses06();
  EVAL_SKIP_WITHOUT(cam_path);
  // KITTI's poses are world_from_cam0 (z forward, x right, y down). The same drive as robot poses:
  // world_from_robot = A * world_from_cam * cam_from_robot with A = robot_from_cam, the
  // forward-looking mounting (robot x = cam z, y = -cam x, z = -cam y), so that the world too is
  // x forward, z up at the start.
  const Eigen::Isometry3d robot_from_cam = StereoCalibration::ForwardLookingRobotFromCam();
  std::vector<TimedPose> robot = ReadTrajectory(cam_path);
  for (TimedPose& p : robot) p.pose = robot_from_cam * p.pose * robot_from_cam.inverse();
  const std::string robot_path = dir_ + "/06_robot.txt";
  WriteFileAtomic(robot_path, FormatKitti(robot));

  const EvalRun refused = RunEval("--gt " + cam_path + " --est " + robot_path);
  EXPECT_EQ(refused.exit_code, 3) << refused.output;  // ErrorCode::kInput
  for (const std::string& needle : std::vector<std::string>{
           "est travels along +x of its body frame, gt along +z", "--gt " + cam_path,
           "--est " + robot_path, "est is a robot-frame file", "gt camera-frame poses",
           "--allow-frame-mismatch"}) {
    EXPECT_NE(refused.output.find(needle), std::string::npos) << needle << "\n" << refused.output;
  }
  EXPECT_EQ(refused.output.find("ATE,"), std::string::npos) << "no numbers when refusing";

  const EvalRun allowed =
      RunEval("--gt " + cam_path + " --est " + robot_path + " --allow-frame-mismatch --json");
  EXPECT_EQ(allowed.exit_code, 0) << allowed.output;
  EXPECT_NE(allowed.output.find("WARNING: stereobench eval: --est " + robot_path),
            std::string::npos)
      << allowed.output;
  EXPECT_NE(allowed.output.find("\"mismatch\": true"), std::string::npos) << allowed.output;
  // 89 degrees: the car's slight climb and drift tilt both directions off their axes.
  EXPECT_NEAR(JsonNumberAt(allowed.output, {"body_frames", "angle_deg"}), 90.0, 5.0);

  // The official poses against themselves pass, with the check in the JSON.
  const EvalRun same = RunEval("--gt " + cam_path + " --est " + cam_path + " --json");
  ASSERT_EQ(same.exit_code, 0) << same.output;
  EXPECT_EQ(same.output.find("WARNING"), std::string::npos) << same.output;
  EXPECT_NE(same.output.find("\"decidable\": true"), std::string::npos) << same.output;
  EXPECT_NE(same.output.find("\"gt_travels\": \"+z\""), std::string::npos) << same.output;
  EXPECT_NE(same.output.find("\"mismatch\": false"), std::string::npos) << same.output;
  EXPECT_NEAR(JsonNumberAt(same.output, {"body_frames", "angle_deg"}), 0.0, 1e-9);
  EXPECT_GT(JsonNumberAt(same.output, {"body_frames", "gt_path_length_m"}), 50.0);
  // And the robot-frame file against itself too: the check compares bodies, not conventions.
  EXPECT_EQ(RunEval("--gt " + robot_path + " --est " + robot_path).exit_code, 0);
}

TEST_F(EvalCommand, PerAxisTableInRobotAxesForCameraFramePoses) {
  const std::string cam_path = KittiPoses06();
  EVAL_SKIP_WITHOUT(cam_path);
  // est = the official poses with a forward offset of 2 mm x k at pose k, along the camera's
  // initial z (forward): relative to the common start est is d_k ahead of gt, so the robot-axes
  // table shows x (forward) errors d_k, mean 50 mm and max 100 mm over k = 0..50, and no y.
  const std::vector<TimedPose> gt = ReadTrajectory(cam_path);
  ASSERT_EQ(gt.size(), 51u);
  std::vector<TimedPose> est = gt;
  const Eigen::Vector3d forward = gt.front().pose.linear() * Eigen::Vector3d::UnitZ();
  for (size_t k = 0; k < est.size(); ++k) est[k].pose.translation() += 0.002 * k * forward;
  const std::string est_path = dir_ + "/06_ahead.txt";
  WriteFileAtomic(est_path, FormatKitti(est));
  const std::string args = "--gt " + cam_path + " --est " + est_path;

  for (const char* choice : {"", " --body-frame auto", " --body-frame camera"}) {
    const EvalRun r = RunEval(args + choice + " --json");
    ASSERT_EQ(r.exit_code, 0) << choice << "\n" << r.output;
    EXPECT_NEAR(JsonNumberAt(r.output, {"paper_axis", "x", "average_mm"}), 50.0, 1e-6) << choice;
    EXPECT_NEAR(JsonNumberAt(r.output, {"paper_axis", "x", "max_abs_mm"}), 100.0, 1e-6) << choice;
    EXPECT_NEAR(JsonNumberAt(r.output, {"paper_axis", "y", "max_abs_mm"}), 0.0, 1e-6) << choice;
    EXPECT_NE(r.output.find("\"body_frame\": \"camera\""), std::string::npos) << r.output;
  }
  const EvalRun text = RunEval(args);
  ASSERT_EQ(text.exit_code, 0) << text.output;
  EXPECT_NE(text.output.find("in robot ground-plane axes (x forward, y left); files' body frame: "
                             "camera (auto: gt travels along +z)"),
            std::string::npos)
      << text.output;
  // Taken as robot frames the forward error would be invisible: the camera's x and y show none.
  const EvalRun robot = RunEval(args + " --body-frame robot --json");
  ASSERT_EQ(robot.exit_code, 0) << robot.output;
  EXPECT_NEAR(JsonNumberAt(robot.output, {"paper_axis", "x", "max_abs_mm"}), 0.0, 1e-6);
}

TEST_F(EvalCommand, PerAxisTableOnRobotFramesIsUnchanged) {
  // The S-curve is a robot-frame drive (forward is +x): auto picks robot, and the table is
  // ComputePaperAxisErrors' as it was before body frames existed (identity rotation).
  std::vector<TimedPose> est = gt_;
  for (size_t k = 0; k < est.size(); ++k) {
    est[k].pose.translation() += Eigen::Vector3d(0.003 * k, -0.001 * k * (k % 3), 0.0);
  }
  WriteFileAtomic(dir_ + "/est.tum", FormatTum(est));
  const PaperAxisErrors expected = ComputePaperAxisErrors(gt_, est);
  for (const char* choice : {"", " --body-frame robot"}) {
    const EvalRun r =
        RunEval("--gt " + dir_ + "/gt.tum --est " + dir_ + "/est.tum --json" + choice);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("\"body_frame\": \"robot\""), std::string::npos) << r.output;
    for (const auto& [axis, stats] :
         {std::pair<const char*, const AxisErrorStats&>{"x", expected.x},
          std::pair<const char*, const AxisErrorStats&>{"y", expected.y}}) {
      EXPECT_NEAR(JsonNumberAt(r.output, {"paper_axis", axis, "average_mm"}), stats.average_mm,
                  1e-6 * std::fabs(stats.average_mm))
          << axis << choice;
      EXPECT_NEAR(JsonNumberAt(r.output, {"paper_axis", axis, "rmse_mm"}), stats.rmse_mm,
                  1e-6 * stats.rmse_mm)
          << axis << choice;
    }
  }
  const EvalRun text = RunEval("--gt " + dir_ + "/gt.tum --est " + dir_ + "/est.tum");
  EXPECT_NE(text.output.find("files' body frame: robot (auto: gt travels along +x)"),
            std::string::npos)
      << text.output;
}

}  // namespace
}  // namespace stereobench
