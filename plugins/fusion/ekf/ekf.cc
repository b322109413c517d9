// Fusion `ekf`: the feature-map paper's extended Kalman filter, the robot pose predicted from
// differential-drive encoder kinematics and corrected with the vision motion estimate. Two
// filters share the plugin:
//
// planar: false (default), the 6-DoF filter. State: the robot pose in 3D, s = (x, y, z, roll,
// pitch, yaw), world_from_robot = [Rz(yaw) Ry(pitch) Rx(roll) | (x, y, z)] (Z-Y-X Euler angles,
// roll about the robot's x, pitch about its y, yaw about the world z). The chart is singular at
// pitch = +-90 deg (roll and yaw then turn about the same axis and the Euler-rate Jacobian has
// 1 / cos(pitch)); a ground robot, and EuRoC's MAV, stay tens of degrees away from it. Yaw is
// kept so that covariance_xy_theta is the filter's own (x, y, yaw) block; roll and yaw are wrapped
// to (-pi, pi] after every frame.
// - Prediction, per encoder sample: the planar differential-drive increment of WheelDelta() (exact
//   arc: dx, dy, dtheta) applied in the robot's current frame, p += R (dx, dy, 0) and
//   R <- R Rz(dtheta), so that on a slope the robot moves along its own tilted x axis and climbs,
//   and on flat ground the mean equals encoder dead reckoning. Wheel travel noise as in the planar
//   filter, mapped through the midpoint-arc Jacobian in the robot frame and then into the state.
//   The encoders say nothing about the robot's motion along its own z axis or about changes of
//   roll and pitch: both are random walks with variance proportional to the distance travelled
//   (z_var_m2_per_m along the robot's z axis, tilt_var_rad2_per_m on roll and on pitch), so a
//   standing robot neither sinks nor tilts, and vision fills in what the encoders cannot see.
// - Prediction without encoders (no RobotModel, or no sample ever): constant velocity, the
//   previous frame's fused 6-DoF increment (scaled by the ratio of the frame intervals) applied
//   in the robot frame; identity on the first frame after the start. Process noise per frame:
//   no_odometry_sigma_m^2 on x, y, z and no_odometry_sigma_rad^2 on roll, pitch, yaw. A
//   vision-only run then chains the vision increments (the prediction is loose, vision wins)
//   while the gate still refuses increments metres or radians away from the previous one.
// - Update on the relative motion with stochastic cloning, as in the planar filter, now 6-DoF:
//   z = robot_prev_from_robot_cur, h = [R_prev^T (p_cur - p_prev); R_prev^T R_cur], residual
//   [t_z - t_h; Log(R_z R_h^T)] (rotation vector in the previous robot frame, the convention of
//   RobotMotionEstimate::covariance). Measurement noise: the estimator's 6x6 covariance when it
//   has one and use_vision_covariance is set, else diag(vision_sigma_m^2 x3, vision_sigma_rad^2
//   x3). Gate: Mahalanobis^2 above gate_chi2_6dof (chi^2 6 dof 99%: 16.81) rejects the frame.
//   The update is iterated (IEKF, at most kMaxIterations relinearisations) so that a large
//   innovation lands on the measurement despite the charts' curvature; the relinearisation is
//   confined to the relative motion (the map from the state to it keeps its Jacobian at the
//   prior), so that the update never sees a rigid motion of the clone and the current pose
//   together, which no relative measurement can (see UpdateVision3d).
// - Jacobians: analytic in the positions and wheel travels, central differences in the six Euler
//   angles of the clone and the current pose (a few 3x3 rotations per column).
// - vision_model: absolute (the feature-map paper's): "the position calculated by stereo images
//   is used for compensating the position calculated by kinematics. The compensated position is
//   updated as the position of the current frame". The vision increment is taken as measured
//   from the previous fused pose (icp_map's anchor: fused registers each frame against the map
//   from there), so z = world_from_robot_prev_fused * robot_prev_from_robot_cur is the robot's
//   absolute pose in the map's (first frame's) frame, and the update is on the current pose
//   alone: residual [t_z - p; Log(R_z R^T)] (rotation vector in the world frame), noise
//   diag(vision_sigma_m^2 x3, vision_sigma_rad^2 x3) (or the estimator's covariance, which is
//   about the increment's frame and so only approximately the absolute one's), gated at
//   gate_chi2_6dof on the innovation covariance P + R. The clone is not used. The prediction's
//   covariance now grows with the distance driven until vision bounds it: the map, not the last
//   frame, is the reference. With an estimator that chains its own increments instead (anchor:
//   estimate), z is that chain re-based on the fused pose: a relative measurement treated as an
//   absolute one (no cross-correlation with the previous pose); use vision_model: increment there.
//   vision_model: increment (default) is the update below.
// - Prediction from odometry poses (a sequence without ticks: FusionInput::odometry_increment,
//   e.g. a robot's nav_msgs/Odometry): the increment M = [R_M | t_M] applied in the robot frame,
//   p += R t_M, R <- R R_M, with the increment's noise (below) mapped into the state. Ticks, when
//   the sequence has them, keep the per-wheel model above.
// state: pose_velocity is refused here: with encoders v and omega are only re-derived from the
// wheel travel (they feed nothing back into the pose), and without encoders the previous fused
// 6-DoF increment already is the constant-velocity prediction that the planar v, omega provide.
//
// planar: true, the papers' 3-state filter, unchanged:
// State: x, y, theta (state: pose), or x, y, theta, v, omega (state: pose_velocity).
//
// Prediction, per encoder sample: the exact arc of WheelDelta() moves the pose, so that without
// vision the filter's mean equals encoder dead reckoning. Wheel travel noise follows the usual
// model of variance proportional to distance, sigma_l^2 = k_l |d_l| + floor^2 (likewise right),
// mapped through the midpoint-arc Jacobian. With pose_velocity, v and omega are re-derived every
// frame from the same wheel travel divided by the frame interval (so they share its noise);
// without encoders they follow a constant-velocity model with random-walk accelerations, and a
// pose-only filter without encoders grows its covariance by no_odometry_sigma_* per frame.
//
// Prediction from odometry poses (no ticks): the planar part (dx, dy, dtheta) of the increment
// applied like an encoder arc, its noise the (tx, ty, rz) block of the increment noise below;
// with pose_velocity, v = dx / dt and omega = dtheta / dt.
//
// Odometry increment noise, both filters: the increment's own covariance (the host's, from the
// messages' pose or twist covariances when they are usable, docs/rosbag.md) when it has one and
// use_odometry_covariance is set; else from the parameters, for an increment of length d (m)
// turning by a (rad): variance odometry_var_m2_per_m d + odometry_sigma_floor_m^2 on each
// translation axis, odometry_var_rad2_per_rad a + odometry_var_rad2_per_m d +
// odometry_sigma_floor_rad^2 on each rotation axis (uncorrelated).
//
// vision_model: absolute, planar: z = (x, y, theta) of world_from_robot_prev_fused *
// increment, h = the current pose (x, y, theta), noise diag(vision_sigma_m^2, vision_sigma_m^2,
// vision_sigma_rad^2) (or the covariance's tx, ty, rz block), gate gate_chi2.
//
// Update, formulated on the relative motion (stochastic cloning): the vision estimate measures the
// increment z = (dx, dy, dtheta) from the previous frame's pose to the current one, in the
// previous robot frame. The previous pose is cloned into the state before prediction, so
// h(x_prev, x_cur) = [R(theta_prev)^T (p_cur - p_prev); theta_cur - theta_prev] with the correct
// correlations; the innovation covariance is then encoder noise + vision noise, not the ever
// growing absolute covariance (which would make the filter trust vision more and more). The clone
// is marginalised after the update. Measurement noise: diag(vision_sigma_m^2, vision_sigma_m^2,
// vision_sigma_rad^2), or the estimator's covariance (rows/cols tx, ty, rz) when it has one and
// use_vision_covariance is set. Innovations with Mahalanobis distance^2 above gate_chi2 (chi^2,
// 3 dof, 99%: 11.34) are rejected: the frame keeps the prediction and reports vision_rejected.
#include "stereobench/error.h"
#include "stereobench/kinematics.h"
#include "stereobench/plugin.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace stereobench {
namespace {

double WrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector12d = Eigen::Matrix<double, 12, 1>;
using Matrix12d = Eigen::Matrix<double, 12, 12>;

// Layout of the 6-DoF pose in the state, and of the augmented state [clone; current pose].
constexpr int kPos = 0;            // x, y, z (m), world frame
constexpr int kAng = 3;            // roll, pitch, yaw (rad)
constexpr int kCur = 6;            // offset of the current pose in the augmented state
constexpr double kStepRad = 1e-6;  // central-difference step of the numeric Jacobians
constexpr int kMaxIterations = 5;  // of the iterated vision update

// Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d RotationFromRpy(const Eigen::Vector3d& rpy) {
  const double cr = std::cos(rpy(0)), sr = std::sin(rpy(0));
  const double cp = std::cos(rpy(1)), sp = std::sin(rpy(1));
  const double cy = std::cos(rpy(2)), sy = std::sin(rpy(2));
  Eigen::Matrix3d r;
  r << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return r;
}

