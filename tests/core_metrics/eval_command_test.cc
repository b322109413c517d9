// `stereobench eval` run as a process on trajectories written to a temporary folder.
#include "stereobench/host/atomic_file.h"
#include "stereobench/host/trajectory_io.h"
#include "tests/common/run_command.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/wait.h>
#include <vector>

namespace stereobench {
namespace {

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
  WriteFileAtomic(dir_ + "/bad.tum", "0 0 0 0 0 0 0 1\n0.1 0 0 zero 0 0 0 1\n");
  const EvalRun bad = RunEval("--gt " + dir_ + "/gt.tum --est " + dir_ + "/bad.tum");
  EXPECT_EQ(bad.exit_code, 3) << bad.output;  // ErrorCode::kInput
  EXPECT_NE(bad.output.find("bad.tum:2: column 4 (z)"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace stereobench
