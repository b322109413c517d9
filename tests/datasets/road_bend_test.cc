// The road-bend scenario (issue #16): KITTI-like optics and a 90-degree bend at road speed; and
// rough-road, the same street faster over uneven ground.
#include "stereobench/datasets/synthetic.h"
#include "stereobench/error.h"
#include "test_util.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

namespace stereobench {
namespace {

// The calibration is KITTI's (f 718 px within 0.5 px, 1241x376, baseline 0.54 m), and the motion
// is 1 m a frame at 10 Hz with at most 3 degrees of turn a frame, 90 degrees in all, ending at
// (50, 20) + 30 m along +y.
TEST(RoadBend, KittiOpticsAndANinetyDegreeBendAtRoadSpeed) {
  const datasets::SyntheticOptions o = datasets::ScenarioDefaults("road-bend", 1);
  const StereoCalibration c = datasets::SyntheticCalibration(o);
  EXPECT_EQ(c.rectified.width, 1241);
  EXPECT_EQ(c.rectified.height, 376);
  EXPECT_NEAR(c.rectified.fx, 718.0, 0.5);
  EXPECT_NEAR(c.rectified.baseline_m, 0.54, 1e-12);
  const datasets::ScenarioPlan plan = datasets::BuildScenario(o);
  ASSERT_GT(plan.frame_t_ns.size(), 90u);
  double max_turn = 0, max_step = 0, min_step = 1e9;
  for (size_t k = 1; k < plan.frame_t_ns.size(); ++k) {
    const Eigen::Isometry3d a = datasets::PlanPoseAt(plan, plan.frame_t_ns[k - 1]);
    const Eigen::Isometry3d b = datasets::PlanPoseAt(plan, plan.frame_t_ns[k]);
    const Eigen::Isometry3d d = a.inverse() * b;
    max_turn = std::max(max_turn, Eigen::AngleAxisd(d.linear()).angle());
    max_step = std::max(max_step, d.translation().norm());
    min_step = std::min(min_step, d.translation().norm());
  }
  EXPECT_NEAR(max_step, 1.0, 0.01);
  EXPECT_GT(min_step, 0.95);
  EXPECT_GT(max_turn, 2.5 * M_PI / 180);
  EXPECT_LE(max_turn, 3.0 * M_PI / 180);
  const Eigen::Isometry3d end = datasets::PlanPoseAt(plan, plan.frame_t_ns.back());
  const double heading = std::atan2(end.linear()(1, 0), end.linear()(0, 0));
  EXPECT_NEAR(heading, M_PI / 2, 1e-6);
  EXPECT_NEAR(end.translation().x(), 50.0, 1e-6);
  EXPECT_GT(end.translation().y(), 45.0);
  // The ground and the blocks of buildings (5 quads a box).
  EXPECT_GT(plan.world.quads.size(), 100u);
}

double HeadingOf(const Eigen::Isometry3d& pose) {
  return std::atan2(pose.linear()(1, 0), pose.linear()(0, 0));
}

// rough-road: KITTI's optics, 1.2 m a frame, at most 3 degrees of heading a frame, and a 6-DoF
// path: the height varies by more than 20 cm and the tilt reaches 2 degrees.
TEST(RoughRoad, FastTurnsOnUnevenGround) {
  const datasets::SyntheticOptions o = datasets::ScenarioDefaults("rough-road", 1);
  const StereoCalibration c = datasets::SyntheticCalibration(o);
  EXPECT_EQ(c.rectified.width, 1241);
  EXPECT_EQ(c.rectified.height, 376);
  EXPECT_NEAR(c.rectified.fx, 718.0, 0.5);
  EXPECT_NEAR(c.rectified.baseline_m, 0.54, 1e-12);
  const datasets::ScenarioPlan plan = datasets::BuildScenario(o);
  ASSERT_GT(plan.frame_t_ns.size(), 80u);
  double max_turn = 0, max_step = 0, z_min = 1e9, z_max = -1e9, max_tilt = 0;
  for (size_t k = 1; k < plan.frame_t_ns.size(); ++k) {
    const Eigen::Isometry3d a = datasets::PlanPoseAt(plan, plan.frame_t_ns[k - 1]);
    const Eigen::Isometry3d b = datasets::PlanPoseAt(plan, plan.frame_t_ns[k]);
    double turn = HeadingOf(b) - HeadingOf(a);
    turn = std::abs(std::remainder(turn, 2 * M_PI));
    max_turn = std::max(max_turn, turn);
    max_step = std::max(max_step, (b.translation() - a.translation()).norm());
    z_min = std::min(z_min, b.translation().z());
    z_max = std::max(z_max, b.translation().z());
    max_tilt = std::max(max_tilt, std::acos(std::min(1.0, b.linear()(2, 2))));
  }
  EXPECT_NEAR(max_step, 1.2, 0.01);
  EXPECT_GT(max_turn, 2.5 * M_PI / 180);
  EXPECT_LE(max_turn, 3.0 * M_PI / 180);
  EXPECT_GT(z_max - z_min, 0.2);
  EXPECT_GT(max_tilt, 2.0 * M_PI / 180);
  EXPECT_LT(max_tilt, 5.0 * M_PI / 180);
  const Eigen::Isometry3d end = datasets::PlanPoseAt(plan, plan.frame_t_ns.back());
  EXPECT_NEAR(HeadingOf(end), M_PI / 2, 1e-6);
  EXPECT_NEAR(end.translation().x(), 53.0, 1e-6);
  // The first pose is level (a crest of the ground), so trajectories relative to it keep z up.
  const Eigen::Isometry3d first = datasets::PlanPoseAt(plan, 0);
  EXPECT_NEAR(first.linear()(2, 2), 1.0, 1e-12);
}

// The robot rides on the ground: its origin is at the ground's height and its z axis is the
// ground's normal, its x axis the heading (horizontal projection) tilted into the ground.
TEST(RoughRoad, AttitudeFollowsTheGround) {
  const datasets::ScenarioPlan plan =
      datasets::BuildScenario(datasets::ScenarioDefaults("rough-road", 1));
  for (int64_t t_ns = 0; t_ns < plan.frame_t_ns.back(); t_ns += 130'000'000) {
    const Eigen::Isometry3d pose = datasets::PlanPoseAt(plan, t_ns);
    const Eigen::Vector3d p = pose.translation();
    Eigen::Vector2d g;
    EXPECT_NEAR(p.z(), datasets::TerrainHeight(plan, p.x(), p.y(), &g), 1e-12);
    // The gradient against a central difference.
    const double h = 1e-4;
    EXPECT_NEAR(g.x(),
                (datasets::TerrainHeight(plan, p.x() + h, p.y()) -
                 datasets::TerrainHeight(plan, p.x() - h, p.y())) /
                    (2 * h),
                1e-6);
    const Eigen::Vector3d normal = Eigen::Vector3d(-g.x(), -g.y(), 1).normalized();
    EXPECT_NEAR(pose.linear().col(2).dot(normal), 1.0, 1e-12) << t_ns;
    EXPECT_NEAR(pose.linear().col(0).dot(normal), 0.0, 1e-12) << t_ns;
    EXPECT_NEAR(pose.linear().determinant(), 1.0, 1e-12);
  }
}

// The encoders count the travel along the slope: with every encoder error off, the ticks give
// the 3D path length of the ground truth within 5 mm over 96 m, which is more than 3 cm longer
// than its horizontal projection (what they would count on flat ground).
TEST(RoughRoad, EncodersCountTheTravelAlongTheSlope) {
  datasets::SyntheticOptions o = datasets::ScenarioDefaults("rough-road", 1);
  o.tick_noise_sigma = o.slip_left = o.slip_right = o.scale_error = 0;
  o.slip_event_rate_hz = 0;
  const datasets::ScenarioPlan plan = datasets::BuildScenario(o);
  const int64_t end_ns = plan.frame_t_ns.back();
  const std::vector<WheelOdometrySample> ticks = datasets::SimulateEncoders(plan, o, end_ns);
  ASSERT_FALSE(ticks.empty());
  const double ticks_per_m = o.ticks_per_rev / (2 * M_PI * o.wheel_radius_m);
  const double counted = 0.5 * (ticks.back().left_ticks + ticks.back().right_ticks) / ticks_per_m;
  double length_3d = 0, length_2d = 0;
  Eigen::Vector3d last = datasets::PlanPoseAt(plan, 0).translation();
  for (int64_t t = 1'000'000; t <= ticks.back().t_ns; t += 1'000'000) {
    const Eigen::Vector3d p = datasets::PlanPoseAt(plan, t).translation();
    length_3d += (p - last).norm();
    length_2d += (p - last).head<2>().norm();
    last = p;
  }
  EXPECT_GT(length_3d, 90.0);
  EXPECT_NEAR(counted, length_3d, 0.005);
  EXPECT_GT(length_3d - length_2d, 0.03);
}

// The options added for rough-road leave the older scenarios' sequences alone: not listed in
// their parameters and cache keys (these keys are the ones generator version 2 wrote before the
// options existed), listed where set.
TEST(RoughRoad, OlderScenariosKeepTheirCacheKeys) {
  EXPECT_EQ(datasets::SyntheticCacheKey(datasets::ScenarioDefaults("straight", 1)),
            "21449c46726cc60f");
  EXPECT_EQ(datasets::SyntheticCacheKey(datasets::ScenarioDefaults("road-bend", 1)),
            "2445457de3b294e5");
  const auto has = [](const datasets::SyntheticOptions& o, const std::string& name) {
    for (const auto& [k, v] : datasets::SyntheticOptionValues(o)) {
      if (k == name) return true;
    }
    return false;
  };
  const datasets::SyntheticOptions road = datasets::ScenarioDefaults("road-bend", 1);
  for (const char* name : {"terrain_amplitude_m", "terrain_wavelength_m", "shake_deg",
                           "texture_contrast", "encoders"}) {
    EXPECT_FALSE(has(road, name)) << name;
  }
  const datasets::SyntheticOptions rough = datasets::ScenarioDefaults("rough-road", 1);
  EXPECT_TRUE(has(rough, "terrain_amplitude_m"));
  EXPECT_TRUE(has(rough, "shake_deg"));
  datasets::SyntheticOptions plain = rough;
  datasets::SetSyntheticOption("texture_contrast", "0.25", &plain);
  datasets::SetSyntheticOption("encoders", "0", &plain);
  EXPECT_TRUE(has(plain, "texture_contrast"));
  EXPECT_TRUE(has(plain, "encoders"));
  EXPECT_NE(datasets::SyntheticCacheKey(plain), datasets::SyntheticCacheKey(rough));
  EXPECT_THROW(datasets::SetSyntheticOption("encoders", "2", &plain), Error);
  EXPECT_THROW(datasets::SetSyntheticOption("texture_contrast", "0", &plain), Error);
}

// texture_contrast scales every texture's deviation from mid-gray.
TEST(RoughRoad, TextureContrastScalesTheTextures) {
  datasets::SyntheticOptions o = datasets::ScenarioDefaults("rough-road", 1);
  const datasets::ScenarioPlan full = datasets::BuildScenario(o);
  o.texture_contrast = 0.25;
  const datasets::ScenarioPlan low = datasets::BuildScenario(o);
  ASSERT_EQ(full.world.textures.size(), low.world.textures.size());
  for (size_t i = 0; i < full.world.textures.size(); ++i) {
    cv::Scalar mean_full, std_full, mean_low, std_low;
    cv::meanStdDev(full.world.textures[i].levels[0], mean_full, std_full);
    cv::meanStdDev(low.world.textures[i].levels[0], mean_low, std_low);
    EXPECT_NEAR(std_low[0], 0.25 * std_full[0], 0.3 + 0.02 * std_full[0]) << i;
  }
}

// encoders = 0 writes a vision-only sequence: no robot model, no odometry, the same images.
TEST(RoughRoad, WithoutEncodersAVisionOnlySequence) {
  testing_util::TempDir dir;
  datasets::SyntheticOptions o = datasets::ScenarioDefaults("rough-road", 1);
  o.frames = 2;
  datasets::GenerateSequence(o, dir / "with");
  o.encoders = 0;
  datasets::GenerateSequence(o, dir / "without");
  namespace fs = std::filesystem;
  EXPECT_TRUE(fs::exists(dir / "with/odometry.csv"));
  EXPECT_TRUE(fs::exists(dir / "with/robot.yaml"));
  EXPECT_FALSE(fs::exists(dir / "without/odometry.csv"));
  EXPECT_FALSE(fs::exists(dir / "without/robot.yaml"));
  for (const char* image : {"left/000001.png", "right/000001.png"}) {
    EXPECT_EQ(testing_util::ReadAll(dir / (std::string("with/") + image)),
              testing_util::ReadAll(dir / (std::string("without/") + image)))
        << image;
  }
  EXPECT_EQ(testing_util::ReadAll(dir / "with/groundtruth.csv"),
            testing_util::ReadAll(dir / "without/groundtruth.csv"));
}

}  // namespace
}  // namespace stereobench
