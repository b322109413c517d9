// The host's kinematics helpers: the 6-DoF pose read-out and the camera-to-robot covariance.
#include "stereobench/kinematics.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>

namespace stereobench {
namespace {

Eigen::Matrix3d Exp(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

Eigen::Vector3d Log(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

TEST(Kinematics, PoseToXyzRpyInvertsZyxEuler) {
  const double roll = 0.1, pitch = -0.2, yaw = 2.9;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() = Eigen::Vector3d(1, 2, 3);
  double x, y, z, r, p, w;
  PoseToXyzRpy(pose, &x, &y, &z, &r, &p, &w);
  EXPECT_NEAR(x, 1, 1e-12);
  EXPECT_NEAR(y, 2, 1e-12);
  EXPECT_NEAR(z, 3, 1e-12);
  EXPECT_NEAR(r, roll, 1e-12);
  EXPECT_NEAR(p, pitch, 1e-12);
  EXPECT_NEAR(w, yaw, 1e-12);
  double px, py, heading;
  PlanarFromPose(pose, &px, &py, &heading);
  EXPECT_NEAR(heading, yaw, 1e-12);
}

// The analytic map of RobotMotionCovarianceFromCam against the numerical Jacobian of the robot
// motion's perturbation with respect to the camera motion's, on KITTI's mounting (camera 1.65 m
// above the robot's origin, looking forward) and a motion of a car frame (1.2 m, a small turn).
// Without the lever-arm term the sideways block is off by 1.65 m x the roll error.
TEST(Kinematics, CamToRobotCovarianceFollowsTheLeverArm) {
  Eigen::Isometry3d robot_from_cam = Eigen::Isometry3d::Identity();
  robot_from_cam.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  robot_from_cam.translation() = Eigen::Vector3d(0.3, -0.1, 1.65);
  Eigen::Isometry3d cam = Eigen::Isometry3d::Identity();
  cam.linear() = Exp(Eigen::Vector3d(0.01, 0.03, -0.02));
  cam.translation() = Eigen::Vector3d(0.05, -0.02, 1.2);
  const Eigen::Isometry3d robot = RobotMotionFromCamMotion(robot_from_cam, cam);

  // Column k: the robot motion's perturbation [dt; dw] for a unit camera perturbation.
  Eigen::Matrix<double, 6, 6> jacobian;
  const double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
    d(k) = h;
    Eigen::Isometry3d perturbed = cam;
    perturbed.translation() += d.head<3>();
    perturbed.linear() = Exp(d.tail<3>()) * cam.linear();
    const Eigen::Isometry3d m = RobotMotionFromCamMotion(robot_from_cam, perturbed);
    jacobian.block<3, 1>(0, k) = (m.translation() - robot.translation()) / h;
    jacobian.block<3, 1>(3, k) = Log(m.linear() * robot.linear().transpose()) / h;
  }
  Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Zero();
  cov.diagonal() << 1e-4, 2e-4, 3e-4, 1e-6, 2e-6, 3e-6;
  cov(0, 4) = cov(4, 0) = 5e-6;
  const Eigen::Matrix<double, 6, 6> expected = jacobian * cov * jacobian.transpose();
  const Eigen::Matrix<double, 6, 6> got = RobotMotionCovarianceFromCam(robot_from_cam, robot, cov);
  EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-9) << got << "\n\n" << expected;
  // The camera's roll (its z axis) error moves the robot sideways by the 1.65 m lever arm.
  // (robot y is the camera's -x, variance 1e-4; robot roll is the camera's z rotation.)
  EXPECT_GT(got(1, 1), 1e-4 + 0.5 * 1.65 * 1.65 * 3e-6);
}

}  // namespace
}  // namespace stereobench
