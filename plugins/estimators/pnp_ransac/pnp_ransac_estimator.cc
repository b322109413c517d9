// Estimator plugin `pnp_ransac`: the camera motion from the previous frame's 3D points and their
// tracked pixels in the current left image. OpenCV's solvePnPRansac gives a robust initial pose
// and the inlier set; a Ceres motion-only optimisation (reprojection residuals, Huber or Cauchy
// loss) refines it on those inliers, and ceres::Covariance gives its covariance.
//
// The refined parameters are a perturbation of the RANSAC pose T0 = cam_prev_from_cam_cur:
// t = t0 + dt, R = Exp(dw) R0, so the covariance of [dt; dw] at the optimum is the covariance of
// [translation (m); rotation vector (rad)] in the previous camera frame that MotionEstimate
// documents.
//
// Each residual is whitened by its point's pixel covariance: the pixel noise, plus the stereo
// depth uncertainty of the previous-frame point projected into the current image (see
// PointWhitening), so that far points, whose depth is the least certain, cannot turn their depth
// error into a scale error of the translation.
#include "stereobench/plugin.h"

#include <Eigen/Geometry>
#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <cmath>
#include <memory>
#include <unordered_map>
#include <vector>

namespace stereobench {
namespace {

struct PinholeK {
  double fx, fy, cx, cy;
};

// Reprojection of a previous-frame point into the current image, whitened by the point's own
// 2x2 pixel covariance (`whiten` = its inverse square root; see PointWhitening).
struct ReprojectionResidual {
  ReprojectionResidual(const Eigen::Vector3d& p_prev, const cv::Point2f& observed,
                       const PinholeK& k, const Eigen::Matrix3d* r0, const Eigen::Vector3d* t0,
                       const Eigen::Matrix2d& whiten)
      : p_prev_(p_prev), u_(observed.x), v_(observed.y), k_(k), r0_(r0), t0_(t0), whiten_(whiten) {}

  template <typename T>
  bool operator()(const T* delta, T* residual) const {
    // p_cur = R^T (p_prev - t) with R = Exp(dw) R0, t = t0 + dt: R^T = R0^T Exp(-dw).
    const T q[3] = {T(p_prev_.x() - t0_->x()) - delta[0], T(p_prev_.y() - t0_->y()) - delta[1],
                    T(p_prev_.z() - t0_->z()) - delta[2]};
    const T minus_w[3] = {-delta[3], -delta[4], -delta[5]};
    T r[3];
    ceres::AngleAxisRotatePoint(minus_w, q, r);
    const Eigen::Matrix3d& m = *r0_;  // p = R0^T r
    const T x = m(0, 0) * r[0] + m(1, 0) * r[1] + m(2, 0) * r[2];
    const T y = m(0, 1) * r[0] + m(1, 1) * r[1] + m(2, 1) * r[2];
    const T z = m(0, 2) * r[0] + m(1, 2) * r[1] + m(2, 2) * r[2];
    if (z <= T(1e-6)) return false;  // behind the camera: reject the step
    const T du = k_.fx * x / z + k_.cx - u_;
    const T dv = k_.fy * y / z + k_.cy - v_;
    residual[0] = whiten_(0, 0) * du + whiten_(0, 1) * dv;
    residual[1] = whiten_(1, 0) * du + whiten_(1, 1) * dv;
    return true;
  }