// The inverse of RotationFromRpy, with pitch in [-pi/2, pi/2]; at the singularity (pitch +-90 deg)
// roll is set to 0 and the whole turn about the vertical goes to yaw.
Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& r) {
  const double pitch = std::atan2(-r(2, 0), std::hypot(r(2, 1), r(2, 2)));
  if (std::hypot(r(0, 0), r(1, 0)) < 1e-12) {
    return Eigen::Vector3d(0.0, pitch, std::atan2(-r(0, 1), r(1, 1)));
  }
  return Eigen::Vector3d(std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0)));
}

// Difference of two Euler triples, roll and yaw wrapped.
Eigen::Vector3d RpyMinus(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Eigen::Vector3d(WrapAngle(a(0) - b(0)), a(1) - b(1), WrapAngle(a(2) - b(2)));
}

// Rotation vector of `r` (SO(3) logarithm), accurate for small angles.
Eigen::Vector3d LogRotation(const Eigen::Matrix3d& r) {
  Eigen::Quaterniond q(r);
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double n = q.vec().norm();
  if (n < 1e-12) return 2.0 * q.vec() / q.w();
  return q.vec() * (2.0 * std::atan2(n, q.w()) / n);
}

// `motion` with its rotation angle and translation multiplied by `scale`.
Eigen::Isometry3d ScaleMotion(const Eigen::Isometry3d& motion, double scale) {
  const Eigen::AngleAxisd aa(motion.linear());
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::AngleAxisd(aa.angle() * scale, aa.axis()).toRotationMatrix();
  out.translation() = motion.translation() * scale;
  return out;
}

Eigen::Isometry3d PoseFromState(const Vector6d& s) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = RotationFromRpy(s.segment<3>(kAng));
  pose.translation() = s.segment<3>(kPos);
  return pose;
}

class Ekf : public Fusion {
 public:
  // What the schema cannot say; `stereobench validate` reports it at the key (plugin.h).
  static std::vector<ParamProblem> Validate(const ParamValues& p) {
    std::vector<ParamProblem> problems;
    if (!p.GetBool("planar") && p.GetString("state") == "pose_velocity") {
      problems.push_back(
          {"state",
           "pose_velocity (x, y, theta, v, omega) is the planar filter's; set planar: true, or "
           "keep state: pose for the 6-DoF filter, whose prediction without encoders is the "
           "previous frame's fused increment"});
    }
    // A standing robot's increment would be exact, and a straight run's heading too: the filter
    // would then never let vision correct the odometry.
    if (p.GetDouble("odometry_var_m2_per_m") == 0 && p.GetDouble("odometry_sigma_floor_m") == 0) {
      problems.push_back({"odometry_sigma_floor_m",
                          "is 0 with odometry_var_m2_per_m = 0: odometry increments would have no "
                          "translation noise; set either > 0"});
    }
    if (p.GetDouble("odometry_var_rad2_per_rad") == 0 &&
        p.GetDouble("odometry_var_rad2_per_m") == 0 &&
        p.GetDouble("odometry_sigma_floor_rad") == 0) {
      problems.push_back({"odometry_sigma_floor_rad",
                          "is 0 with odometry_var_rad2_per_rad = odometry_var_rad2_per_m = 0: "
                          "odometry increments would have no rotation noise; set one > 0"});
    }
    return problems;
  }

  Ekf(const ParamValues& p, const HostServices& /*host*/) {
    planar_ = p.GetBool("planar");
    n_ = p.GetString("state") == "pose_velocity" ? 5 : 3;
    ThrowIfInvalid("ekf", Validate(p));
    z_var_m2_per_m_ = p.GetDouble("z_var_m2_per_m");
    tilt_var_rad2_per_m_ = p.GetDouble("tilt_var_rad2_per_m");
    gate_chi2_6dof_ = p.GetDouble("gate_chi2_6dof");
    k_l_ = p.GetDouble("k_l");
    k_r_ = p.GetDouble("k_r");
    floor_m_ = p.GetDouble("wheel_sigma_floor_m");
    vision_sigma_m_ = p.GetDouble("vision_sigma_m");
    vision_sigma_rad_ = p.GetDouble("vision_sigma_rad");
    use_vision_covariance_ = p.GetBool("use_vision_covariance");
    absolute_ = p.GetString("vision_model") == "absolute";
    gate_chi2_ = p.GetDouble("gate_chi2");
    no_odometry_sigma_m_ = p.GetDouble("no_odometry_sigma_m");
    no_odometry_sigma_rad_ = p.GetDouble("no_odometry_sigma_rad");
    accel_sigma_mps2_ = p.GetDouble("accel_sigma_mps2");
    alpha_sigma_radps2_ = p.GetDouble("alpha_sigma_radps2");
    initial_velocity_sigma_ = p.GetDouble("initial_velocity_sigma");
    use_odometry_covariance_ = p.GetBool("use_odometry_covariance");
    odometry_var_m2_per_m_ = p.GetDouble("odometry_var_m2_per_m");
    odometry_var_rad2_per_rad_ = p.GetDouble("odometry_var_rad2_per_rad");
    odometry_var_rad2_per_m_ = p.GetDouble("odometry_var_rad2_per_m");
    odometry_floor_m_ = p.GetDouble("odometry_sigma_floor_m");
    odometry_floor_rad_ = p.GetDouble("odometry_sigma_floor_rad");
    x_ = Eigen::VectorXd::Zero(n_);
    p_ = Eigen::MatrixXd::Zero(n_, n_);
  }

