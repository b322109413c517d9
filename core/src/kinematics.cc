#include "stereobench/kinematics.h"

#include <cmath>

namespace stereobench {

PlanarDelta WheelDelta(const RobotModel& robot, int64_t d_left_ticks, int64_t d_right_ticks) {
  const double m_per_tick = 2.0 * M_PI * robot.wheel_radius_m / robot.ticks_per_rev;
  const double dl = static_cast<double>(d_left_ticks) * m_per_tick;
  const double dr = static_cast<double>(d_right_ticks) * m_per_tick;
  const double ds = 0.5 * (dl + dr);
  const double dtheta = (dr - dl) / robot.wheel_base_m;
  PlanarDelta delta;
  delta.dtheta_rad = dtheta;
  if (std::abs(dtheta) < 1e-9) {
    delta.dx_m = ds;
    delta.dy_m = 0.0;
  } else {
    // Constant curvature: the chord of an arc of length ds turning by dtheta.
    const double radius = ds / dtheta;
    delta.dx_m = radius * std::sin(dtheta);
    delta.dy_m = radius * (1.0 - std::cos(dtheta));
  }
  return delta;
}

void ArcToWheelTicks(const RobotModel& robot, double arc_length_m, double dtheta_rad,
                     double* left_ticks, double* right_ticks) {
  const double ticks_per_m = robot.ticks_per_rev / (2.0 * M_PI * robot.wheel_radius_m);
  const double half = 0.5 * dtheta_rad * robot.wheel_base_m;
  *left_ticks = (arc_length_m - half) * ticks_per_m;
  *right_ticks = (arc_length_m + half) * ticks_per_m;
}

Eigen::Isometry3d PlanarPose(double x_m, double y_m, double theta_rad) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(theta_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(x_m, y_m, 0.0);
  return pose;
}

void PlanarFromPose(const Eigen::Isometry3d& pose, double* x_m, double* y_m, double* theta_rad) {
  *x_m = pose.translation().x();
  *y_m = pose.translation().y();
  // Heading of the robot's x axis projected on the ground plane.
  const Eigen::Vector3d forward = pose.linear().col(0);
  *theta_rad = std::atan2(forward.y(), forward.x());
}

void PoseToXyzRpy(const Eigen::Isometry3d& pose, double* x_m, double* y_m, double* z_m,
                  double* roll_rad, double* pitch_rad, double* yaw_rad) {
  const Eigen::Vector3d& t = pose.translation();
  *x_m = t.x();
  *y_m = t.y();
  *z_m = t.z();
  const Eigen::Matrix3d r = pose.linear();
  *yaw_rad = std::atan2(r(1, 0), r(0, 0));
  *pitch_rad = std::atan2(-r(2, 0), std::hypot(r(0, 0), r(1, 0)));
  *roll_rad = std::atan2(r(2, 1), r(2, 2));
}

Eigen::Isometry3d ToIsometry(const PlanarDelta& delta) {
  return PlanarPose(delta.dx_m, delta.dy_m, delta.dtheta_rad);
}

Eigen::Isometry3d IntegrateOdometry(const RobotModel& robot, const WheelOdometrySample& last,
                                    const std::vector<WheelOdometrySample>& samples) {
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  WheelOdometrySample prev = last;
  for (const WheelOdometrySample& s : samples) {
    motion = motion * ToIsometry(WheelDelta(robot, s.left_ticks - prev.left_ticks,
                                            s.right_ticks - prev.right_ticks));
    prev = s;
  }
  return motion;
}

Eigen::Isometry3d CamMotionFromRobotMotion(const Eigen::Isometry3d& robot_from_cam,
                                           const Eigen::Isometry3d& robot_prev_from_robot_cur) {
  return robot_from_cam.inverse() * robot_prev_from_robot_cur * robot_from_cam;
}

Eigen::Isometry3d RobotMotionFromCamMotion(const Eigen::Isometry3d& robot_from_cam,
                                           const Eigen::Isometry3d& cam_prev_from_cam_cur) {
  return robot_from_cam * cam_prev_from_cam_cur * robot_from_cam.inverse();
}

Eigen::Matrix<double, 6, 6> RobotMotionCovarianceFromCam(
    const Eigen::Isometry3d& robot_from_cam, const Eigen::Isometry3d& robot_motion,
    const Eigen::Matrix<double, 6, 6>& cam_covariance) {
  const Eigen::Matrix3d& r = robot_from_cam.linear();
  const Eigen::Vector3d v = robot_motion.linear() * robot_from_cam.translation();
  Eigen::Matrix3d v_cross;
  v_cross << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Zero();
  a.topLeftCorner<3, 3>() = r;
  a.topRightCorner<3, 3>() = v_cross * r;
  a.bottomRightCorner<3, 3>() = r;
  return a * cam_covariance * a.transpose();
}

}  // namespace stereobench
