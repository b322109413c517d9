// End-to-end: `stereobench run` on a synthetic sequence, through the real program and plugins.
#include "stereobench/host/metrics.h"
#include "stereobench/host/trajectory_io.h"
#include "stereobench/text_table.h"
#include "tests/e2e/e2e_support.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace stereobench {
namespace {

namespace fs = std::filesystem;

using e2e::DataDir;
using e2e::RequireData;
using e2e::Result;
using e2e::Shell;
using e2e::Stereobench;

std::string OutDir(const std::string& name) { return e2e::FreshOutDir(name); }

// `stereobench run pipelines/PIPELINE.yaml --dataset DATASET --out OUT --quiet`.
Result RunPipeline(const std::string& pipeline, const std::string& dataset,
                   const std::string& out) {
  return Stereobench("run pipelines/" + pipeline + ".yaml --dataset " + dataset + " --out " + out +
                     " --quiet");
}

// 60 frames of the `straight` scenario at 640x480: the robot drives 2.4 m along a textured room.
constexpr const char* kDataset = "'synthetic:straight?seed=1&frames=60'";

TEST(EndToEnd, FirstSliceTracksTheStraightRun) {
  const std::string out = OutDir("first-slice");
  const Result r = Stereobench("run pipelines/first-slice.yaml --dataset " + std::string(kDataset) +
                               " --out " + out + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("ATE        RMSE"), std::string::npos) << r.output;

  const auto gt = ReadTrajectory(out + "/groundtruth.tum");
  const auto est = ReadTrajectory(out + "/trajectory.tum");
  ASSERT_EQ(gt.size(), 60u);
  ASSERT_EQ(est.size(), 60u);
  const double path_m = PathDistances([&] {
                          std::vector<Eigen::Isometry3d> p;
                          for (const TimedPose& t : gt) p.push_back(t.pose);
                          return p;
                        }())
                            .back();
  ASSERT_GT(path_m, 2.0);

  // Bound: 0.015 m SE(3)-aligned translation RMSE over a 2.4 m run (0.6 % of the path). An
  // estimator that returns no motion leaves the estimate at the start (RMSE = path/sqrt(12) =
  // 0.69 m); a sign error in the camera-to-robot conversion turns the forward motion sideways or
  // backwards, far beyond the bound; a 3 % scale error gives about 0.02 m; the encoders alone
  // (4 % scale error, 2 % slip) reach 0.019 m. The first slice reaches about 0.004 m here, so the
  // bound leaves it a margin of almost 4.
  const AteResult ate = ComputeAte(gt, est, AteOptions{});
  EXPECT_LT(ate.translation_m.rmse, 0.015) << r.output;
  // Without any alignment beyond the common start, the end point is within 5 % of the path.
  const Eigen::Vector3d end_error = gt.back().pose.translation() - est.back().pose.translation();
  EXPECT_LT(end_error.norm(), 0.05 * path_m);

  // The vision estimate was used on (nearly) every frame: this is not the encoders in disguise.
  const std::vector<double> used = ReadCsvColumn(out + "/frames.csv", "vision_used");
  ASSERT_EQ(used.size(), 60u);
  int vision_used = 0;
  for (double u : used) vision_used += u == 1 ? 1 : 0;
  EXPECT_GE(vision_used, 55);
}

// `bench --json` printed names by hand: a pipeline name with a quote and a backslash gave JSON
// that no parser reads. Every field parses, and the name comes back as written.
TEST(EndToEnd, BenchJsonIsValidForAnyPipelineName) {
  const std::string dir = OutDir("bench-json");
  fs::create_directories(dir);
  const std::string name = "q\"uote\\d";
  const std::string pipeline = dir + "/p.yaml";
  {
    std::ofstream f(pipeline);
    f << "name: 'q\"uote\\d'\nfusion: { plugin: dead_reckoning, source: encoders }\n";
  }
  const Result r = Stereobench("bench " + pipeline + " --dataset " + std::string(kDataset) +
                               " --max-frames 5 --out " + dir + "/runs --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const size_t open = r.output.find('{'), close = r.output.rfind('}');
  ASSERT_NE(open, std::string::npos) << r.output;
  YAML::Node j;  // JSON is YAML
  ASSERT_NO_THROW(j = YAML::Load(r.output.substr(open, close - open + 1))) << r.output;
  EXPECT_EQ(j["pipeline"].as<std::string>(), name);
  EXPECT_EQ(j["frames"].as<int>(), 5);
  EXPECT_GT(j["stages_ms"]["fusion"]["median"].as<double>(), -1.0);
  EXPECT_FALSE(j["cpu"].as<std::string>().empty());
}

TEST(EndToEnd, RunFolderIsCompleteAndDescribesTheRun) {
  const std::string out = OutDir("manifest");
  const Result r = Stereobench("run pipelines/first-slice.yaml --dataset " + std::string(kDataset) +
                               " --out " + out + " --quiet --max-frames 5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"manifest.yaml", "trajectory.tum", "trajectory.kitti", "groundtruth.tum",
                        "frames.csv", "map_points.csv"}) {
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  }
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  }
  const YAML::Node m = YAML::LoadFile(out + "/manifest.yaml");
  // Every effective parameter, defaults included, is echoed.
  EXPECT_EQ(m["pipeline"]["detector"]["plugin"].as<std::string>(), "shi_tomasi");
  EXPECT_EQ(m["pipeline"]["detector"]["max_features"].as<int>(), 400);
  EXPECT_TRUE(m["pipeline"]["detector"]["window_px"].IsDefined());
  EXPECT_EQ(m["pipeline"]["stereo"][0]["plugin"].as<std::string>(), "block_matching");
  EXPECT_EQ(m["dataset"]["source_parameters"]["seed"].as<int>(), 1);
  EXPECT_EQ(m["plugins"].size(), 6u);
  EXPECT_TRUE(m["stereobench"]["git_revision"].IsDefined());
  EXPECT_TRUE(m["cpu"].IsDefined());
  EXPECT_EQ(m["result"]["frames"].as<int>(), 5);
  EXPECT_EQ(ReadTrajectory(out + "/trajectory.kitti", TrajectoryFormat::kKitti).size(), 5u);
}

