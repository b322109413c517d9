// End-to-end: a run's trajectory files are in the frame of its dataset's ground truth (KITTI:
// camera 0 relative to the first camera 0, as poses/NN.txt; EuRoC: the body frame of
// state_groundtruth_estimate0), so that the official files give the same figures as the run's own
// groundtruth.tum; estimates are 6-DoF; and pipelines that cannot run without wheel odometry are
// refused before their first frame instead of writing garbage.
#include "stereobench/host/metrics.h"
#include "stereobench/host/trajectory_io.h"
#include "tests/e2e/e2e_support.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace stereobench {
namespace {

namespace fs = std::filesystem;

using e2e::DataDir;
using e2e::RequireData;
using e2e::Result;
using e2e::Shell;
using e2e::Stereobench;

std::string OutDir(const std::string& name) { return e2e::FreshOutDir("conventions-" + name); }

#define SB_REQUIRE_PATH(path)                                      \
  if (!fs::exists(path)) {                                         \
    if (RequireData()) FAIL() << "missing " << (path);             \
    GTEST_SKIP() << (path) << " not found (set STEREOBENCH_DATA)"; \
  }

// `stereobench eval --json` of EST against GT with `extra` options, parsed.
YAML::Node Eval(const std::string& gt, const std::string& est, const std::string& extra) {
  const Result r = Stereobench("eval --json --gt " + gt + " --est " + est + " " + extra);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // The JSON is the last thing printed; warnings (if any) come before it on stderr.
  const size_t start = r.output.find('{');
  if (start == std::string::npos) return YAML::Node();
  return YAML::Load(r.output.substr(start));
}

void ExpectRelativelyEqual(double a, double b, const std::string& what) {
  EXPECT_TRUE(std::isfinite(a) && std::isfinite(b)) << what << ": " << a << ", " << b;
  EXPECT_LE(std::abs(a - b), 1e-6 * std::max(std::abs(a), std::abs(b)) + 1e-12)
      << what << ": " << a << " against " << b;
}

// The figures of one evaluation that must not depend on which ground-truth file is used.
void ExpectSameFigures(const YAML::Node& a, const YAML::Node& b, const std::string& what) {
  ExpectRelativelyEqual(a["ate"]["translation_m"]["rmse"].as<double>(),
                        b["ate"]["translation_m"]["rmse"].as<double>(), what + " ATE");
  ExpectRelativelyEqual(a["rpe"]["translation_m"]["rmse"].as<double>(),
                        b["rpe"]["translation_m"]["rmse"].as<double>(), what + " RPE");
  if (a["kitti"]["segments"].as<int>() > 0) {
    ExpectRelativelyEqual(a["kitti"]["t_err_percent"].as<double>(),
                          b["kitti"]["t_err_percent"].as<double>(), what + " t_err");
  }
  EXPECT_EQ(a["association"]["matched"].as<int>(), b["association"]["matched"].as<int>()) << what;
}

// KITTI 06, kim-proposed with the simulated encoders: trajectory.tum and trajectory.kitti against
// the official poses/06.txt give the run's figures against its own groundtruth.tum (ATE with SE(3)
// and with no alignment at all, RPE, devkit t_err over 5-50 m). Before, trajectory.kitti held
// world_from_robot and the devkit gave 153 % t_err on it (true value about 2.4 %).
TEST(Conventions, KittiFilesCompareWithTheOfficialPoses) {
  const std::string seq = DataDir() + "/kitti-odometry/sequences/06";
  const std::string poses = DataDir() + "/kitti-odometry/poses/06.txt";
  SB_REQUIRE_PATH(poses);
  const std::string out = OutDir("kitti06");
  const Result r = Stereobench("run pipelines/kim-proposed.yaml --dataset kitti:" + seq +
                               " --out " + out + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  // The ground truth written beside the estimate is the official file, pose for pose.
  const std::vector<TimedPose> official = ReadTrajectory(poses, TrajectoryFormat::kKitti);
  const std::vector<TimedPose> written = ReadTrajectory(out + "/groundtruth.kitti");
  ASSERT_EQ(written.size(), official.size());
  for (size_t i = 0; i < official.size(); ++i) {
    EXPECT_LT((written[i].pose.matrix() - official[i].pose.matrix()).cwiseAbs().maxCoeff(), 1e-9)
        << "pose " << i;
  }
  // The estimate starts where camera 0 starts, and travels along its +z (forward).
  const std::vector<TimedPose> est = ReadTrajectory(out + "/trajectory.kitti");
  ASSERT_EQ(est.size(), official.size());
  EXPECT_LT((est[0].pose.matrix() - official[0].pose.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(est.back().pose.translation().z(), 30.0);

  const std::string lengths = "--kitti-lengths 5,10,20,30,40,50";
  for (const char* align : {"se3", "none"}) {
    const std::string opts = lengths + " --align " + align;
    const YAML::Node own = Eval(out + "/groundtruth.tum", out + "/trajectory.tum", opts);
    const YAML::Node tum = Eval(poses, out + "/trajectory.tum", opts);
    const YAML::Node kitti = Eval(poses, out + "/trajectory.kitti", opts);
    ASSERT_TRUE(own && tum && kitti);
    ExpectSameFigures(own, tum, std::string("trajectory.tum, align ") + align);
    ExpectSameFigures(own, kitti, std::string("trajectory.kitti, align ") + align);
    // Sanity of the figures themselves: a few % drift on a 60 m clip, not 150 %.
    EXPECT_LT(own["kitti"]["t_err_percent"].as<double>(), 10.0);
    EXPECT_LT(own["rpe"]["translation_m"]["rmse"].as<double>(), 0.2);
  }
  // The manifest says which frame each file is in.
  const YAML::Node manifest = YAML::LoadFile(out + "/manifest.yaml");
  EXPECT_NE(
      manifest["result"]["file_frames"]["trajectory.kitti"].as<std::string>().find("kitti_camera0"),
      std::string::npos);
  EXPECT_NE(
      manifest["result"]["file_frames"]["trajectory_robot.tum"].as<std::string>().find("robot"),
      std::string::npos);
}

// Poses are 6-DoF through the host: on KITTI 06 the car climbs 1.19 m over the clip, and the
// estimate in the robot frame follows it (before, z was 0 on every frame). Vision alone (the
// 6-DoF filter chaining PnP) climbs 0.91 m: within a third of the climb, which a planar estimate
// (z = 0) fails. Fused with the encoders it climbs less (0.74 m: the filter takes the encoders'
// "no motion along the robot's z" with a random walk of 0.001 m^2 per metre), still more than
// half.
TEST(Conventions, KittiEstimateClimbsWithTheRoad) {
  const std::string seq = DataDir() + "/kitti-odometry/sequences/06";
  SB_REQUIRE_PATH(seq + "/calib.txt");
  for (const bool fused : {false, true}) {
    const std::string out = OutDir(fused ? "kitti06-climb-fused" : "kitti06-climb-vision");
    const std::string dataset = "'kitti:" + seq + (fused ? "'" : "?simulate_encoders=false'");
    const Result r = Stereobench("run pipelines/orb-pnp-ekf.yaml --dataset " + dataset + " --out " +
                                 out + " --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const std::vector<TimedPose> gt = ReadTrajectory(out + "/groundtruth_robot.tum");
    const std::vector<TimedPose> est = ReadTrajectory(out + "/trajectory_robot.tum");
    ASSERT_EQ(gt.size(), est.size());
    const double gt_climb = gt.back().pose.translation().z();
    const double est_climb = est.back().pose.translation().z();
    ASSERT_GT(gt_climb, 1.0) << "the clip's ground truth should climb";
    if (fused) {
      EXPECT_GT(est_climb, 0.5 * gt_climb) << est_climb << " " << gt_climb;
    } else {
      EXPECT_LT(std::abs(est_climb - gt_climb), gt_climb / 3) << est_climb << " " << gt_climb;
    }
    EXPECT_LT(est_climb, 1.5 * gt_climb) << est_climb << " " << gt_climb;
    // frames.csv carries the full pose.
    const std::vector<double> z = ReadCsvColumn(out + "/frames.csv", "z_m");
    ASSERT_EQ(z.size(), est.size());
    EXPECT_NEAR(z.back(), est_climb, 1e-5);
    EXPECT_EQ(ReadCsvColumn(out + "/frames.csv", "pitch_rad").size(), est.size());
  }
}

// EuRoC V1_01_easy (the extract in shared/data, 95 frames of which 74 are inside its ground
// truth): the files are in the body (IMU) frame of state_groundtruth_estimate0, in its world, so
// the official CSV gives the run's own figures. The vehicle has not taken off in this extract (it
// moves about 1.5 cm), so this checks frames and files, not accuracy.
TEST(Conventions, EurocFilesCompareWithTheOfficialGroundTruth) {
  const std::string mav0 = DataDir() + "/euroc/V1_01_easy/mav0";
  const std::string official_csv = mav0 + "/state_groundtruth_estimate0/data.csv";
  SB_REQUIRE_PATH(official_csv);
  const std::string out = OutDir("euroc");
  const Result r = Stereobench("run pipelines/kim-proposed.yaml --dataset euroc:" + mav0 +
                               " --out " + out + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  // groundtruth.tum holds the official rows at the frame times, in the official world.
  const std::vector<TimedPose> official = ReadTrajectory(official_csv, TrajectoryFormat::kEuroc);
  const std::vector<TimedPose> written = ReadTrajectory(out + "/groundtruth.tum");
  ASSERT_GT(written.size(), 50u);
  const Association assoc = AssociateByTime(official, written, 1000);
  EXPECT_EQ(assoc.pairs.size(), written.size());
  for (const auto& [g, w] : assoc.pairs) {
    EXPECT_LT((official[g].pose.matrix() - written[w].pose.matrix()).cwiseAbs().maxCoeff(), 1e-9)
        << "t_ns " << written[w].t_ns;
  }
  const YAML::Node own = Eval(out + "/groundtruth.tum", out + "/trajectory.tum", "--align se3");
  const YAML::Node csv = Eval(official_csv, out + "/trajectory.tum", "--align se3");
  ASSERT_TRUE(own && csv);
  ExpectSameFigures(own, csv, "euroc, align se3");
  const YAML::Node own_none =
      Eval(out + "/groundtruth.tum", out + "/trajectory.tum", "--align none");
  const YAML::Node csv_none = Eval(official_csv, out + "/trajectory.tum", "--align none");
  ExpectSameFigures(own_none, csv_none, "euroc, align none");
}

// Without wheel odometry every shipped pipeline either runs sensibly (ATE below 0.5 m on the
// clip's 60 m) or is refused before its first frame with exit 2, naming the pipeline file, the
// plugin and what it needs. Before: kim-feature-matching 17.6 m, kim-proposed 14.5 m, thesis-klt
// 16.5 m, orb-bm-rigid-ekf 2.69 m, all with exit 0.
TEST(Conventions, NoPipelineWritesGarbageWithoutEncoders) {
  const std::string seq = DataDir() + "/kitti-odometry/sequences/06";
  SB_REQUIRE_PATH(seq + "/calib.txt");
  const std::string dataset = "'kitti:" + seq + "?simulate_encoders=false'";
  int refused = 0, ran = 0;
  for (const auto& entry : fs::directory_iterator(SB_SOURCE_DIR "/pipelines")) {
    if (entry.path().extension() != ".yaml") continue;
    const std::string name = entry.path().stem().string();
    const std::string out = OutDir("noenc-" + name);
    const Result r = Stereobench("run pipelines/" + name + ".yaml --dataset " + dataset +
                                 " --out " + out + " --quiet");
    if (r.exit_code == 2) {
      ++refused;
      EXPECT_NE(r.output.find("pipelines/" + name + ".yaml: "), std::string::npos) << r.output;
      EXPECT_NE(r.output.find("needs wheel odometry"), std::string::npos) << r.output;
      EXPECT_NE(r.output.find("simulate_encoders=false has none"), std::string::npos) << r.output;
      EXPECT_FALSE(fs::exists(out + "/manifest.yaml")) << name;
      continue;
    }
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.output;
    ++ran;
    const double ate = ComputeAte(ReadTrajectory(out + "/groundtruth.tum"),
                                  ReadTrajectory(out + "/trajectory.tum"), AteOptions{})
                           .translation_m.rmse;
    EXPECT_LT(ate, 0.5) << name << " without encoders";
  }
  // encoder-only, thesis-klt and the ICP pipelines need the encoders; the others run on vision.
  EXPECT_GE(refused, 3);
  EXPECT_GE(ran, 3);
}

// `validate --dataset` reports the same refusal without running anything; `plugins` shows what
// each plugin needs.
TEST(Conventions, ValidateWithDatasetChecksWhatPluginsNeed) {
  const Result ok =
      Stereobench("validate pipelines/encoder-only.yaml --dataset 'synthetic:straight?frames=5'");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  const std::string seq = DataDir() + "/kitti-odometry/sequences/06";
  SB_REQUIRE_PATH(seq + "/calib.txt");
  const Result bad = Stereobench("validate pipelines/encoder-only.yaml --dataset 'kitti:" + seq +
                                 "?simulate_encoders=false'");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("fusion dead_reckoning needs wheel odometry"), std::string::npos)
      << bad.output;
  const Result plugins = Stereobench("plugins");
  EXPECT_EQ(plugins.exit_code, 0);
  EXPECT_NE(plugins.output.find("needs: wheel odometry, a right image, right-image features"),
            std::string::npos)
      << plugins.output;
}

}  // namespace
}  // namespace stereobench
