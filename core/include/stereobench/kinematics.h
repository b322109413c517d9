// Differential-drive kinematics shared by fusion plugins, sources that simulate encoders and the
// synthetic generator.
#ifndef STEREOBENCH_KINEMATICS_H_
#define STEREOBENCH_KINEMATICS_H_

#include "stereobench/types.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace stereobench {

// Motion of the robot in the plane, expressed in the robot frame at the start of the motion.
struct PlanarDelta {
  double dx_m = 0.0;        // forward
  double dy_m = 0.0;        // left
  double dtheta_rad = 0.0;  // counter-clockwise seen from above
};

// Exact arc integration of one encoder increment (constant wheel speeds over the increment).
PlanarDelta WheelDelta(const RobotModel& robot, int64_t d_left_ticks, int64_t d_right_ticks);

// The ticks that produce a given arc: the inverse of WheelDelta for motions along an arc
// (dy is implied by dx and dtheta). Returns real-valued ticks; callers round.
void ArcToWheelTicks(const RobotModel& robot, double arc_length_m, double dtheta_rad,
                     double* left_ticks, double* right_ticks);

// world_from_robot for a planar pose (x, y, theta) at z = 0.
Eigen::Isometry3d PlanarPose(double x_m, double y_m, double theta_rad);
// The planar part of a pose: x, y and the heading (yaw about z).
void PlanarFromPose(const Eigen::Isometry3d& pose, double* x_m, double* y_m, double* theta_rad);
Eigen::Isometry3d ToIsometry(const PlanarDelta& delta);
// Position and orientation of a pose, the orientation as R = Rz(yaw) Ry(pitch) Rx(roll) (radians;
// pitch in [-pi/2, pi/2]). yaw equals PlanarFromPose's heading while |pitch| < pi/2.
void PoseToXyzRpy(const Eigen::Isometry3d& pose, double* x_m, double* y_m, double* z_m,
                  double* roll_rad, double* pitch_rad, double* yaw_rad);

// robot_prev_from_robot_cur from `last` (the last sample of the previous frame) through every
// sample of `samples` in order. Returns the identity when `samples` is empty.
Eigen::Isometry3d IntegrateOdometry(const RobotModel& robot, const WheelOdometrySample& last,
                                    const std::vector<WheelOdometrySample>& samples);

// Camera motion from robot motion for a camera mounted at robot_from_cam.
Eigen::Isometry3d CamMotionFromRobotMotion(const Eigen::Isometry3d& robot_from_cam,
                                           const Eigen::Isometry3d& robot_prev_from_robot_cur);
Eigen::Isometry3d RobotMotionFromCamMotion(const Eigen::Isometry3d& robot_from_cam,
                                           const Eigen::Isometry3d& cam_prev_from_cam_cur);

// The covariance of a camera motion C = cam_prev_from_cam_cur, of [translation; rotation vector]
// in the previous camera frame with the perturbation t + dt, Exp(dw) R (MotionEstimate's), carried
// to the robot motion M = robot_from_cam C robot_from_cam^-1 (`robot_motion`) in the same
// convention: with R_X, t_X the mounting and v = R_M t_X,
//   dt_robot = R_X dt + [v]x R_X dw,   dw_robot = R_X dw.
// The lever-arm term matters: a camera 1.65 m above the robot's origin turns a roll error of
// 0.01 rad into 1.65 cm of sideways robot motion, which a filter fusing in 6-DoF must know.
Eigen::Matrix<double, 6, 6> RobotMotionCovarianceFromCam(
    const Eigen::Isometry3d& robot_from_cam, const Eigen::Isometry3d& robot_motion,
    const Eigen::Matrix<double, 6, 6>& cam_covariance);

// ---------------------------------------------------------------------------------------------
// Odometry as robots publish it (PoseOdometrySample) turned into OdometryIncrement. Covariances of
// motions are of [translation (m); rotation vector (rad)] with the perturbation t + dt,
// Exp(dw) R in the motion's start frame (RobotMotionEstimate's convention).

// The motion of a constant twist (robot-frame linear and angular velocity) held for dt_s: the
// SE(3) exponential. For a planar twist (v, 0, 0; 0, 0, w) it is the exact arc WheelDelta gives
// for wheels turning at constant speed.
Eigen::Isometry3d MotionFromTwist(const Eigen::Vector3d& linear_mps,
                                  const Eigen::Vector3d& angular_radps, double dt_s);

// The covariance of the composed motion a * b, a and b independent:
//   cov_ab = F cov_a F^T + A cov_b A^T,  F = [I, -[R_a t_b]x; 0, I],  A = diag(R_a, R_a).
Eigen::Matrix<double, 6, 6> ComposeMotionCovariance(const Eigen::Isometry3d& a,
                                                    const Eigen::Matrix<double, 6, 6>& cov_a,
                                                    const Eigen::Isometry3d& b,
                                                    const Eigen::Matrix<double, 6, 6>& cov_b);

// Whether a message covariance can be used as one: finite, symmetric (to 1e-9 of its largest
// entry) and positive definite. The ROS conventions for "unknown" (all zeros, or -1 in the first
// entry) and publishers' placeholders (e.g. a matrix of 0.01 * index) fail it.
bool IsUsableCovariance(const Eigen::Matrix<double, 6, 6>& covariance);

// The covariance of the increment prev^-1 * cur from the two absolute pose covariances of a
// dead-reckoning odometry (the pose a random walk of independent increments): inverts
// cov_cur = F cov_prev F^T + A cov_inc A^T (ComposeMotionCovariance with a = odom_from_prev,
// b = the increment) for cov_inc. False, and `out` untouched, when either covariance is missing
// or unusable, or the difference is not positive definite with every variance above 1e-9 of the
// current one: an odometry that publishes a constant covariance (many do) says nothing about its
// increments.
bool IncrementCovarianceFromPoses(const PoseOdometrySample& prev, const PoseOdometrySample& cur,
                                  Eigen::Matrix<double, 6, 6>* out);

// The covariance of the increment from `last` through `samples` from the twist covariances: each
// sample's velocity is the mean over its interval dt (since the previous sample), independent from
// one message to the next, so that interval's motion has covariance cov_twist * dt^2 (first order;
// the variance of a distance, m^2: cov_twist * dt, robot_localization's, is a rate); the
// intervals are composed with ComposeMotionCovariance along the measured poses. False, and `out`
// untouched, when a sample has no usable twist covariance or `samples` is empty.
bool IncrementCovarianceFromTwists(const PoseOdometrySample& last,
                                   const std::vector<PoseOdometrySample>& samples,
                                   Eigen::Matrix<double, 6, 6>* out);

// The increment from `last` (the previous frame's last sample) through `samples` (this frame's,
// in time order): last.odom_from_robot^-1 * samples.back().odom_from_robot (the identity when
// `samples` is empty), kind kPoses. Covariance: from the pose covariances when usable, else from
// the twist covariances, else none (has_covariance false).
OdometryIncrement PoseOdometryIncrement(const PoseOdometrySample& last,
                                        const std::vector<PoseOdometrySample>& samples);

}  // namespace stereobench

#endif  // STEREOBENCH_KINEMATICS_H_
