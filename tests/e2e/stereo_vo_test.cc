// End-to-end: the vision-only stereo-vo pipeline (issue #16) on the KITTI odometry 06 clip (51
// frames, about 60 m), against the official poses/06.txt (camera 0): ATE with SE(3) alignment,
// RPE over 1 frame and the devkit's t_err over 5-50 m, below libviso2's figures on the same frames
// (0.120 m, 0.0144 m, 1.06 %), without wheel odometry. Its fused variant with the simulated
// encoders (the kitti source's realistic model: per-wheel scale error, slip in turns,
// quantisation) beats both the encoders alone and itself without encoders.
#include "tests/e2e/e2e_support.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace stereobench {
namespace {

namespace fs = std::filesystem;

using e2e::DataDir;
using e2e::RequireData;
using e2e::Result;
using e2e::Stereobench;

struct Figures {
  double ate_m = 0, rpe_m = 0, t_err_percent = 0;
};

// Runs `pipeline` on KITTI 06 (with or without the simulated encoders) and evaluates its
// trajectory.kitti against the official poses.
Figures RunAndEval(const std::string& pipeline, bool encoders) {
  const std::string seq = DataDir() + "/kitti-odometry/sequences/06";
  const std::string out =
      e2e::FreshOutDir("stereo-vo-" + pipeline + (encoders ? "-fused" : "-vision"));
  const Result r =
      Stereobench("run pipelines/" + pipeline + ".yaml --dataset 'kitti:" + seq +
                  (encoders ? "'" : "?simulate_encoders=false'") + " --out " + out + " --quiet");
  EXPECT_EQ(r.exit_code, 0) << pipeline << ": " << r.output;
  const Result e =
      Stereobench("eval --json --gt " + DataDir() + "/kitti-odometry/poses/06.txt --est " + out +
                  "/trajectory.kitti --align se3 --kitti-lengths 5,10,20,30,40,50");
  EXPECT_EQ(e.exit_code, 0) << e.output;
  const size_t start = e.output.find('{');
  Figures f;
  if (start == std::string::npos) {
    ADD_FAILURE() << "no JSON from eval: " << e.output;
    return f;
  }
  const YAML::Node j = YAML::Load(e.output.substr(start));
  f.ate_m = j["ate"]["translation_m"]["rmse"].as<double>();
  f.rpe_m = j["rpe"]["translation_m"]["rmse"].as<double>();
  f.t_err_percent = j["kitti"]["t_err_percent"].as<double>();
  return f;
}

// Measured (this machine, gcc 12, Release): stereo-vo vision only ATE 0.0394 m, RPE 0.0090 m,
// t_err 0.83 %; stereo-vo-ekf fused 0.0266 m, 0.0084 m; encoder-only 0.392 m, 0.0368 m.
TEST(StereoVo, KittiVisionOnlyBeatsLibviso2AndFusionBeatsBoth) {
  const std::string seq = DataDir() + "/kitti-odometry/sequences/06";
  if (!fs::exists(seq + "/calib.txt")) {
    if (RequireData()) FAIL() << "missing " << seq;
    GTEST_SKIP() << seq << " not found (set STEREOBENCH_DATA)";
  }
  const Figures vision = RunAndEval("stereo-vo", false);
  EXPECT_LT(vision.ate_m, 0.05);
  EXPECT_LT(vision.rpe_m, 0.010);
  EXPECT_LT(vision.t_err_percent, 0.9);

  const Figures fused = RunAndEval("stereo-vo-ekf", true);
  const Figures encoders = RunAndEval("encoder-only", true);
  EXPECT_LT(fused.ate_m, vision.ate_m);
  EXPECT_LT(fused.rpe_m, vision.rpe_m);
  EXPECT_LT(fused.ate_m, encoders.ate_m);
  EXPECT_LT(fused.rpe_m, encoders.rpe_m);
}

// Beyond the clip (issue #16: not tuned to it): the synthetic road-bend scenario, KITTI-like
// optics (1241x376, f 718 px, baseline 0.54 m) at 10 m/s through a 90-degree bend of radius 20 m
// (2.9 degrees a frame), about 91 m in 93 frames, against the generator's exact ground truth. The
// synthetic source always has encoders, so the tracker and the estimator get the odometry prior;
// the pose is the vision estimate's (dead_reckoning: source auto). Every frame's estimate is
// valid and the trajectory stays within 0.2 m (measured: ATE 0.107 m, t_err 0.60 %; encoder-only
// 0.309 m, first-slice 0.305 m).
TEST(StereoVo, RoadBendAtRoadSpeed) {
  const std::string out = e2e::FreshOutDir("stereo-vo-road-bend");
  const Result r = Stereobench(
      "run pipelines/stereo-vo.yaml --dataset 'synthetic:road-bend?seed=1'"
      " --out " +
      out + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Result e = Stereobench("eval --json --gt " + out + "/groundtruth.tum --est " + out +
                               "/trajectory.tum --align se3 --kitti-lengths 5,10,20,30,40,50");
  ASSERT_EQ(e.exit_code, 0) << e.output;
  const YAML::Node j = YAML::Load(e.output.substr(e.output.find('{')));
  EXPECT_LT(j["ate"]["translation_m"]["rmse"].as<double>(), 0.2);
  EXPECT_LT(j["kitti"]["t_err_percent"].as<double>(), 1.0);
  std::ifstream frames(out + "/frames.csv");
  std::string header, line;
  std::getline(frames, header);
  int column = 0;
  {
    std::stringstream h(header);
    std::string name;
    for (int i = 0; std::getline(h, name, ','); ++i) {
      if (name == "estimate_valid") column = i;
    }
  }
  ASSERT_GT(column, 0) << header;
  int rows = 0, invalid = 0;
  while (std::getline(frames, line)) {
    std::stringstream l(line);
    std::string cell;
    for (int i = 0; i <= column; ++i) std::getline(l, cell, ',');
    if (rows++ > 0 && cell != "1") ++invalid;
  }
  EXPECT_EQ(rows, 93);
  EXPECT_EQ(invalid, 0);
}

}  // namespace
}  // namespace stereobench