  Eigen::Vector3d p_prev_;
  double u_, v_;
  PinholeK k_;
  const Eigen::Matrix3d* r0_;
  const Eigen::Vector3d* t0_;
  Eigen::Matrix2d whiten_;
};

double ReprojectionError(const Eigen::Isometry3d& cam_cur_from_cam_prev, const Eigen::Vector3d& p,
                         const cv::Point2f& uv, const PinholeK& k) {
  const Eigen::Vector3d q = cam_cur_from_cam_prev * p;
  if (q.z() <= 1e-6) return std::numeric_limits<double>::infinity();
  return std::hypot(k.fx * q.x() / q.z() + k.cx - uv.x, k.fy * q.y() / q.z() + k.cy - uv.y);
}

// The inverse square root of a point's pixel covariance in the current image: the pixel noise
// sigma_px in every direction, plus the stereo depth uncertainty of the previous-frame point
// (sigma_z = z^2 sigma_d / (f b)), which moves its projection along one direction only: the image
// of its viewing ray. With v = d(projection)/d(depth) * sigma_z, the covariance is
// sigma_px^2 I + v v^T. Far points, whose triangulated depth is uncertain (and, from the inverse
// of a noisy disparity, biased long), so weigh less along that direction; without it their depth
// error becomes a scale error of the translation.
Eigen::Matrix2d PointWhitening(const Eigen::Isometry3d& cur_from_prev, const Eigen::Vector3d& p,
                               const PinholeK& k, double sigma_px, double sigma_z) {
  Eigen::Matrix2d w = Eigen::Matrix2d::Identity() / sigma_px;
  if (!(sigma_z > 0) || !(p.z() > 0)) return w;
  auto project = [&](const Eigen::Vector3d& q_prev) {
    const Eigen::Vector3d q = cur_from_prev * q_prev;
    return Eigen::Vector2d(k.fx * q.x() / q.z() + k.cx, k.fy * q.y() / q.z() + k.cy);
  };
  const double eps = 1e-3;  // relative depth step of the central difference
  const Eigen::Vector3d a = p * (1 + eps), b = p * (1 - eps);
  if ((cur_from_prev * a).z() <= 1e-6 || (cur_from_prev * b).z() <= 1e-6) return w;
  const Eigen::Vector2d v = (project(a) - project(b)) / (2 * eps * p.z()) * sigma_z;
  const double len2 = v.squaredNorm();
  if (!(len2 > 1e-24) || !std::isfinite(len2)) return w;
  const Eigen::Vector2d u = v / std::sqrt(len2);
  const Eigen::Matrix2d uu = u * u.transpose();
  return (Eigen::Matrix2d::Identity() - uu) / sigma_px + uu / std::sqrt(sigma_px * sigma_px + len2);
}

int PnpFlag(const std::string& name) {
  if (name == "iterative") return cv::SOLVEPNP_ITERATIVE;
  if (name == "ap3p") return cv::SOLVEPNP_AP3P;
  return cv::SOLVEPNP_EPNP;
}

class PnpRansacEstimator : public Estimator {
 public:
  PnpRansacEstimator(const ParamValues& p, const HostServices& /*host*/)
      : method_(PnpFlag(p.GetString("method"))),
        reprojection_error_px_(p.GetDouble("reprojection_error_px")),
        confidence_(p.GetDouble("confidence")),
        ransac_iterations_(static_cast<int>(p.GetInt("ransac_iterations"))),
        min_points_(static_cast<int>(p.GetInt("min_points"))),
        min_inliers_(static_cast<int>(p.GetInt("min_inliers"))),
        use_prior_(p.GetBool("use_prior")),
        refine_(p.GetBool("refine")),
        cauchy_(p.GetString("loss") == "cauchy"),
        loss_scale_px_(p.GetDouble("loss_scale_px")),
        pixel_sigma_px_(p.GetDouble("pixel_sigma_px")),
        disparity_sigma_px_(p.GetDouble("disparity_sigma_px")),
        max_solver_iterations_(static_cast<int>(p.GetInt("max_solver_iterations"))),
        covariance_(p.GetBool("covariance")) {}

  MotionEstimate Estimate(const EstimatorInput& input) override {
    MotionEstimate out;
    if (input.prev == nullptr || input.cur == nullptr || input.prev->features.empty()) {
      out.reason = "first frame: no previous features";
      return out;
    }
    if (input.frame == nullptr || input.frame->calibration == nullptr) {
      throw Error(ErrorCode::kInput, "pnp_ransac: EstimatorInput::frame->calibration is null");
    }
    const PinholeStereo& rect = input.frame->calibration->rectified;
    const PinholeK k{rect.fx, rect.fy, rect.cx, rect.cy};

    // Correspondences: previous 3D point (previous camera) <-> current pixel, by feature id.
    prev_index_.clear();
    for (size_t i = 0; i < input.prev->features.size(); ++i) {
      const Feature& f = input.prev->features[i];
      if (f.has_point && f.id >= 0) prev_index_[f.id] = static_cast<int>(i);
    }
    object_points_.clear();
    image_points_.clear();
    for (const Feature& f : input.cur->features) {
      if (!f.tracked) continue;
      auto it = prev_index_.find(f.id);
      if (it == prev_index_.end()) continue;
      const Eigen::Vector3d& p = input.prev->features[it->second].cam_point;
      object_points_.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                  static_cast<float>(p.z()));
      image_points_.push_back(f.left);
    }
    const int n = static_cast<int>(object_points_.size());
    if (n < min_points_) {
      out.reason = "too few tracked features with a previous 3D point: " + std::to_string(n) +
                   " < min_points = " + std::to_string(min_points_);
      return out;
    }

