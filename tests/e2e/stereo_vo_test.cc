// End-to-end: the vision-only stereo-vo pipeline (issue #16) on the KITTI odometry 06 clip (51
// frames, about 60 m), against the official poses/06.txt (camera 0): ATE with SE(3) alignment,
// RPE over 1 frame and the devkit's t_err over 5-50 m, below libviso2's figures on the same frames
// (0.120 m, 0.0144 m, 1.06 %), without wheel odometry. Its fused variant with the simulated
// encoders (the kitti source's realistic model: per-wheel scale error, slip in turns,
// quantisation) beats both the encoders alone and itself without encoders.
#include "tests/e2e/e2e_support.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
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

// Fast turns, low texture and moving cameras on uneven ground (issue #16), on the synthetic
// rough-road scenario: the road-bend street with its KITTI-like optics at 12 m/s (1.2 m a frame,
// 2.9 degrees a frame through a 90-degree bend of radius 23 m), over bumps that move the robot by
// up to 26 cm in height and tilt it by up to 2.8 degrees (1.9 rms), its camera mount shaking by
// 0.1 degree; about 96 m in 82 frames. Vision-only runs use `encoders=0` (the same images, no
// wheel odometry: the constant-velocity prior).
struct SixDof {
  double ate_m = 0, ate_percent = 0, rpe_m = 0, rpe_deg = 0, t_err_percent = 0;
  // From the common start (level ground at the origin, so the first frame's z is up): the rms
  // of the height error and of the angle between the estimated and the true robot z axes.
  double z_rms_m = 0, tilt_rms_deg = 0;
  int frames = 0, invalid = 0;
};

std::map<int64_t, Eigen::Isometry3d> ReadTum(const std::string& path) {
  std::map<int64_t, Eigen::Isometry3d> poses;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream l(line);
    double t, x, y, z, qx, qy, qz, qw;
    if (!(l >> t >> x >> y >> z >> qx >> qy >> qz >> qw)) continue;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
    pose.translation() = Eigen::Vector3d(x, y, z);
    poses[std::llround(t * 1e3)] = pose;  // ms
  }
  return poses;
}

SixDof RunSynthetic(const std::string& pipeline, const std::string& dataset,
                    const std::string& name) {
  SixDof f;
  const std::string out = e2e::FreshOutDir("stereo-vo-" + name);
  const Result r =
      Stereobench("run pipelines/" + pipeline + ".yaml --dataset 'synthetic:" + dataset +
                  "' --out " + out + " --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const Result e = Stereobench("eval --json --gt " + out + "/groundtruth.tum --est " + out +
                               "/trajectory.tum --align se3 --kitti-lengths 5,10,20,30,40,50");
  EXPECT_EQ(e.exit_code, 0) << e.output;
  const size_t start = e.output.find('{');
  if (start == std::string::npos) {
    ADD_FAILURE() << "no JSON from eval: " << e.output;
    return f;
  }
  const YAML::Node j = YAML::Load(e.output.substr(start));
  f.ate_m = j["ate"]["translation_m"]["rmse"].as<double>();
  f.ate_percent = 100.0 * f.ate_m / j["kitti"]["path_length_m"].as<double>();
  f.rpe_m = j["rpe"]["translation_m"]["rmse"].as<double>();
  f.rpe_deg = j["rpe"]["rotation_deg"]["rmse"].as<double>();
  f.t_err_percent = j["kitti"]["t_err_percent"].as<double>();

  const auto gt = ReadTum(out + "/groundtruth.tum");
  const auto est = ReadTum(out + "/trajectory.tum");
  double z2 = 0, tilt2 = 0;
  int n = 0;
  for (const auto& [t, e_pose] : est) {
    const auto g = gt.find(t);
    if (g == gt.end()) continue;
    const double dz = e_pose.translation().z() - g->second.translation().z();
    const double c = std::clamp(e_pose.linear().col(2).dot(g->second.linear().col(2)), -1.0, 1.0);
    const double tilt = std::acos(c) * 180.0 / M_PI;
    z2 += dz * dz;
    tilt2 += tilt * tilt;
    ++n;
  }
  EXPECT_GT(n, 0) << name;
  if (n > 0) {
    f.z_rms_m = std::sqrt(z2 / n);
    f.tilt_rms_deg = std::sqrt(tilt2 / n);
  }

  std::ifstream frames(out + "/frames.csv");
  std::string header, line;
  std::getline(frames, header);
  int column = -1;
  {
    std::stringstream h(header);
    std::string cell;
    for (int i = 0; std::getline(h, cell, ','); ++i) {
      if (cell == "estimate_valid") column = i;
    }
  }
  EXPECT_GE(column, 0) << header;
  while (column >= 0 && std::getline(frames, line)) {
    std::stringstream l(line);
    std::string cell;
    for (int i = 0; i <= column; ++i) std::getline(l, cell, ',');
    if (f.frames++ > 0 && cell != "1") ++f.invalid;
  }
  std::cout << name << ": ATE " << f.ate_m << " m (" << f.ate_percent << " %), RPE " << f.rpe_m
            << " m " << f.rpe_deg << " deg, t_err " << f.t_err_percent << " %, z rms " << f.z_rms_m
            << " m, tilt rms " << f.tilt_rms_deg << " deg, invalid " << f.invalid << "/" << f.frames
            << "\n";
  return f;
}

