// Fusion `ekf`: the feature-map paper's extended Kalman filter, a planar robot pose predicted from
// differential-drive encoder kinematics and corrected with the vision motion estimate.
//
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

#include <cmath>
#include <string>

namespace stereobench {
namespace {

double WrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

class Ekf : public Fusion {
 public:
  Ekf(const ParamValues& p, const HostServices& /*host*/) {
    n_ = p.GetString("state") == "pose_velocity" ? 5 : 3;
    k_l_ = p.GetDouble("k_l");
    k_r_ = p.GetDouble("k_r");
    floor_m_ = p.GetDouble("wheel_sigma_floor_m");
    vision_sigma_m_ = p.GetDouble("vision_sigma_m");
    vision_sigma_rad_ = p.GetDouble("vision_sigma_rad");
    use_vision_covariance_ = p.GetBool("use_vision_covariance");
    gate_chi2_ = p.GetDouble("gate_chi2");
    no_odometry_sigma_m_ = p.GetDouble("no_odometry_sigma_m");
    no_odometry_sigma_rad_ = p.GetDouble("no_odometry_sigma_rad");
    accel_sigma_mps2_ = p.GetDouble("accel_sigma_mps2");
    alpha_sigma_radps2_ = p.GetDouble("alpha_sigma_radps2");
    initial_velocity_sigma_ = p.GetDouble("initial_velocity_sigma");
    x_ = Eigen::VectorXd::Zero(n_);
    p_ = Eigen::MatrixXd::Zero(n_, n_);
  }

  FusionOutput Update(const FusionInput& input) override {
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
    } else {
      PredictWithoutEncoders(dt);
    }

    if (input.vision != nullptr && input.vision->valid) {
      if (UpdateVision(*input.vision)) {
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

 private:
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

  // Returns false when the innovation is gated out.
  bool UpdateVision(const RobotMotionEstimate& vision) {
    const int o = 3;
    const int m = 3 + n_;
    double zx, zy, zt;
    PlanarFromPose(vision.robot_prev_from_robot_cur, &zx, &zy, &zt);
    const Eigen::Vector3d z(zx, zy, zt);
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

  int n_;
  double k_l_, k_r_, floor_m_;
  double vision_sigma_m_, vision_sigma_rad_;
  bool use_vision_covariance_;
  double gate_chi2_;
  double no_odometry_sigma_m_, no_odometry_sigma_rad_;
  double accel_sigma_mps2_, alpha_sigma_radps2_;
  double initial_velocity_sigma_;
  Eigen::VectorXd x_, xa_;
  Eigen::MatrixXd p_, pa_;
  WheelOdometrySample last_;
  bool has_last_ = false;
  int64_t prev_t_ns_ = 0;
  const std::vector<WheelOdometrySample> no_samples_;
};

const StereobenchParamSpec kParams[] = {
    EnumParam("state", "pose", "pose,pose_velocity", "filter state: x, y, theta [, v, omega]"),
    DoubleParam("k_l", 0.001, 0, 10, "m",
                "left wheel travel variance per metre travelled (m^2 / m)"),
    DoubleParam("k_r", 0.001, 0, 10, "m",
                "right wheel travel variance per metre travelled (m^2 / m)"),
    DoubleParam("wheel_sigma_floor_m", 0.0001, 0, 10, "m",
                "wheel travel standard deviation added per encoder sample"),
    DoubleParam("vision_sigma_m", 0.02, 1e-9, 100, "m",
                "vision increment standard deviation in x and y (without its covariance)"),
    DoubleParam("vision_sigma_rad", 0.01, 1e-9, 100, "rad",
                "vision increment heading standard deviation (without its covariance)"),
    BoolParam("use_vision_covariance", true,
              "use the estimator's covariance when it reports one, instead of vision_sigma_*"),
    DoubleParam("gate_chi2", 11.34, 0, 1e12, "",
                "Mahalanobis^2 innovation gate (chi^2 3 dof 99% = 11.34); 0 = no gate"),
    DoubleParam("no_odometry_sigma_m", 0.5, 0, 100, "m",
                "per-frame position noise of a pose-only filter on a sequence without encoders"),
    DoubleParam("no_odometry_sigma_rad", 0.5, 0, 100, "rad",
                "per-frame heading noise of a pose-only filter on a sequence without encoders"),
    DoubleParam("accel_sigma_mps2", 1.0, 0, 100, "m/s^2",
                "pose_velocity without encoders: linear acceleration noise"),
    DoubleParam("alpha_sigma_radps2", 1.0, 0, 100, "rad/s^2",
                "pose_velocity without encoders: angular acceleration noise"),
    DoubleParam("initial_velocity_sigma", 1.0, 0, 100, "m/s, rad/s",
                "pose_velocity: initial standard deviation of v and omega"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(
    stereobench::Ekf, "ekf", "1.0.0",
    "EKF fusing differential-drive encoders with the vision motion estimate", stereobench::kParams,
    SB_FLAG_NONE)