TEST(EndToEnd, EncoderOnlyIsWorseThanVisionOnTheSlippingRun) {
  // seed 1 has a 2 % slip on the right wheel and a 4 % scale error: dead reckoning drifts.
  const std::string vision = OutDir("vision");
  const std::string encoders = OutDir("encoders");
  ASSERT_EQ(Stereobench("run pipelines/first-slice.yaml --dataset " + std::string(kDataset) +
                        " --out " + vision + " --quiet")
                .exit_code,
            0);
  ASSERT_EQ(Stereobench("run pipelines/encoder-only.yaml --dataset " + std::string(kDataset) +
                        " --out " + encoders + " --quiet")
                .exit_code,
            0);
  AteOptions first;
  first.alignment = Alignment::kFirstPose;
  const auto gt = ReadTrajectory(vision + "/groundtruth.tum");
  const double e_vision =
      ComputeAte(gt, ReadTrajectory(vision + "/trajectory.tum"), first).translation_m.rmse;
  const double e_encoders =
      ComputeAte(gt, ReadTrajectory(encoders + "/trajectory.tum"), first).translation_m.rmse;
  EXPECT_LT(e_vision, e_encoders);
}

// Mean of a frames.csv column.
double ColumnMean(const std::string& frames_csv, const std::string& column) {
  const std::vector<double> v = ReadCsvColumn(frames_csv, column);
  double sum = 0;
  for (double x : v) sum += x;
  return v.empty() ? 0 : sum / v.size();
}

