#include "stereobench/kinematics.h"

#include <Eigen/Cholesky>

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

namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// F and A of ComposeMotionCovariance.
void CompositionJacobians(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, Matrix6d* f,
                          Matrix6d* rot) {
  f->setIdentity();
  f->topRightCorner<3, 3>() = -Skew(a.linear() * b.translation());
  rot->setZero();
  rot->topLeftCorner<3, 3>() = a.linear();
  rot->bottomRightCorner<3, 3>() = a.linear();
}

}  // namespace

Eigen::Isometry3d MotionFromTwist(const Eigen::Vector3d& linear_mps,
                                  const Eigen::Vector3d& angular_radps, double dt_s) {
  const Eigen::Vector3d w = angular_radps * dt_s, v = linear_mps * dt_s;
  const double theta = w.norm();
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  if (theta < 1e-12) {
    motion.translation() = v;
    return motion;
  }
  const Eigen::Matrix3d k = Skew(w);
  motion.linear() = Eigen::AngleAxisd(theta, w / theta).toRotationMatrix();
  // The left Jacobian of SO(3): the translation of a screw motion.
  const Eigen::Matrix3d jl = Eigen::Matrix3d::Identity() +
                             (1.0 - std::cos(theta)) / (theta * theta) * k +
                             (theta - std::sin(theta)) / (theta * theta * theta) * k * k;
  motion.translation() = jl * v;
  return motion;
}

Matrix6d ComposeMotionCovariance(const Eigen::Isometry3d& a, const Matrix6d& cov_a,
                                 const Eigen::Isometry3d& b, const Matrix6d& cov_b) {
  Matrix6d f, rot;
  CompositionJacobians(a, b, &f, &rot);
  return f * cov_a * f.transpose() + rot * cov_b * rot.transpose();
}

bool IsUsableCovariance(const Matrix6d& covariance) {
  if (!covariance.allFinite()) return false;
  const double scale = covariance.cwiseAbs().maxCoeff();
  if (!(scale > 0)) return false;
  if ((covariance - covariance.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) return false;
  if ((covariance.diagonal().array() <= 0).any()) return false;
  return Eigen::LLT<Matrix6d>(covariance).info() == Eigen::Success;
}

bool IncrementCovarianceFromPoses(const PoseOdometrySample& prev, const PoseOdometrySample& cur,
                                  Matrix6d* out) {
  if (!prev.has_pose_covariance || !cur.has_pose_covariance) return false;
  if (!IsUsableCovariance(prev.pose_covariance) || !IsUsableCovariance(cur.pose_covariance)) {
    return false;
  }
  const Eigen::Isometry3d increment = prev.odom_from_robot.inverse() * cur.odom_from_robot;
  Matrix6d f, rot;
  CompositionJacobians(prev.odom_from_robot, increment, &f, &rot);
  Matrix6d inc =
      rot.transpose() * (cur.pose_covariance - f * prev.pose_covariance * f.transpose()) * rot;
  inc = 0.5 * (inc + inc.transpose());
  // Each axis of the increment must carry a share of the current uncertainty above rounding: a
  // constant covariance leaves a difference of rounding errors, which may pass as definite.
  const Matrix6d rotated_cur = rot.transpose() * cur.pose_covariance * rot;
  for (int i = 0; i < 6; ++i) {
    if (!(inc(i, i) > 1e-9 * rotated_cur(i, i))) return false;
  }
  if (!IsUsableCovariance(inc)) return false;
  *out = inc;
  return true;
}

bool IncrementCovarianceFromTwists(const PoseOdometrySample& last,
                                   const std::vector<PoseOdometrySample>& samples, Matrix6d* out) {
  if (samples.empty()) return false;
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  Matrix6d cov = Matrix6d::Zero();
  const PoseOdometrySample* prev = &last;
  for (const PoseOdometrySample& s : samples) {
    if (!s.has_twist_covariance || !IsUsableCovariance(s.twist_covariance)) return false;
    const double dt = (s.t_ns - prev->t_ns) * 1e-9;
    if (!(dt > 0)) return false;
    const Eigen::Isometry3d step = prev->odom_from_robot.inverse() * s.odom_from_robot;
    cov = ComposeMotionCovariance(motion, cov, step, s.twist_covariance * (dt * dt));
    motion = motion * step;
    prev = &s;
  }
  *out = 0.5 * (cov + cov.transpose());
  return true;
}

OdometryIncrement PoseOdometryIncrement(const PoseOdometrySample& last,
                                        const std::vector<PoseOdometrySample>& samples) {
  OdometryIncrement inc;
  inc.kind = OdometryIncrement::Kind::kPoses;
  inc.samples = static_cast<int>(samples.size());
  if (samples.empty()) return inc;
  inc.robot_prev_from_robot_cur = last.odom_from_robot.inverse() * samples.back().odom_from_robot;
  inc.has_covariance = IncrementCovarianceFromPoses(last, samples.back(), &inc.covariance) ||
                       IncrementCovarianceFromTwists(last, samples, &inc.covariance);
  return inc;
}

}  // namespace stereobench