// stereo-vo without wheel odometry keeps the 6-DoF motion over the bumps: height and tilt, which
// the planar encoder-only dead reckoning misses (it fails the same bounds by far), and within
// a few centimetres over 96 m. Seed 2's bend starts where the constant-velocity prior is 36 px
// off (it lost 87 % of its tracks there before lk_pyramid's retry: ATE 1.54 m). Measured:
// seed 1 ATE 0.021 m, RPE 0.0094 m, t_err 0.26 %, z 0.011 m, tilt 0.09 deg; seed 2 0.025 m,
// 0.0124 m, 0.25 %, 0.008 m, 0.09 deg; encoder-only z 0.136 m, tilt 1.93 deg.
TEST(StereoVo, RoughRoadVisionOnlySixDof) {
  for (const char* seed : {"1", "2"}) {
    const SixDof vo =
        RunSynthetic("stereo-vo", std::string("rough-road?seed=") + seed + "&options=encoders=0",
                     std::string("rough-road-vision-seed") + seed);
    EXPECT_EQ(vo.frames, 82) << seed;
    EXPECT_EQ(vo.invalid, 0) << seed;
    EXPECT_LT(vo.ate_m, 0.06) << seed;
    EXPECT_LT(vo.ate_percent, 0.1) << seed;
    EXPECT_LT(vo.rpe_m, 0.02) << seed;
    EXPECT_LT(vo.rpe_deg, 0.25) << seed;  // the camera shake alone is 0.16 deg a frame
    EXPECT_LT(vo.t_err_percent, 0.5) << seed;
    EXPECT_LT(vo.z_rms_m, 0.04) << seed;
    EXPECT_LT(vo.tilt_rms_deg, 0.3) << seed;
  }
  // A planar estimate fails the 6-DoF bounds: the encoders' dead reckoning (z = 0, no tilt).
  const SixDof planar = RunSynthetic("encoder-only", "rough-road?seed=1", "rough-road-encoders");
  EXPECT_GT(planar.z_rms_m, 0.1);
  EXPECT_GT(planar.tilt_rms_deg, 1.5);
  EXPECT_GT(planar.ate_m, 0.2);
}

// With the simulated encoders (counting the travel along the slopes, with the road-bend's slip
// and scale errors), stereo-vo-ekf beats both the encoders alone and stereo-vo without encoders
// on ATE and RPE. Measured (seed 1): fused 0.015 m / 0.0087 m, vision only 0.021 / 0.0094,
// encoder-only 0.346 / 0.0206. Seed 2 too (0.011 / 0.0067, 0.025 / 0.0124, 0.916 / 0.0111); on
// seed 3 the fused ATE is above vision's (0.040 against 0.032 m; RPE below, 0.0078 against
// 0.0096): the EKF's fixed vision sigmas, set on KITTI, are not tuned here.
TEST(StereoVo, RoughRoadFusionBeatsEncodersAndVision) {
  const SixDof fused = RunSynthetic("stereo-vo-ekf", "rough-road?seed=1", "rough-road-fused");
  const SixDof vision =
      RunSynthetic("stereo-vo", "rough-road?seed=1&options=encoders=0", "rough-road-vision");
  const SixDof encoders = RunSynthetic("encoder-only", "rough-road?seed=1", "rough-road-enc");
  EXPECT_EQ(fused.invalid, 0);
  EXPECT_LT(fused.ate_m, vision.ate_m);
  EXPECT_LT(fused.rpe_m, vision.rpe_m);
  EXPECT_LT(fused.ate_m, encoders.ate_m);
  EXPECT_LT(fused.rpe_m, encoders.rpe_m);
  EXPECT_LT(fused.z_rms_m, 0.04);
  EXPECT_LT(fused.tilt_rms_deg, 0.3);
}

// Low texture: every texture of the rough-road world at 15 % of its contrast (a mixed texture's
// +-100 gray levels become +-15, the floor's tile shades +-4), with the same 1-gray-level image
// noise, vision only. Measured: ATE 0.031 m, RPE 0.0155 m, t_err 0.28 %, z 0.027 m, tilt
// 0.16 deg (at 25 %: 0.031 m, 0.0089 m, 0.26 %; at 10 %: 0.049 m, 0.027 m, 0.53 %, z 0.086 m,
// tilt 0.39 deg; at 10 % before lk_pyramid's retry: ATE 7.9 m, 17 invalid frames).
TEST(StereoVo, RoughRoadLowContrastVisionOnly) {
  const SixDof vo =
      RunSynthetic("stereo-vo", "rough-road?seed=1&options=encoders=0,texture_contrast=0.15",
                   "rough-road-low-contrast");
  EXPECT_EQ(vo.invalid, 0);
  EXPECT_LT(vo.ate_m, 0.06);
  EXPECT_LT(vo.rpe_m, 0.025);
  EXPECT_LT(vo.t_err_percent, 0.5);
  EXPECT_LT(vo.z_rms_m, 0.05);
  EXPECT_LT(vo.tilt_rms_deg, 0.3);
}

// The flat road-bend at 1.2 m a frame (12 m/s; its bend of radius 20 m is then 3.4 degrees a
// frame), vision only. Measured: ATE 0.082 m, RPE 0.0128 m, t_err 0.37 % (without lk_pyramid's
// retry 0.038 m, 0.0113 m, 0.19 %: at the bend's first frame it kept 54 tracks of 600 and 15
// inliers and got through by chance, the retry keeps 295 and 263; the difference is the bend's
// per-frame errors of 3-5 cm in both runs, which here add up instead of cancelling).
TEST(StereoVo, RoadBendAtTwelveMetresPerSecondVisionOnly) {
  const SixDof vo = RunSynthetic(
      "stereo-vo", "road-bend?seed=1&options=encoders=0,speed_m_per_s=12", "road-bend-12");
  EXPECT_EQ(vo.invalid, 0);
  EXPECT_LT(vo.ate_m, 0.12);
  EXPECT_LT(vo.ate_percent, 0.15);
  EXPECT_LT(vo.rpe_m, 0.02);
  EXPECT_LT(vo.t_err_percent, 0.5);
}

}  // namespace
}  // namespace stereobench