  FusionOutput Update(const FusionInput& input) override {
    return planar_ ? UpdatePlanar(input) : Update3d(input);
  }

 private:
  // ------------------------------------------------------------------------------------------
  // The papers' planar filter (planar: true).

  FusionOutput UpdatePlanar(const FusionInput& input) {
    FusionOutput out;
    const bool has_samples =
        input.robot != nullptr && input.odometry != nullptr && !input.odometry->empty();
    if (input.first_frame) {
      x_.setZero();
      p_.setZero();
      if (n_ == 5) {
        p_(3, 3) = p_(4, 4) = initial_velocity_sigma_ * initial_velocity_sigma_;
      }
      if (has_samples) {
        last_ = input.odometry->back();
        has_last_ = true;
      }
      prev_t_ns_ = input.t_ns;
      return Output(out);
    }
    const double dt = std::max(0.0, (input.t_ns - prev_t_ns_) * 1e-9);
    prev_t_ns_ = input.t_ns;

    // Augmented state: [previous pose (clone); current state].
    const int m = 3 + n_;
    xa_.resize(m);
    xa_.head<3>() = x_.head<3>();
    xa_.tail(n_) = x_;
    pa_.resize(m, m);
    pa_.topLeftCorner(3, 3) = p_.topLeftCorner(3, 3);
    pa_.topRightCorner(3, n_) = p_.topRows(3);
    pa_.bottomLeftCorner(n_, 3) = p_.leftCols(3);
    pa_.bottomRightCorner(n_, n_) = p_;

    if (input.robot != nullptr && (has_samples || has_last_)) {
      PredictEncoders(*input.robot, has_samples ? *input.odometry : no_samples_, dt);
    } else if (input.robot == nullptr && input.odometry_increment != nullptr) {
      PredictIncrement(*input.odometry_increment, dt);
    } else {
      PredictWithoutEncoders(dt);
    }

    if (input.vision != nullptr && input.vision->valid) {
      if (absolute_ ? UpdateVisionAbsolute(*input.vision) : UpdateVision(*input.vision)) {
        out.vision_used = true;
      } else {
        out.vision_rejected = true;
      }
    }
    x_ = xa_.tail(n_);
    x_(2) = WrapAngle(x_(2));
    p_ = pa_.bottomRightCorner(n_, n_);
    p_ = 0.5 * (p_ + p_.transpose());
    return Output(out);
  }

  FusionOutput& Output(FusionOutput& out) const {
    out.world_from_robot = PlanarPose(x_(0), x_(1), x_(2));
    out.covariance_xy_theta = p_.topLeftCorner(3, 3);
    return out;
  }

  void PredictEncoders(const RobotModel& robot, const std::vector<WheelOdometrySample>& samples,
                       double dt) {
    const int o = 3;  // offset of the current state in the augmented one
    const bool velocity = n_ == 5 && dt > 0;
    if (n_ == 5) {
      // v and omega are rebuilt from this frame's wheel travel: reset them (and their
      // correlations) and accumulate.
      xa_(o + 3) = xa_(o + 4) = 0.0;
      pa_.row(o + 3).setZero();
      pa_.row(o + 4).setZero();
      pa_.col(o + 3).setZero();
      pa_.col(o + 4).setZero();
      if (!velocity) {
        pa_(o + 3, o + 3) = pa_(o + 4, o + 4) = initial_velocity_sigma_ * initial_velocity_sigma_;
      }
    }
    const double m_per_tick = 2.0 * M_PI * robot.wheel_radius_m / robot.ticks_per_rev;
    const double b = robot.wheel_base_m;
    WheelOdometrySample prev = has_last_ ? last_ : samples.front();
    const int m = 3 + n_;
    for (const WheelOdometrySample& s : samples) {
      const int64_t dl_ticks = s.left_ticks - prev.left_ticks;
      const int64_t dr_ticks = s.right_ticks - prev.right_ticks;
      prev = s;
      const double dl = dl_ticks * m_per_tick, dr = dr_ticks * m_per_tick;
      const PlanarDelta d = WheelDelta(robot, dl_ticks, dr_ticks);
      const double theta = xa_(o + 2);
      const double c = std::cos(theta), sn = std::sin(theta);
      // Mean: exact arc.
      xa_(o + 0) += c * d.dx_m - sn * d.dy_m;
      xa_(o + 1) += sn * d.dx_m + c * d.dy_m;
      xa_(o + 2) += d.dtheta_rad;
      // Jacobians (midpoint arc): F wrt the current pose's heading, G wrt the wheel travels.
      Eigen::MatrixXd f = Eigen::MatrixXd::Identity(m, m);
      f(o + 0, o + 2) = -sn * d.dx_m - c * d.dy_m;
      f(o + 1, o + 2) = c * d.dx_m - sn * d.dy_m;
      const double ds = 0.5 * (dl + dr);
      const double phi = theta + 0.5 * d.dtheta_rad;
      const double cp = std::cos(phi), sp = std::sin(phi);
      Eigen::MatrixXd g = Eigen::MatrixXd::Zero(m, 2);
      g(o + 0, 0) = 0.5 * cp + ds / (2 * b) * sp;
      g(o + 0, 1) = 0.5 * cp - ds / (2 * b) * sp;
      g(o + 1, 0) = 0.5 * sp - ds / (2 * b) * cp;
      g(o + 1, 1) = 0.5 * sp + ds / (2 * b) * cp;
      g(o + 2, 0) = -1.0 / b;
      g(o + 2, 1) = 1.0 / b;
      if (velocity) {
        xa_(o + 3) += ds / dt;
        xa_(o + 4) += d.dtheta_rad / dt;
        g(o + 3, 0) = g(o + 3, 1) = 0.5 / dt;
        g(o + 4, 0) = -1.0 / (b * dt);
        g(o + 4, 1) = 1.0 / (b * dt);
      }
      Eigen::Matrix2d q = Eigen::Matrix2d::Zero();
      q(0, 0) = k_l_ * std::abs(dl) + floor_m_ * floor_m_;
      q(1, 1) = k_r_ * std::abs(dr) + floor_m_ * floor_m_;
      pa_ = f * pa_ * f.transpose() + g * q * g.transpose();
    }
    if (!samples.empty()) {
      last_ = samples.back();
      has_last_ = true;
    }
  }

  // The odometry increment's noise, 6x6 (see the header): its covariance, or the parameters'.
  Matrix6d OdometryNoise6(const OdometryIncrement& inc) const {
    if (use_odometry_covariance_ && inc.has_covariance) {
      return 0.5 * (inc.covariance + inc.covariance.transpose());
    }
    const double d = inc.robot_prev_from_robot_cur.translation().norm();
    const double a = Eigen::AngleAxisd(inc.robot_prev_from_robot_cur.linear()).angle();
    const double vt = odometry_var_m2_per_m_ * d + odometry_floor_m_ * odometry_floor_m_;
    const double vr = odometry_var_rad2_per_rad_ * std::abs(a) + odometry_var_rad2_per_m_ * d +
                      odometry_floor_rad_ * odometry_floor_rad_;
    return (Vector6d() << vt, vt, vt, vr, vr, vr).finished().asDiagonal();
  }

