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

}  // namespace stereobench

#endif  // STEREOBENCH_KINEMATICS_H_
