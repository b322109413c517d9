// The road-bend scenario (issue #16): KITTI-like optics and a 90-degree bend at road speed.
#include "stereobench/datasets/synthetic.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace stereobench