// The feature-map paper's claims on its kind of experiment: the robot drives straight 2 m
// (50 frames) with the paper's encoder faults (over-counting by 14-23 % on seeds 1-3, a few mm
// across); three seeds are three experiments. The kim pipelines are the paper's model (ICP
// against the map from the fused pose, the absolute position in the EKF).
TEST(EndToEnd, FeatureMapPaperRelationsOnStraightRuns) {
  double enc_sum = 0, fm_sum = 0, prop_sum = 0;
  for (int seed : {1, 2, 3}) {
    const std::string spec = "'synthetic:straight?seed=" + std::to_string(seed) + "&frames=50'";
    std::map<std::string, std::string> dirs;
    for (const char* p : {"encoder-only", "kim-feature-matching", "kim-proposed"}) {
      dirs[p] = OutDir(std::string("paper-") + p + "-" + std::to_string(seed));
      const Result r = RunPipeline(p, spec, dirs[p]);
      ASSERT_EQ(r.exit_code, 0) << p << "\n" << r.output;
    }
    // Recovering unmatched features by block matching keeps far more stereo points. The paper
    // reports 6-7x on its indoor scenes. Its feature matching (descriptor matching over the whole
    // image, then the same-row condition: row_descriptor's `search: global`) keeps about half of
    // the 3200 ORB features here (1591-1693 a frame), the proposed chain 2992-3111 (1.8-1.9x); on
    // KITTI 06 it keeps a quarter and the ratio passes 3x (FeatureMapPaperRelationsOnKitti06).
    // Why, and that the recovered points are right (against the rendered depth):
    // FeatureMapPaperStereo.BlockMatchingRecoversCorrectPointsOnStraightRuns.
    const double fm = ColumnMean(dirs["kim-feature-matching"] + "/frames.csv", "matched");
    const double prop = ColumnMean(dirs["kim-proposed"] + "/frames.csv", "matched");
    EXPECT_GT(fm, 300) << "seed " << seed;
    EXPECT_GT(prop, 1.5 * fm) << "seed " << seed;

    // Position error without alignment beyond the common start (the paper's protocol).
    AteOptions first;
    first.alignment = Alignment::kFirstPose;
    const auto gt = ReadTrajectory(dirs["encoder-only"] + "/groundtruth.tum");
    auto rmse = [&](const std::string& p) {
      return ComputeAte(gt, ReadTrajectory(dirs[p] + "/trajectory.tum"), first).translation_m.rmse;
    };
    const double e_fm = rmse("kim-feature-matching"), e_prop = rmse("kim-proposed");
    const double e_enc = rmse("encoder-only");
    std::printf(
        "seed %d: encoder %.4f, feature matching %.4f, proposed %.4f m; matched %.0f, %.0f\n", seed,
        e_enc, e_fm, e_prop, fm, prop);
    // Fusing vision beats the encoders alone on every experiment (measured 0.013-0.026 m against
    // 0.18-0.26 m): the map corrects the encoders' over-counting. The paper's second claim, the
    // proposed method no worse than feature matching on any experiment, does not hold on seed 1
    // (measured 0.0164 against 0.0132 m; seeds 2 and 3: 0.0117 against 0.0137, 0.0228 against
    // 0.0257 m); over all three it holds. This test checked it per seed while the EKF took the
    // translation from the encoders (relative increments, vision sigma 0.08 m), where both
    // vision variants equalled the encoders to a few mm; with the paper's measurement model
    // (absolute position against the map) the seed-1 result refutes the per-experiment claim,
    // which the README reports, and the test keeps the claim that holds: over the seeds.
    EXPECT_LT(e_prop, e_enc) << "seed " << seed;
    EXPECT_LT(e_fm, e_enc) << "seed " << seed;
    enc_sum += e_enc;
    fm_sum += e_fm;
    prop_sum += e_prop;
  }
  EXPECT_LT(prop_sum, fm_sum);
  EXPECT_LT(fm_sum, enc_sum);
}

// The whole file; empty when it cannot be read.
std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string WriteFile(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(text.c_str(), f);
  std::fclose(f);
  return path;
}

TEST(EndToEnd, NumericallyBrokenEstimatesAreRefusedAndCounted) {
  // Every estimate claims to be valid, but each is broken: a NaN pose, a singular covariance or
  // an infinite one. The host refuses them all, dead reckoning falls back to the encoders, and
  // the trajectory equals the encoder-only one.
  const std::string dir = OutDir("nan-estimator");
  const std::string pipeline = WriteFile(dir + "/nan.yaml",
                                         "name: nan-estimator\n"
                                         "detector: { plugin: shi_tomasi, max_features: 50 }\n"
                                         "stereo: { plugin: block_matching }\n"
                                         "estimator: { plugin: test_nan_estimator }\n"
                                         "fusion: { plugin: dead_reckoning, source: auto }\n");
  const std::string spec = "'synthetic:straight?seed=1&frames=12&width=320&height=240'";
  const std::string plugins = " --plugin-path " SB_BINARY_DIR "/tests/plugins/faulty";
  ASSERT_EQ(Stereobench("run " + pipeline + " --dataset " + spec + " --out " + dir + "/run" +
                        plugins + " --quiet")
                .exit_code,
            0);
  ASSERT_EQ(Stereobench("run pipelines/encoder-only.yaml --dataset " + spec + " --out " + dir +
                        "/enc --quiet")
                .exit_code,
            0);
  const std::vector<double> rejected = ReadCsvColumn(dir + "/run/frames.csv", "estimate_rejected");
  const std::vector<double> used = ReadCsvColumn(dir + "/run/frames.csv", "vision_used");
  ASSERT_EQ(rejected.size(), 12u);
  EXPECT_EQ(rejected[0], 0);  // the first frame has no motion to estimate
  for (size_t i = 1; i < rejected.size(); ++i) {
    EXPECT_EQ(rejected[i], 1) << "frame " << i;
    EXPECT_EQ(used[i], 0) << "frame " << i;
  }
  const auto est = ReadTrajectory(dir + "/run/trajectory.tum");
  const auto enc = ReadTrajectory(dir + "/enc/trajectory.tum");
  ASSERT_EQ(est.size(), enc.size());
  for (size_t i = 0; i < est.size(); ++i) {
    EXPECT_TRUE(est[i].pose.matrix().allFinite());
    EXPECT_LT((est[i].pose.translation() - enc[i].pose.translation()).norm(), 1e-9) << i;
  }
}