    // RANSAC: rvec/tvec map previous-camera points into the current camera.
    const cv::Matx33d camera_matrix(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    cv::Mat rvec, tvec;
    bool guess = false;
    if (use_prior_ && input.cam_prev_from_cam_cur_prior && method_ == cv::SOLVEPNP_ITERATIVE) {
      const Eigen::Isometry3d cur_from_prev = input.cam_prev_from_cam_cur_prior->inverse();
      const Eigen::AngleAxisd aa(cur_from_prev.linear());
      const Eigen::Vector3d w = aa.angle() * aa.axis();
      rvec = (cv::Mat_<double>(3, 1) << w.x(), w.y(), w.z());
      tvec = (cv::Mat_<double>(3, 1) << cur_from_prev.translation().x(),
              cur_from_prev.translation().y(), cur_from_prev.translation().z());
      guess = true;
    }
    inliers_.clear();
    bool ok = false;
    try {
      ok = cv::solvePnPRansac(object_points_, image_points_, camera_matrix, cv::noArray(), rvec,
                              tvec, guess, ransac_iterations_,
                              static_cast<float>(reprojection_error_px_), confidence_, inliers_,
                              method_);
    } catch (const cv::Exception& e) {
      out.reason = std::string("solvePnPRansac failed: ") + e.what();
      return out;
    }
    if (!ok || static_cast<int>(inliers_.size()) < min_inliers_) {
      out.reason = "RANSAC found " + std::to_string(inliers_.size()) + " inliers of " +
                   std::to_string(n) + " (min_inliers = " + std::to_string(min_inliers_) + ")";
      out.used = n;
      out.inliers = static_cast<int>(inliers_.size());
      return out;
    }
    cv::Matx33d r_cv;
    cv::Rodrigues(rvec, r_cv);
    Eigen::Matrix3d r_cur_prev;
    cv::cv2eigen(r_cv, r_cur_prev);
    Eigen::Isometry3d cur_from_prev = Eigen::Isometry3d::Identity();
    cur_from_prev.linear() = r_cur_prev;
    cur_from_prev.translation() =
        Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
    Eigen::Isometry3d prev_from_cur = cur_from_prev.inverse();

    // Depth noise of a previous-frame point, for the refinement's weights: sigma_z = z^2 sd / fb.
    const double fb = rect.fx * rect.baseline_m;
    depth_sigma_per_z2_ = fb > 0 ? disparity_sigma_px_ / fb : 0.0;
    if (refine_) Refine(k, &prev_from_cur, &out);

    // Inliers under the final pose, over every correspondence.
    const Eigen::Isometry3d final_cur_from_prev = prev_from_cur.inverse();
    int inliers = 0;
    double sum_sq = 0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d p(object_points_[i].x, object_points_[i].y, object_points_[i].z);
      const double e = ReprojectionError(final_cur_from_prev, p, image_points_[i], k);
      if (e < reprojection_error_px_) {
        ++inliers;
        sum_sq += e * e;
      }
    }
    out.cam_prev_from_cam_cur = prev_from_cur;
    out.used = static_cast<int>(inliers_.size());
    out.inliers = inliers;
    out.fitness =
        inliers > 0 ? std::sqrt(sum_sq / inliers) : std::numeric_limits<double>::quiet_NaN();
    out.valid = inliers >= min_inliers_;
    if (!out.valid) {
      out.reason = "refined pose has " + std::to_string(inliers) +
                   " inliers (min_inliers = " + std::to_string(min_inliers_) + ")";
    }
    return out;
  }