  // Planar prediction from an odometry increment (no ticks): its (dx, dy, dtheta) applied at the
  // current heading, like an encoder arc.
  void PredictIncrement(const OdometryIncrement& inc, double dt) {
    const int o = 3;
    const int m = 3 + n_;
    double dx, dy, dtheta;
    PlanarFromPose(inc.robot_prev_from_robot_cur, &dx, &dy, &dtheta);
    const Matrix6d q6 = OdometryNoise6(inc);
    const int idx[3] = {0, 1, 5};  // tx, ty, rotation about z
    Eigen::Matrix3d q;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) q(i, j) = q6(idx[i], idx[j]);
    }
    const double theta = xa_(o + 2);
    const double c = std::cos(theta), sn = std::sin(theta);
    xa_(o + 0) += c * dx - sn * dy;
    xa_(o + 1) += sn * dx + c * dy;
    xa_(o + 2) += dtheta;
    Eigen::MatrixXd f = Eigen::MatrixXd::Identity(m, m);
    f(o + 0, o + 2) = -sn * dx - c * dy;
    f(o + 1, o + 2) = c * dx - sn * dy;
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(m, 3);
    g(o + 0, 0) = c;
    g(o + 0, 1) = -sn;
    g(o + 1, 0) = sn;
    g(o + 1, 1) = c;
    g(o + 2, 2) = 1.0;
    if (n_ == 5) {
      // v and omega re-derived from the increment, as from the wheel travel.
      for (int k : {o + 3, o + 4}) {
        xa_(k) = 0.0;
        pa_.row(k).setZero();
        pa_.col(k).setZero();
        f(k, k) = 0.0;
      }
      if (dt > 0) {
        xa_(o + 3) = dx / dt;
        xa_(o + 4) = dtheta / dt;
        g(o + 3, 0) = 1.0 / dt;
        g(o + 4, 2) = 1.0 / dt;
      } else {
        pa_(o + 3, o + 3) = pa_(o + 4, o + 4) = initial_velocity_sigma_ * initial_velocity_sigma_;
        f(o + 3, o + 3) = f(o + 4, o + 4) = 1.0;
      }
    }
    pa_ = f * pa_ * f.transpose() + g * q * g.transpose();
  }

  void PredictWithoutEncoders(double dt) {
    const int o = 3;
    const int m = 3 + n_;
    if (n_ == 3) {
      pa_(o + 0, o + 0) += no_odometry_sigma_m_ * no_odometry_sigma_m_;
      pa_(o + 1, o + 1) += no_odometry_sigma_m_ * no_odometry_sigma_m_;
      pa_(o + 2, o + 2) += no_odometry_sigma_rad_ * no_odometry_sigma_rad_;
      return;
    }
    // Constant velocity (unicycle) with random-walk accelerations.
    const double theta = xa_(o + 2), v = xa_(o + 3), w = xa_(o + 4);
    const double c = std::cos(theta), sn = std::sin(theta);
    xa_(o + 0) += v * dt * c;
    xa_(o + 1) += v * dt * sn;
    xa_(o + 2) += w * dt;
    Eigen::MatrixXd f = Eigen::MatrixXd::Identity(m, m);
    f(o + 0, o + 2) = -v * dt * sn;
    f(o + 0, o + 3) = dt * c;
    f(o + 1, o + 2) = v * dt * c;
    f(o + 1, o + 3) = dt * sn;
    f(o + 2, o + 4) = dt;
    pa_ = f * pa_ * f.transpose();
    pa_(o + 3, o + 3) += accel_sigma_mps2_ * accel_sigma_mps2_ * dt * dt;
    pa_(o + 4, o + 4) += alpha_sigma_radps2_ * alpha_sigma_radps2_ * dt * dt;
  }

  // The planar vision noise (tx, ty, yaw): the estimate's covariance when it has one and the
  // filter may use it, else vision_sigma_m / vision_sigma_rad.
  Eigen::Matrix3d PlanarVisionNoise(const RobotMotionEstimate& vision) const {
    Eigen::Matrix3d r;
    if (use_vision_covariance_ && vision.has_covariance) {
      const int idx[3] = {0, 1, 5};  // tx, ty, rotation about z
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) r(i, j) = vision.covariance(idx[i], idx[j]);
      }
      r += 1e-12 * Eigen::Matrix3d::Identity();
    } else {
      r = Eigen::Vector3d(vision_sigma_m_ * vision_sigma_m_, vision_sigma_m_ * vision_sigma_m_,
                          vision_sigma_rad_ * vision_sigma_rad_)
              .asDiagonal();
    }
    return r;
  }

  // The planar filter's measurement update with innovation y, Jacobian hj and noise r on the
  // augmented state; false (nothing changed) when the innovation is gated out.
  bool GatedPlanarUpdate(const Eigen::Vector3d& y, const Eigen::MatrixXd& hj,
                         const Eigen::Matrix3d& r) {
    const int m = 3 + n_;  // the augmented state: the previous pose, then the current state
    const Eigen::Matrix3d s = hj * pa_ * hj.transpose() + r;
    const Eigen::LDLT<Eigen::Matrix3d> s_ldlt(s);
    const double d2 = y.dot(s_ldlt.solve(y));
    if (!std::isfinite(d2) || (gate_chi2_ > 0 && d2 > gate_chi2_)) return false;
    const Eigen::MatrixXd k = pa_ * hj.transpose() * s_ldlt.solve(Eigen::Matrix3d::Identity());
    xa_ += k * y;
    // Joseph form: stays symmetric positive semi-definite with tiny vision variances.
    const Eigen::MatrixXd i_kh = Eigen::MatrixXd::Identity(m, m) - k * hj;
    pa_ = i_kh * pa_ * i_kh.transpose() + k * r * k.transpose();
    return true;
  }

  // Returns false when the innovation is gated out.
  bool UpdateVision(const RobotMotionEstimate& vision) {
    const int o = 3;
    const int m = 3 + n_;
    double zx, zy, zt;
    PlanarFromPose(vision.robot_prev_from_robot_cur, &zx, &zy, &zt);
    const Eigen::Vector3d z(zx, zy, zt);
    const Eigen::Matrix3d r = PlanarVisionNoise(vision);
    const double tp = xa_(2);
    const double c = std::cos(tp), sn = std::sin(tp);
    const double ex = xa_(o + 0) - xa_(0), ey = xa_(o + 1) - xa_(1);
    const Eigen::Vector3d h(c * ex + sn * ey, -sn * ex + c * ey, WrapAngle(xa_(o + 2) - tp));
    Eigen::MatrixXd hj = Eigen::MatrixXd::Zero(3, m);
    // d/d previous pose
    hj(0, 0) = -c;
    hj(0, 1) = -sn;
    hj(0, 2) = -sn * ex + c * ey;
    hj(1, 0) = sn;
    hj(1, 1) = -c;
    hj(1, 2) = -c * ex - sn * ey;
    hj(2, 2) = -1;
    // d/d current pose
    hj(0, o + 0) = c;
    hj(0, o + 1) = sn;
    hj(1, o + 0) = -sn;
    hj(1, o + 1) = c;
    hj(2, o + 2) = 1;
    Eigen::Vector3d y = z - h;
    y(2) = WrapAngle(y(2));
    return GatedPlanarUpdate(y, hj, r);
  }

  // vision_model: absolute, planar filter. Returns false when the innovation is gated out.
  bool UpdateVisionAbsolute(const RobotMotionEstimate& vision) {
    const int o = 3;
    const int m = 3 + n_;
    // The previous fused pose is the clone (xa_.head<3>()), the increment is measured from it.
    double zx, zy, zt;
    PlanarFromPose(PlanarPose(xa_(0), xa_(1), xa_(2)) * vision.robot_prev_from_robot_cur, &zx, &zy,
                   &zt);
    const Eigen::Matrix3d r = PlanarVisionNoise(vision);
    Eigen::Vector3d y(zx - xa_(o + 0), zy - xa_(o + 1), WrapAngle(zt - xa_(o + 2)));
    Eigen::MatrixXd hj = Eigen::MatrixXd::Zero(3, m);
    hj(0, o + 0) = hj(1, o + 1) = hj(2, o + 2) = 1.0;
    return GatedPlanarUpdate(y, hj, r);
  }

  // ------------------------------------------------------------------------------------------
  // The 6-DoF filter (planar: false).

  FusionOutput Update3d(const FusionInput& input) {
    FusionOutput out;
    const bool has_samples =
        input.robot != nullptr && input.odometry != nullptr && !input.odometry->empty();
    if (input.first_frame) {
      s_.setZero();
      ps_.setZero();
      motion_ = Eigen::Isometry3d::Identity();
      motion_dt_ = 0.0;
      if (has_samples) {
        last_ = input.odometry->back();
        has_last_ = true;
      }
      prev_t_ns_ = input.t_ns;
      return Output3d(out);
    }
    const double dt = std::max(0.0, (input.t_ns - prev_t_ns_) * 1e-9);
    prev_t_ns_ = input.t_ns;
    const Eigen::Isometry3d world_from_prev = PoseFromState(s_);

    // Augmented state: [previous pose (clone); current pose].
    sa_ << s_, s_;
    pa3_ << ps_, ps_, ps_, ps_;

    if (input.robot != nullptr && (has_samples || has_last_)) {
      PredictEncoders3d(*input.robot, has_samples ? *input.odometry : no_samples_);
    } else if (input.robot == nullptr && input.odometry_increment != nullptr) {
      PredictIncrement3d(*input.odometry_increment);
    } else {
      PredictConstantVelocity3d(dt);
    }

    if (input.vision != nullptr && input.vision->valid) {
      if (absolute_ ? UpdateVisionAbsolute3d(*input.vision, world_from_prev)
                    : UpdateVision3d(*input.vision)) {
        out.vision_used = true;
      } else {
        out.vision_rejected = true;
      }
    }
    s_ = sa_.tail<6>();
    s_.segment<3>(kAng) = RpyFromRotation(RotationFromRpy(s_.segment<3>(kAng)));
    ps_ = pa3_.bottomRightCorner<6, 6>();
    ps_ = 0.5 * (ps_ + ps_.transpose());
    // The fused increment, for the constant-velocity prediction of a frame without encoders.
    motion_ = world_from_prev.inverse() * PoseFromState(s_);
    motion_dt_ = dt;
    return Output3d(out);
  }

  FusionOutput& Output3d(FusionOutput& out) const {
    out.world_from_robot = PoseFromState(s_);
    const int idx[3] = {kPos + 0, kPos + 1, kAng + 2};  // x, y, yaw
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) out.covariance_xy_theta(i, j) = ps_(idx[i], idx[j]);
    }
    return out;
  }

  // Moves the current pose of the augmented state by `motion` (in the robot frame) and returns
  // the Jacobian of the new augmented state with respect to the old one (identity but for the
  // current pose's dependence on its own Euler angles, taken by central differences).
  Matrix12d MoveCurrentPose(const Eigen::Vector3d& t_m, const Eigen::Matrix3d& r) {
    const Eigen::Vector3d ang = sa_.segment<3>(kCur + kAng);
    Matrix12d f = Matrix12d::Identity();
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector3d plus = ang, minus = ang;
      plus(i) += kStepRad;
      minus(i) -= kStepRad;
      const Eigen::Matrix3d rp = RotationFromRpy(plus), rm = RotationFromRpy(minus);
      f.block<3, 1>(kCur + kPos, kCur + kAng + i) = (rp - rm) * t_m / (2 * kStepRad);
      f.block<3, 1>(kCur + kAng, kCur + kAng + i) =
          RpyMinus(RpyFromRotation(rp * r), RpyFromRotation(rm * r)) / (2 * kStepRad);
    }
    const Eigen::Matrix3d world_r = RotationFromRpy(ang);
    sa_.segment<3>(kCur + kPos) += world_r * t_m;
    sa_.segment<3>(kCur + kAng) = RpyFromRotation(world_r * r);
    return f;
  }

  void PredictEncoders3d(const RobotModel& robot, const std::vector<WheelOdometrySample>& samples) {
    const double m_per_tick = 2.0 * M_PI * robot.wheel_radius_m / robot.ticks_per_rev;
    const double b = robot.wheel_base_m;
    WheelOdometrySample prev = has_last_ ? last_ : samples.front();
    for (const WheelOdometrySample& s : samples) {
      const int64_t dl_ticks = s.left_ticks - prev.left_ticks;
      const int64_t dr_ticks = s.right_ticks - prev.right_ticks;
      prev = s;
      const double dl = dl_ticks * m_per_tick, dr = dr_ticks * m_per_tick;
      const PlanarDelta d = WheelDelta(robot, dl_ticks, dr_ticks);
      const Eigen::Matrix3d world_r = RotationFromRpy(sa_.segment<3>(kCur + kAng));
      // Mean: the exact arc in the robot's (tilted) frame.
      const Matrix12d f = MoveCurrentPose(
          Eigen::Vector3d(d.dx_m, d.dy_m, 0.0),
          Eigen::AngleAxisd(d.dtheta_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix());
      // Wheel travels -> (dx, dy, dtheta) in the robot frame (midpoint arc) -> state.
      const double ds = 0.5 * (dl + dr);
      const double half = 0.5 * d.dtheta_rad;
      const double ch = std::cos(half), sh = std::sin(half), k = ds / (2 * b);
      Eigen::Matrix<double, 3, 2> w;
      w << 0.5 * ch + k * sh, 0.5 * ch - k * sh,  //
          0.5 * sh - k * ch, 0.5 * sh + k * ch,   //
          -1.0 / b, 1.0 / b;
      // d(roll, pitch, yaw) / d(rotation about the robot's z axis), at the new attitude.
      const double roll = sa_(kCur + kAng + 0), pitch = sa_(kCur + kAng + 1);
      Eigen::Matrix<double, 6, 3> j = Eigen::Matrix<double, 6, 3>::Zero();
      j.block<3, 1>(kPos, 0) = world_r.col(0);
      j.block<3, 1>(kPos, 1) = world_r.col(1);
      j.block<3, 1>(kAng, 2) = Eigen::Vector3d(std::cos(roll) * std::tan(pitch), -std::sin(roll),
                                               std::cos(roll) / std::cos(pitch));
      Eigen::Matrix<double, 12, 2> g = Eigen::Matrix<double, 12, 2>::Zero();
      g.bottomRows<6>() = j * w;
      Eigen::Matrix2d q = Eigen::Matrix2d::Zero();
      q(0, 0) = k_l_ * std::abs(dl) + floor_m_ * floor_m_;
      q(1, 1) = k_r_ * std::abs(dr) + floor_m_ * floor_m_;
      pa3_ = f * pa3_ * f.transpose() + g * q * g.transpose();
      // What the encoders cannot see: motion along the robot's z axis, roll and pitch changes.
      const double travel_m = std::abs(ds);
      const Eigen::Vector3d up = world_r.col(2);
      pa3_.block<3, 3>(kCur + kPos, kCur + kPos) +=
          z_var_m2_per_m_ * travel_m * up * up.transpose();
      pa3_(kCur + kAng + 0, kCur + kAng + 0) += tilt_var_rad2_per_m_ * travel_m;
      pa3_(kCur + kAng + 1, kCur + kAng + 1) += tilt_var_rad2_per_m_ * travel_m;
    }
    if (!samples.empty()) {
      last_ = samples.back();
      has_last_ = true;
    }
  }

  // 6-DoF prediction from an odometry increment (no ticks): the pose moved by it in the robot
  // frame, its noise [dt; dw] (previous robot frame) mapped to the state: the position by the
  // current attitude R, the rotation as Exp(R dw) on the world side, then into the Euler angles
  // at the new attitude (central differences).
  void PredictIncrement3d(const OdometryIncrement& inc) {
    const Eigen::Matrix3d world_r = RotationFromRpy(sa_.segment<3>(kCur + kAng));
    const Matrix12d f = MoveCurrentPose(inc.robot_prev_from_robot_cur.translation(),
                                        inc.robot_prev_from_robot_cur.linear());
    const Eigen::Matrix3d r_new = RotationFromRpy(sa_.segment<3>(kCur + kAng));
    Eigen::Matrix3d e;  // d(roll, pitch, yaw) / d(world rotation vector) at the new attitude
    for (int i = 0; i < 3; ++i) {
      const Eigen::Matrix3d turn =
          Eigen::AngleAxisd(kStepRad, Eigen::Vector3d::Unit(i)).toRotationMatrix();
      e.col(i) =
          RpyMinus(RpyFromRotation(turn * r_new), RpyFromRotation(turn.transpose() * r_new)) /
          (2 * kStepRad);
    }
    Eigen::Matrix<double, 12, 6> g = Eigen::Matrix<double, 12, 6>::Zero();
    g.block<3, 3>(kCur + kPos, 0) = world_r;
    g.block<3, 3>(kCur + kAng, 3) = e * world_r;
    pa3_ = f * pa3_ * f.transpose() + g * OdometryNoise6(inc) * g.transpose();
  }

  void PredictConstantVelocity3d(double dt) {
    const Eigen::Isometry3d motion =
        motion_dt_ > 0 && dt > 0 ? ScaleMotion(motion_, dt / motion_dt_) : motion_;
    const Matrix12d f = MoveCurrentPose(motion.translation(), motion.linear());
    pa3_ = f * pa3_ * f.transpose();
    const double q_m = no_odometry_sigma_m_ * no_odometry_sigma_m_;
    const double q_rad = no_odometry_sigma_rad_ * no_odometry_sigma_rad_;
    for (int i = 0; i < 3; ++i) {
      pa3_(kCur + kPos + i, kCur + kPos + i) += q_m;
      pa3_(kCur + kAng + i, kCur + kAng + i) += q_rad;
    }
  }

  // The vision residual z - h(x) at the augmented state `x` (rotation: Log(R_z R_h(x)^T), a
  // rotation vector in the previous robot frame) and its Jacobian -d(z - h)/dx = dh/dx, the
  // rotation rows in the chart Log(R_h(x') R_h(x)^T) around x.
  static void VisionResidual(const Vector12d& x, const Eigen::Isometry3d& z, Vector6d* y,
                             Eigen::Matrix<double, 6, 12>* hj) {
    const Eigen::Vector3d p_prev = x.segment<3>(kPos), a_prev = x.segment<3>(kAng);
    const Eigen::Vector3d a_cur = x.segment<3>(kCur + kAng);
    const Eigen::Matrix3d r_prev = RotationFromRpy(a_prev), r_cur = RotationFromRpy(a_cur);
    const Eigen::Vector3d dp = x.segment<3>(kCur + kPos) - p_prev;
    const Eigen::Matrix3d r_h_t = (r_prev.transpose() * r_cur).transpose();
    y->head<3>() = z.translation() - r_prev.transpose() * dp;
    y->tail<3>() = LogRotation(z.linear() * r_h_t);
    hj->setZero();
    hj->block<3, 3>(0, kPos) = -r_prev.transpose();
    hj->block<3, 3>(0, kCur + kPos) = r_prev.transpose();
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector3d plus = a_prev, minus = a_prev;
      plus(i) += kStepRad;
      minus(i) -= kStepRad;
      const Eigen::Matrix3d rp = RotationFromRpy(plus), rm = RotationFromRpy(minus);
      hj->block<3, 1>(0, kAng + i) = (rp - rm).transpose() * dp / (2 * kStepRad);
      hj->block<3, 1>(3, kAng + i) = (LogRotation(rp.transpose() * r_cur * r_h_t) -
                                      LogRotation(rm.transpose() * r_cur * r_h_t)) /
                                     (2 * kStepRad);
      plus = a_cur;
      minus = a_cur;
      plus(i) += kStepRad;
      minus(i) -= kStepRad;
      hj->block<3, 1>(3, kCur + kAng + i) =
          (LogRotation(r_prev.transpose() * RotationFromRpy(plus) * r_h_t) -
           LogRotation(r_prev.transpose() * RotationFromRpy(minus) * r_h_t)) /
          (2 * kStepRad);
    }
  }

  // Exp of a rotation vector.
  static Eigen::Matrix3d ExpRotation(const Eigen::Vector3d& w) {
    const double angle = w.norm();
    if (angle == 0.0) return Eigen::Matrix3d::Identity();
    return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  }

  // The relative motion `rel0` moved by d = [dt; dw] (t = t0 + dt, R = Exp(dw) R0: the convention
  // of RobotMotionEstimate::covariance).
  static Eigen::Isometry3d MoveRelative(const Eigen::Isometry3d& rel0, const Vector6d& d) {
    Eigen::Isometry3d rel = Eigen::Isometry3d::Identity();
    rel.linear() = ExpRotation(d.tail<3>()) * rel0.linear();
    rel.translation() = rel0.translation() + d.head<3>();
    return rel;
  }

  // Returns false when the innovation is gated out. Iterated EKF (Gauss-Newton on the prior and
  // this measurement), so that a large innovation (e.g. the first frame of a vision-only run,
  // where the prediction is the identity) lands on the measurement despite the curvature of the
  // charts. The relinearisation is confined to the relative motion d = [dt; dw] from the clone to
  // the current pose, the quantity vision measures: the map from the augmented state to d keeps
  // its Jacobian at the prior, H0 (first-estimates Jacobian), and only the measurement's
  // dependence on d, G(d), is relinearised, so the measurement Jacobian G(d) H0 annihilates
  // exactly what H0 annihilates: a rigid motion of the clone and the current pose together.
  // Relinearising the whole Euler-chart Jacobian at the iterate instead (the current pose moved,
  // the clone not yet) broke that invariance: the direction of such a common motion depends on
  // the poses (a turn about the world's z axis moves a pose by z x p), the prior's variance along
  // it is huge (vision only measures increments: the attitude uncertainty of the first frames,
  // a few hundredths of a radian after a gated first estimate, times the distance from the
  // start), and the iterations drew spurious information from it, swinging both poses about the
  // start whenever the encoders disagreed with vision (on KITTI 06 with realistic encoders:
  // 0.1-0.5 m of sideways motion and a steadily growing roll). The mean then lands on the
  // estimate: the clone moves by its (linear) share of the update, and the current pose is the
  // updated clone composed with the updated relative motion.
  // The 6-DoF vision noise: the estimate's covariance when it has one and the filter may use it,
  // else vision_sigma_m on the translation and vision_sigma_rad on the rotation.
  Matrix6d VisionNoise6(const RobotMotionEstimate& vision) const {
    if (use_vision_covariance_ && vision.has_covariance) {
      return vision.covariance + 1e-12 * Matrix6d::Identity();
    }
    const double vm = vision_sigma_m_ * vision_sigma_m_;
    const double vr = vision_sigma_rad_ * vision_sigma_rad_;
    return (Vector6d() << vm, vm, vm, vr, vr, vr).finished().asDiagonal();
  }

  bool UpdateVision3d(const RobotMotionEstimate& vision) {
    const Matrix6d r = VisionNoise6(vision);
    const Eigen::Isometry3d& z = vision.robot_prev_from_robot_cur;
    Vector6d y;
    Eigen::Matrix<double, 6, 12> h0;
    VisionResidual(sa_, z, &y, &h0);
    const Eigen::Isometry3d rel0 =
        PoseFromState(sa_.head<6>()).inverse() * PoseFromState(sa_.tail<6>());
    const Eigen::Matrix<double, 12, 6> pht = pa3_ * h0.transpose();
    const Matrix6d q = h0 * pht;  // prior covariance of d
    Vector6d d = Vector6d::Zero(), nu = y;
    Matrix6d g = Matrix6d::Identity();  // -d(residual)/dd at d, the identity at d = 0
    Eigen::LDLT<Matrix6d> s_ldlt;
    for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
      if (iteration > 0) {
        // Residual and its Jacobian at d, the rotation rows in the chart Log(R(d') R(d)^T).
        const Eigen::Isometry3d rel = MoveRelative(rel0, d);
        y.head<3>() = z.translation() - rel.translation();
        y.tail<3>() = LogRotation(z.linear() * rel.linear().transpose());
        const Eigen::Matrix3d r_d_t = ExpRotation(d.tail<3>()).transpose();
        for (int i = 0; i < 3; ++i) {
          Eigen::Vector3d plus = d.tail<3>(), minus = d.tail<3>();
          plus(i) += kStepRad;
          minus(i) -= kStepRad;
          g.block<3, 1>(3, 3 + i) =
              (LogRotation(ExpRotation(plus) * r_d_t) - LogRotation(ExpRotation(minus) * r_d_t)) /
              (2 * kStepRad);
        }
        // The innovation about the prior, linearised at d (at d = 0, the first iteration: y).
        nu = y + g * d;
      }
      s_ldlt.compute(g * q * g.transpose() + r);
      if (iteration == 0) {
        const double d2 = nu.dot(s_ldlt.solve(nu));
        if (!std::isfinite(d2) || (gate_chi2_6dof_ > 0 && d2 > gate_chi2_6dof_)) return false;
      }
      const Vector6d next = q * g.transpose() * s_ldlt.solve(nu);
      const double change = (next - d).norm();
      d = next;
      if (change < 1e-12) break;
    }
    // The gain of the last linearisation: measurement Jacobian G H0.
    const Eigen::Matrix<double, 6, 12> hj = g * h0;
    const Eigen::Matrix<double, 12, 6> k = pht * g.transpose() * s_ldlt.solve(Matrix6d::Identity());
    const Vector12d dx = k * nu;
    sa_.head<6>() += dx.head<6>();
    const Eigen::Isometry3d cur = PoseFromState(sa_.head<6>()) * MoveRelative(rel0, d);
    sa_.segment<3>(kCur + kPos) = cur.translation();
    sa_.segment<3>(kCur + kAng) = RpyFromRotation(cur.linear());
    // Joseph form, as in the planar filter, with the last linearisation.
    const Matrix12d i_kh = Matrix12d::Identity() - k * hj;
    pa3_ = i_kh * pa3_ * i_kh.transpose() + k * r * k.transpose();
    return true;
  }

  // The absolute residual [t_z - p; Log(R_z R(ang)^T)] of the current pose (p, ang).
  static Vector6d AbsoluteResidual(const Eigen::Isometry3d& z, const Eigen::Vector3d& p,
                                   const Eigen::Vector3d& ang) {
    Vector6d y;
    y.head<3>() = z.translation() - p;
    y.tail<3>() = LogRotation(z.linear() * RotationFromRpy(ang).transpose());
    return y;
  }

  // vision_model: absolute, 6-DoF filter: z = world_from_prev (the previous fused pose) *
  // increment measures the current pose. Iterated like UpdateVision3d (at most kMaxIterations
  // relinearisations of the rotation chart), on the current pose's six entries only. Returns
  // false when the innovation is gated out.
  bool UpdateVisionAbsolute3d(const RobotMotionEstimate& vision,
                              const Eigen::Isometry3d& world_from_prev) {
    const Matrix6d r = VisionNoise6(vision);
    const Eigen::Isometry3d z = world_from_prev * vision.robot_prev_from_robot_cur;
    const Vector12d prior = sa_;
    Vector12d x = sa_;
    Eigen::Matrix<double, 6, 12> hj;
    Eigen::Matrix<double, 12, 6> k;
    for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
      const Eigen::Vector3d p = x.segment<3>(kCur + kPos), ang = x.segment<3>(kCur + kAng);
      const Vector6d y = AbsoluteResidual(z, p, ang);
      // hj = -d(residual)/dx: the positions analytic, the angles by central differences.
      hj.setZero();
      hj.block<3, 3>(0, kCur + kPos) = Eigen::Matrix3d::Identity();
      for (int i = 0; i < 3; ++i) {
        Eigen::Vector3d plus = ang, minus = ang;
        plus(i) += kStepRad;
        minus(i) -= kStepRad;
        hj.block<3, 1>(3, kCur + kAng + i) =
            -(AbsoluteResidual(z, p, plus) - AbsoluteResidual(z, p, minus)).tail<3>() /
            (2 * kStepRad);
      }
      // Gauss-Newton on prior and measurement: the innovation about the prior at x.
      const Vector6d nu = y + hj * (x - prior);
      const Eigen::LDLT<Matrix6d> s_ldlt(hj * pa3_ * hj.transpose() + r);
      if (iteration == 0) {
        const double d2 = nu.dot(s_ldlt.solve(nu));
        if (!std::isfinite(d2) || (gate_chi2_6dof_ > 0 && d2 > gate_chi2_6dof_)) return false;
      }
      k = pa3_ * hj.transpose() * s_ldlt.solve(Matrix6d::Identity());
      const Vector12d next = prior + k * nu;
      const double change = (next - x).norm();
      x = next;
      if (change < 1e-12) break;
    }
    sa_ = x;
    const Matrix12d i_kh = Matrix12d::Identity() - k * hj;
    pa3_ = i_kh * pa3_ * i_kh.transpose() + k * r * k.transpose();
    return true;
  }

  bool planar_;
  bool absolute_ = false;
  int n_;
  double k_l_, k_r_, floor_m_;
  double vision_sigma_m_, vision_sigma_rad_;
  bool use_vision_covariance_;
  double gate_chi2_;
  double no_odometry_sigma_m_, no_odometry_sigma_rad_;
  double accel_sigma_mps2_, alpha_sigma_radps2_;
  double initial_velocity_sigma_;
  double z_var_m2_per_m_, tilt_var_rad2_per_m_, gate_chi2_6dof_;
  bool use_odometry_covariance_;
  double odometry_var_m2_per_m_, odometry_var_rad2_per_rad_, odometry_var_rad2_per_m_;
  double odometry_floor_m_, odometry_floor_rad_;
  // Planar filter: state and covariance, augmented ones during a frame.
  Eigen::VectorXd x_, xa_;
  Eigen::MatrixXd p_, pa_;
  // 6-DoF filter: state (x, y, z, roll, pitch, yaw) and covariance, the augmented ones during a
  // frame, and the last fused increment with its frame interval (constant-velocity prediction).
  Vector6d s_ = Vector6d::Zero();
  Matrix6d ps_ = Matrix6d::Zero();
  Vector12d sa_;
  Matrix12d pa3_;
  Eigen::Isometry3d motion_ = Eigen::Isometry3d::Identity();
  double motion_dt_ = 0.0;
  WheelOdometrySample last_;
  bool has_last_ = false;
  int64_t prev_t_ns_ = 0;
  const std::vector<WheelOdometrySample> no_samples_;
};