TEST(EndToEnd, NonFinitePoseFromFusionFallsBackToOdometry) {
  const std::string dir = OutDir("nan-fusion");
  const std::string pipeline =
      WriteFile(dir + "/nan.yaml", "name: nan-fusion\nfusion: { plugin: test_nan_fusion }\n");
  const Result r = Stereobench(
      "run " + pipeline + " --dataset 'synthetic:straight?seed=1&frames=8&width=320&height=240'" +
      " --out " + dir + "/run --plugin-path " SB_BINARY_DIR "/tests/plugins/faulty --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<double> fallback = ReadCsvColumn(dir + "/run/frames.csv", "fusion_fallback");
  ASSERT_EQ(fallback.size(), 8u);
  for (size_t i = 0; i < fallback.size(); ++i) EXPECT_EQ(fallback[i], i == 3 ? 1 : 0) << i;
  const auto est = ReadTrajectory(dir + "/run/trajectory.tum");
  ASSERT_EQ(est.size(), 8u);
  for (const TimedPose& p : est) EXPECT_TRUE(p.pose.matrix().allFinite());
  // Frame 3 is frame 2's pose (the identity) moved by the encoders' increment: forward.
  EXPECT_GT(est[3].pose.translation().x(), 0.01);
}

// The right image's detection on a thread of its own (the default) gives what detecting both
// images on the processing thread gives: the same trajectory, map and per-frame counts.
TEST(EndToEnd, RightDetectionThreadChangesNoResult) {
  for (const char* pipeline : {"kim-proposed", "thesis-klt"}) {
    std::map<int, std::string> dirs;
    for (int threads : {1, 2}) {
      dirs[threads] = OutDir(std::string("detect-threads-") + pipeline + std::to_string(threads));
      const Result r = Stereobench(std::string("run pipelines/") + pipeline + ".yaml --dataset " +
                                   kDataset + " --out " + dirs[threads] + " --quiet" +
                                   " --detect-threads " + std::to_string(threads));
      ASSERT_EQ(r.exit_code, 0) << r.output;
    }
    for (const char* file : {"trajectory.tum", "map_points.csv"}) {
      const std::string ta = ReadFile(dirs[1] + "/" + file);
      EXPECT_FALSE(ta.empty()) << pipeline << " " << file;
      EXPECT_EQ(ta, ReadFile(dirs[2] + "/" + file)) << pipeline << " " << file;
    }
    for (const char* column : {"detected", "matched", "points", "estimate_inliers"}) {
      EXPECT_EQ(ReadCsvColumn(dirs[1] + "/frames.csv", column),
                ReadCsvColumn(dirs[2] + "/frames.csv", column))
          << pipeline << " " << column;
    }
  }
  EXPECT_EQ(Stereobench("run pipelines/kim-proposed.yaml --dataset " + std::string(kDataset) +
                        " --out " + OutDir("detect-threads-bad") + " --detect-threads 3")
                .exit_code,
            2);
}

// A detector that fails on the right image, on the right detection's own thread: the run stops
// with the message that names the stage, plugin and frame (exit 4), as on the processing thread;
// a hang there is caught by --frame-timeout (exit 7) and named the same way, not as the tracker
// that ran last on the processing thread.
TEST(EndToEnd, RightDetectionThreadReportsItsPluginsFailure) {
  const std::string spec = "'synthetic:straight?seed=1&frames=8&width=320&height=240'";
  const std::string plugins = " --plugin-path " SB_BINARY_DIR "/tests/plugins/faulty";
  for (const char* fail : {"throw", "sleep"}) {
    for (int threads : {1, 2}) {
      const std::string dir =
          OutDir(std::string("faulty-detector-") + fail + std::to_string(threads));
      // Instance 2 is the right image's detector when it has its own thread; with one thread the
      // one instance detects both images, left then right: its call 7 is frame 3's right image.
      const std::string pipeline = WriteFile(
          dir + "/p.yaml", std::string("name: faulty-detector\n"
                                       "detector: { plugin: test_faulty_detector, fail: ") +
                               fail + ", fail_instance: " + (threads == 2 ? "2" : "1") +
                               ", at_call: " + (threads == 2 ? "3" : "7") +
                               " }\n"
                               "tracker: { plugin: lk_pyramid }\n"
                               "stereo: { plugin: epipolar_predicted }\n"
                               "fusion: { plugin: dead_reckoning, source: auto }\n");
      const Result r = Stereobench("run " + pipeline + " --dataset " + spec + " --out " + dir +
                                   "/run" + plugins + " --quiet --frame-timeout 2" +
                                   " --detect-threads " + std::to_string(threads));
      SCOPED_TRACE(std::string(fail) + ", detect threads " + std::to_string(threads));
      if (std::string(fail) == "throw") {
        EXPECT_EQ(r.exit_code, 4) << r.output;
        EXPECT_NE(r.output.find("detector plugin 'test_faulty_detector' failed at frame 3: "
                                "thrown on purpose by instance " +
                                std::string(threads == 2 ? "2" : "1")),
                  std::string::npos)
            << r.output;
      } else {
        EXPECT_EQ(r.exit_code, 7) << r.output;
        EXPECT_NE(r.output.find("frame 3 ran past the 2 s frame limit (--frame-timeout) in "
                                "detector plugin 'test_faulty_detector'"),
                  std::string::npos)
            << r.output;
      }
      EXPECT_FALSE(fs::exists(dir + "/run/manifest.yaml"));
    }
  }
}

// KITTI 06 from the shared data, or an empty string when it is absent (the caller skips, or
// fails when STEREOBENCH_REQUIRE_DATA=1).
std::string Kitti06() {
  const std::string seq = DataDir() + "/kitti-odometry/sequences/06";
  return fs::exists(seq + "/calib.txt") ? seq : std::string();
}

#define SB_REQUIRE_KITTI06(seq)                                                            \
  const std::string seq = Kitti06();                                                       \
  if (seq.empty()) {                                                                       \
    if (RequireData()) FAIL() << "missing KITTI 06";                                       \
    GTEST_SKIP() << "KITTI 06 not found under " << DataDir() << " (set STEREOBENCH_DATA)"; \
  }

TEST(EndToEnd, FirstSliceOnKitti06) {
  SB_REQUIRE_KITTI06(seq);
  const std::string out = OutDir("kitti06");
  const Result r = Stereobench("run pipelines/first-slice.yaml --dataset kitti:" + seq + " --out " +
                               out + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The odometry is simulated from the ground truth, and the run says so.
  EXPECT_NE(r.output.find("simulated from ground truth"), std::string::npos) << r.output;
  const auto gt = ReadTrajectory(out + "/groundtruth.tum");
  const auto est = ReadTrajectory(out + "/trajectory.tum");
  ASSERT_EQ(gt.size(), 51u);
  // Bound: 0.40 m SE(3)-aligned RMSE over the clip's ~60 m of driving (0.7 % of the path). A
  // vision estimate stuck at no motion leaves an error of ~17 m (path / sqrt(12)); a 2 % scale
  // error about 0.35 m. The first slice reaches about 0.15 m on these frames.
  const AteResult ate = ComputeAte(gt, est, AteOptions{});
  EXPECT_LT(ate.translation_m.rmse, 0.40) << r.output;
}

// The fast pipeline (issue: ATE <= 0.12 m on these 51 frames) must also beat the encoders it
// fuses: encoder-only reaches 0.11 m (ticks simulated from the ground truth with 1 % noise and
// no systematic fault: encoder_faults=none, the simulation this bound was set with), the fast
// pipeline 0.04 m. A fusion that ignored vision would equal encoder-only; a broken vision
// estimate fused with a wrong covariance drifts well above it (orb-pnp-ekf: 0.16 m). With the
// default, realistic encoders (2 % scale error, turn slip) encoder-only is at 0.39 m and the
// EKF pipelines stay near it (0.34-0.38 m) while vision alone reaches 0.16-0.30 m: the filter's
// random-walk wheel model cannot remove a systematic scale error (the README's KITTI table).
TEST(EndToEnd, FastPipelineBeatsTheEncodersOnKitti06) {
  SB_REQUIRE_KITTI06(seq);
  std::map<std::string, double> rmse;
  for (const char* pipeline : {"encoder-only", "orb-bm-rigid-ekf"}) {
    const std::string out = OutDir(std::string("kitti06-") + pipeline);
    const Result r = RunPipeline(
        pipeline, "'kitti:" + seq + "?encoder_faults=none&encoder_noise_per_m=0.01'", out);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto gt = ReadTrajectory(out + "/groundtruth.tum");
    const auto est = ReadTrajectory(out + "/trajectory.tum");
    ASSERT_EQ(est.size(), 51u);
    rmse[pipeline] = ComputeAte(gt, est, AteOptions{}).translation_m.rmse;
  }
  EXPECT_LT(rmse["orb-bm-rigid-ekf"], 0.12);
  EXPECT_LT(rmse["orb-bm-rigid-ekf"], 0.8 * rmse["encoder-only"]);
}

// The thesis's experiment on the synthetic lab wall (its optics on a fixed rig, its Table 2
// odometry): the robot starts about 7 m from the wall and drives toward it in 1 m steps. KLT
// stereo with the thesis's parameters is within 15 cm of the true location at every stop
// (measured 0.9, 7.4, 12.4, 14.0 cm) and its first step is right (1.009 m of 1.000).
TEST(EndToEnd, ThesisKltOnTheLabWall) {
  const std::string out = OutDir("thesis-lab-wall");
  const Result r = RunPipeline("thesis-klt", "synthetic:lab-wall", out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto gt = ReadTrajectory(out + "/groundtruth.tum");
  const auto est = ReadTrajectory(out + "/trajectory.tum");
  ASSERT_EQ(est.size(), 5u);
  AteOptions first;
  first.alignment = Alignment::kFirstPose;
  const AteResult ate = ComputeAte(gt, est, first);
  EXPECT_LT(ate.translation_m.max, 0.15);
  EXPECT_NEAR((est[1].pose.translation() - est[0].pose.translation()).norm(), 1.0, 0.05);
}

// The cells of the markdown table under "## <title>" in report.md: one vector per row (row-group
// rows, "**...**", left out), the header first.
std::vector<std::vector<std::string>> MarkdownTable(const std::string& md,
                                                    const std::string& title) {
  std::vector<std::vector<std::string>> rows;
  const size_t at = md.find("## " + title + "\n");
  if (at == std::string::npos) return rows;
  std::istringstream in(md.substr(at));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    if (line.empty()) {
      if (rows.empty()) continue;
      break;
    }
    if (line[0] != '|' || line.find("---") != std::string::npos || line.find("| **") == 0) continue;
    std::vector<std::string> cells;
    std::istringstream ls(line.substr(1));
    for (std::string cell; std::getline(ls, cell, '|');) {
      const size_t b = cell.find_first_not_of(' '), e = cell.find_last_not_of(' ');
      cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
    }
    rows.push_back(cells);
  }
  return rows;
}

// `stereobench compare pipelines/experiments/thesis-lab-wall.yaml` prints the thesis's tables in
// its layouts beside its own values, for the faithful KLT and the stronger tracker, and the
// thesis's relations are checked on them:
//  - input condition: the odometry is off the true location by the thesis's own odometry errors
//    (Table 2 against Table 1: 7.2, 11.7, 22.2, 41.0 cm), within 1 cm;
//  - the thesis's claim, "localization performance improves on that achieved using odometry
//    alone": the faithful KLT's error is below the odometry's at every location (measured 0.9,
//    7.4, 12.4, 14.0 cm against 7.2, 11.7, 22.2, 40.8);
//  - Table 4 is frames.csv's: Found = tracked + replaced, right detections; Used = the gate's
//    survivors, "-" where no estimate was made; Table 3 lists the first frame's features of
//    feature_truth.csv.
TEST(EndToEnd, ThesisLabWallTablesBesideTheThesis) {
  const std::string dir = OutDir("thesis-compare");
  // The shipped experiment without its renders (seconds of CI time), pipelines made absolute.
  std::string yaml = ReadFile(SB_SOURCE_DIR "/pipelines/experiments/thesis-lab-wall.yaml");
  for (size_t at; (at = yaml.find("../")) != std::string::npos;) {
    yaml.replace(at, 3, SB_SOURCE_DIR "/pipelines/");
  }
  ASSERT_NE(yaml.find("render: true"), std::string::npos);
  yaml.replace(yaml.find("render: true"), 12, "render: false");
  fs::create_directories(dir);
  std::ofstream(dir + "/thesis-lab-wall.yaml") << yaml;
  const Result r =
      Stereobench("compare " + dir + "/thesis-lab-wall.yaml --out " + dir + "/out --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string md = ReadFile(dir + "/out/report.md");

  const auto locations = MarkdownTable(md, "Robot locations (thesis Tables 1 and 2 layout)");
  ASSERT_EQ(locations.size(), 6u) << md;  // header + 5 locations
  // Location | 8 thesis columns | True x z dx dz | per variant theta x z dx dz Error.
  ASSERT_EQ(locations[0].size(), 1u + 8 + 4 + 3 * 6);
  EXPECT_EQ(locations[0][1], "The thesis's values (Tables 1, 2; vision): T1 x");
  EXPECT_EQ(locations[2][1], "257.5");  // the thesis's Table 1, location 1
  EXPECT_EQ(locations[2][4], "7");      // its Table 2 odometry x at location 1
  const size_t odometry_error = 13 + 5, klt_error = 19 + 5;
  EXPECT_EQ(locations[0][odometry_error], "Odometry: Error");
  EXPECT_EQ(locations[0][klt_error], "KLT stereo: Error");
  const double thesis_odometry_error[4] = {7.2, 11.7, 22.2, 41.0};
  for (int k = 1; k <= 4; ++k) {
    const double odometry = std::stod(locations[k + 1][odometry_error]);
    const double klt = std::stod(locations[k + 1][klt_error]);
    EXPECT_NEAR(odometry, thesis_odometry_error[k - 1], 1.0) << "location " << k;
    EXPECT_LT(klt, odometry) << "location " << k;
  }

  const auto stats = MarkdownTable(md, "Feature statistics per location (thesis Table 4 layout)");
  ASSERT_EQ(stats.size(), 6u) << md;
  ASSERT_EQ(stats[0].size(), 1u + 4 + 2 * 4);
  EXPECT_EQ(stats[1][1], "22,25");  // the thesis's Found at location 0
  EXPECT_EQ(stats[4][4], "-");      // the thesis made no estimate at location 3
  const std::string frames = dir + "/out/runs/KLT-stereo/lab-wall/frames.csv";
  const auto tracked = ReadCsvColumn(frames, "tracked"),
             replaced = ReadCsvColumn(frames, "replaced");
  const auto right = ReadCsvColumn(frames, "detected_right"),
             valid = ReadCsvColumn(frames, "estimate_valid");
  const auto inliers = ReadCsvColumn(frames, "estimate_inliers");
  ASSERT_EQ(tracked.size(), 5u);
  for (size_t k = 0; k < 5; ++k) {
    const auto& row = stats[k + 1];
    EXPECT_EQ(row[5], std::to_string(static_cast<int>(tracked[k] + replaced[k])) + "," +
                          std::to_string(static_cast<int>(right[k])))
        << "location " << k;
    if (k == 0) continue;
    EXPECT_EQ(row[8], valid[k] == 1 ? std::to_string(static_cast<int>(inliers[k])) : "-")
        << "location " << k;
  }

  const auto features = MarkdownTable(
      md,
      "Measured and true 3D positions of the features matched at location 0 (thesis Table 3 "
      "layout)");
  const auto truth =
      ReadCsvColumn(dir + "/out/runs/KLT-stereo/lab-wall/feature_truth.csv", "frame");
  size_t first_frame = 0;
  while (first_frame < truth.size() && truth[first_frame] == truth[0]) ++first_frame;
  ASSERT_GT(first_frame, 5u);
  // header + per variant (two with a detector): its features and a Mean row.
  EXPECT_EQ(features.size(), 1 + 2 * (first_frame + 1));
  EXPECT_NE(md.find("## The thesis's values (Table 3) (beside the table above)"),
            std::string::npos);
}

// The feature-map paper's relations on real images. Table 2: block matching recovers the
// features that descriptor matching loses. On KITTI 06 the paper's feature matching (global
// descriptor match, then the same-row condition) keeps 345 of 1500 features a frame, the proposed
// chain 1203 (3.5x; the issue asks for at least 3x); a recovery that added nothing, or a feature
// matching that searched only along the row (464 a frame, 2.6x), fails. Table 1: the proposed
// method's error is below the encoders' (measured 0.088 against 0.112 m) and feature matching's
// (0.146 m); with the EKF's vision noise at the plugin's 0.02 m it was 0.203 m.
TEST(EndToEnd, FeatureMapPaperRelationsOnKitti06) {
  SB_REQUIRE_KITTI06(seq);
  std::map<std::string, double> matched, rmse;
  for (const char* pipeline : {"encoder-only", "kim-feature-matching", "kim-proposed"}) {
    const std::string out = OutDir(std::string("kitti06-") + pipeline);
    const Result r = RunPipeline(pipeline, "kitti:" + seq, out);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    matched[pipeline] = ColumnMean(out + "/frames.csv", "matched");
    rmse[pipeline] = ComputeAte(ReadTrajectory(out + "/groundtruth.tum"),
                                ReadTrajectory(out + "/trajectory.tum"), AteOptions{})
                         .translation_m.rmse;
  }
  EXPECT_GT(matched["kim-feature-matching"], 100);
  EXPECT_GE(matched["kim-proposed"], 3.0 * matched["kim-feature-matching"])
      << matched["kim-proposed"] << " against " << matched["kim-feature-matching"];
  EXPECT_LT(rmse["kim-proposed"], rmse["encoder-only"]);
  EXPECT_LT(rmse["kim-proposed"], rmse["kim-feature-matching"]);
}

// A full disk, simulated with the file-size limit (ulimit -f, SIGXFSZ ignored so that a write
// past it fails with EFBIG like one on a full disk fails with ENOSPC): one clear error naming the
// file, exit code 5, and no file left half-written under its final name: what was written before
// is complete, the temporary file is gone, and there is no manifest (it is written last, so the
// folder never reads as a complete run).
TEST(EndToEnd, FullDiskGivesOneClearErrorAndLeavesNoHalfWrittenFile) {
  // The synthetic sequence is generated (into the cache) by an unlimited run first.
  const Result warm =
      Stereobench("run pipelines/first-slice.yaml --dataset " + std::string(kDataset) + " --out " +
                  OutDir("full-disk-warm") + " --quiet");
  ASSERT_EQ(warm.exit_code, 0) << warm.output;
  const std::string out = OutDir("full-disk");
  const Result r = Shell("trap '' XFSZ; ulimit -f 16; " SB_BINARY_DIR
                         "/bin/stereobench run pipelines/first-slice.yaml --dataset " +
                         std::string(kDataset) + " --out " + out + " --quiet");
  EXPECT_EQ(r.exit_code, 5) << r.output;
  // "stereobench run: DIR/FILE: cannot write: File too large", once.
  const std::string marker = ": cannot write: File too large";
  const size_t at = r.output.find(marker);
  ASSERT_NE(at, std::string::npos) << r.output;
  EXPECT_EQ(r.output.find(marker, at + 1), std::string::npos) << r.output;
  const size_t begin = r.output.rfind(out + "/", at);
  ASSERT_NE(begin, std::string::npos) << r.output;
  const std::string failed = r.output.substr(begin, at - begin);
  EXPECT_FALSE(fs::exists(failed)) << failed;
  EXPECT_FALSE(fs::exists(out + "/manifest.yaml"));
  for (const auto& entry : fs::directory_iterator(out)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos) << entry.path();
  }
  // Whatever was written before the failure is whole.
  if (fs::exists(out + "/trajectory.tum")) {
    EXPECT_EQ(ReadTrajectory(out + "/trajectory.tum").size(), 60u);
  }
  if (fs::exists(out + "/frames.csv")) {
    std::ifstream frames(out + "/frames.csv");
    int lines = 0;
    for (std::string line; std::getline(frames, line);) ++lines;
    EXPECT_EQ(lines, 61);
  }
}

TEST(EndToEnd, BadPipelineExitsWithCode2AndNamesThePlace) {
  const std::string dir = OutDir("bad");
  fs::create_directories(dir);
  const std::string file = dir + "/bad.yaml";
  FILE* f = std::fopen(file.c_str(), "w");
  std::fputs(
      "name: bad\ndetector: { plugin: shi_tomasi, max_features: -3 }\nfusion: { plugin: "
      "dead_reckoning }\n",
      f);
  std::fclose(f);
  // Column 47 is the "-3" after "detector: { plugin: shi_tomasi, max_features: ".
  const Result r = Stereobench("run " + file + " --dataset " + std::string(kDataset) + " --out " +
                               dir + "/out --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(
                file + ":2:47: detector.max_features: expected an integer in [1, 100000], got -3"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir + "/out/manifest.yaml"));
}

TEST(EndToEnd, UnknownDatasetSourceListsTheInstalledOnes) {
  const Result r = Stereobench("run pipelines/encoder-only.yaml --dataset 'kitty:/nowhere' --out " +
                               OutDir("kitty") + " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("synthetic"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace stereobench