 private:
  // Motion-only bundle adjustment on the RANSAC inliers; updates the pose and, when asked and
  // computable, the covariance.
  void Refine(const PinholeK& k, Eigen::Isometry3d* prev_from_cur, MotionEstimate* out) {
    r0_ = prev_from_cur->linear();
    t0_ = prev_from_cur->translation();
    const Eigen::Isometry3d cur_from_prev = prev_from_cur->inverse();
    double delta[6] = {0, 0, 0, 0, 0, 0};
    ceres::Problem problem;
    const double scale = loss_scale_px_ / pixel_sigma_px_;
    for (int idx : inliers_) {
      const Eigen::Vector3d p(object_points_[idx].x, object_points_[idx].y, object_points_[idx].z);
      const Eigen::Matrix2d whiten =
          PointWhitening(cur_from_prev, p, k, pixel_sigma_px_, depth_sigma_per_z2_ * p.z() * p.z());
      auto* cost = new ceres::AutoDiffCostFunction<ReprojectionResidual, 2, 6>(
          new ReprojectionResidual(p, image_points_[idx], k, &r0_, &t0_, whiten));
      ceres::LossFunction* loss =
          cauchy_ ? static_cast<ceres::LossFunction*>(new ceres::CauchyLoss(scale))
                  : new ceres::HuberLoss(scale);
      problem.AddResidualBlock(cost, loss, delta);
    }
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = max_solver_iterations_;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    if (!summary.IsSolutionUsable()) return;  // keep the RANSAC pose

    // Re-centre on the optimum so that the covariance of delta is taken at delta = 0.
    const Eigen::Vector3d w(delta[3], delta[4], delta[5]);
    const double angle = w.norm();
    const Eigen::Matrix3d exp_w = angle > 0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                                            : Eigen::Matrix3d::Identity();
    r0_ = exp_w * r0_;
    t0_ = t0_ + Eigen::Vector3d(delta[0], delta[1], delta[2]);
    for (double& d : delta) d = 0;
    prev_from_cur->linear() = r0_;
    prev_from_cur->translation() = t0_;

    if (!covariance_) return;
    ceres::Covariance::Options cov_options;
    cov_options.algorithm_type = ceres::DENSE_SVD;
    cov_options.num_threads = 1;
    ceres::Covariance covariance(cov_options);
    std::vector<std::pair<const double*, const double*>> blocks = {{delta, delta}};
    if (!covariance.Compute(blocks, &problem)) return;
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> cov;
    if (!covariance.GetCovarianceBlock(delta, delta, cov.data())) return;
    out->covariance = cov;
    out->has_covariance = true;
  }

  int method_;
  double reprojection_error_px_;
  double confidence_;
  int ransac_iterations_;
  int min_points_;
  int min_inliers_;
  bool use_prior_;
  bool refine_;
  bool cauchy_;
  double loss_scale_px_;
  double pixel_sigma_px_;
  double disparity_sigma_px_;
  double depth_sigma_per_z2_ = 0.0;  // sigma_z / z^2 of this frame's calibration
  int max_solver_iterations_;
  bool covariance_;
  // Per-frame scratch; r0_, t0_ are read by the residuals through pointers.
  std::unordered_map<int64_t, int> prev_index_;
  std::vector<cv::Point3f> object_points_;
  std::vector<cv::Point2f> image_points_;
  std::vector<int> inliers_;
  Eigen::Matrix3d r0_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t0_ = Eigen::Vector3d::Zero();
};

const StereobenchParamSpec kParams[] = {
    EnumParam("method", "epnp", "iterative,epnp,ap3p",
              "OpenCV PnP solver inside RANSAC (iterative can start from the odometry prior)"),
    DoubleParam("reprojection_error_px", 2.0, 0.01, 100.0, "px",
                "RANSAC inlier threshold, also the final inlier test"),
    DoubleParam("confidence", 0.99, 0.5, 0.999999, "", "RANSAC confidence"),
    IntParam("ransac_iterations", 200, 1, 100000, "", "RANSAC iteration cap"),
    IntParam("min_points", 6, 4, 100000, "", "fewest 3D-2D correspondences to try"),
    IntParam("min_inliers", 10, 4, 100000, "", "fewest inliers of a valid estimate"),
    BoolParam("use_prior", true, "start RANSAC from the odometry prior (method: iterative only)"),
    BoolParam("refine", true, "Ceres motion-only refinement on the RANSAC inliers"),
    EnumParam("loss", "huber", "huber,cauchy", "robust loss of the refinement"),
    DoubleParam("loss_scale_px", 1.0, 0.01, 100.0, "px", "robust loss scale"),
    DoubleParam("pixel_sigma_px", 1.0, 0.01, 100.0, "px",
                "pixel noise the covariance assumes (residuals are divided by it)"),
    DoubleParam(
        "disparity_sigma_px", 0.5, 0.0, 100.0, "px",
        "disparity noise of the stereo points: the refinement down-weights each point "
        "along its depth direction by its depth sigma z^2 sd / (f b); 0 = pixel noise only"),
    IntParam("max_solver_iterations", 20, 1, 1000, "", "Ceres iteration cap"),
    BoolParam("covariance", true, "compute the covariance with ceres::Covariance"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::PnpRansacEstimator, "pnp_ransac", "1.0.0",
                            "PnP RANSAC (OpenCV) refined by Ceres motion-only optimisation",
                            stereobench::kParams, SB_FLAG_NEEDS_TRACKS)