const StereobenchParamSpec kParams[] = {
    BoolParam("planar", false,
              "the papers' 3-state planar filter (x, y, theta at z = 0) instead of the 6-DoF one"),
    EnumParam("state", "pose", "pose,pose_velocity",
              "filter state: the pose, or (planar: true only) x, y, theta, v, omega"),
    DoubleParam("k_l", 0.001, 0, 10, "m",
                "left wheel travel variance per metre travelled (m^2 / m)"),
    DoubleParam("k_r", 0.001, 0, 10, "m",
                "right wheel travel variance per metre travelled (m^2 / m)"),
    DoubleParam("wheel_sigma_floor_m", 0.0001, 0, 10, "m",
                "wheel travel standard deviation added per encoder sample"),
    DoubleParam("vision_sigma_m", 0.02, 1e-9, 100, "m",
                "vision increment translation standard deviation, x and y (6-DoF: and z), without "
                "its covariance"),
    DoubleParam("vision_sigma_rad", 0.01, 1e-9, 100, "rad",
                "vision increment heading (6-DoF: each rotation axis) standard deviation, without "
                "its covariance"),
    EnumParam("vision_model", "increment", "increment,absolute",
              "the vision measurement: the relative motion since the previous frame (stochastic "
              "cloning), or the feature-map paper's absolute pose against the map (the previous "
              "fused pose x the increment; with icp_map's anchor: fused)"),
    BoolParam("use_vision_covariance", true,
              "use the estimator's covariance when it reports one, instead of vision_sigma_*"),
    DoubleParam(
        "gate_chi2", 11.34, 0, 1e12, "",
        "planar: true: Mahalanobis^2 innovation gate (chi^2 3 dof 99% = 11.34); 0 = no gate"),
    DoubleParam(
        "gate_chi2_6dof", 16.81, 0, 1e12, "",
        "6-DoF filter: Mahalanobis^2 innovation gate (chi^2 6 dof 99% = 16.81); 0 = no gate"),
    DoubleParam("z_var_m2_per_m", 0.001, 0, 10, "m^2/m",
                "6-DoF: variance of the robot's motion along its own z axis per metre travelled"),
    DoubleParam("tilt_var_rad2_per_m", 0.001, 0, 10, "rad^2/m",
                "6-DoF: variance of the roll change, and of the pitch change, per metre travelled"),
    DoubleParam("no_odometry_sigma_m", 0.5, 0, 100, "m",
                "per-frame position noise (per axis) of a pose-only filter without encoders"),
    DoubleParam("no_odometry_sigma_rad", 0.5, 0, 100, "rad",
                "per-frame heading (6-DoF: per axis) noise of a pose-only filter without encoders"),
    DoubleParam("accel_sigma_mps2", 1.0, 0, 100, "m/s^2",
                "planar pose_velocity without encoders: linear acceleration noise"),
    DoubleParam("alpha_sigma_radps2", 1.0, 0, 100, "rad/s^2",
                "planar pose_velocity without encoders: angular acceleration noise"),
    DoubleParam("initial_velocity_sigma", 1.0, 0, 100, "m/s, rad/s",
                "planar pose_velocity: initial standard deviation of v and omega"),
    BoolParam("use_odometry_covariance", true,
              "odometry poses (no ticks): use the increment covariance derived from the messages "
              "when they carry a usable one, instead of odometry_var_* / odometry_sigma_floor_*"),
    DoubleParam("odometry_var_m2_per_m", 0.001, 0, 10, "m^2/m",
                "odometry poses: translation variance (each axis) per metre of the increment"),
    DoubleParam("odometry_var_rad2_per_rad", 0.001, 0, 10, "rad^2/rad",
                "odometry poses: rotation variance (each axis) per radian the increment turns"),
    DoubleParam("odometry_var_rad2_per_m", 0.001, 0, 10, "rad^2/m",
                "odometry poses: rotation variance (each axis) per metre of the increment"),
    DoubleParam("odometry_sigma_floor_m", 0.0001, 0, 10, "m",
                "odometry poses: translation standard deviation added to every increment"),
    DoubleParam("odometry_sigma_floor_rad", 0.0001, 0, 10, "rad",
                "odometry poses: rotation standard deviation added to every increment"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::Ekf, "ekf", "2.1.0",
                            "EKF fusing odometry (encoder ticks or poses) with the vision motion "
                            "estimate (6-DoF or planar)",
                            stereobench::kParams, SB_FLAG_NONE)
