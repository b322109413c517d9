// Estimator plugin `sliding_window_ba`: stereo visual odometry by reprojection error, in two
// stages per frame.
//
// 1. Motion only. The tracked features of the current frame are matched by id to the estimator's
//    landmarks (3D points in its own world frame, refined by stage 2; a landmark is created from
//    the stereo point of the frame that first triangulates it). Each correspondence has a stereo
//    observation: the left pixel (u_l, v) and, when the stereo stage matched it this frame, the
//    right pixel's u_r, so the residual is (u_l, v, u_r) - project(landmark) in both cameras.
//    RANSAC on 3 correspondences (as libviso2: Gauss-Newton from the motion prior on the minimal
//    set), then Gauss-Newton with a Huber weight on all inliers, inliers again, and a last
//    refit. Its 6x6 normal matrix gives the covariance.
// 2. Local bundle adjustment (Ceres) over a sliding window of the last `window_frames` frames:
//    their poses (the oldest fixed: it sets the gauge, stereo sets the scale) and the landmarks
//    seen at least twice in the window, on the same stereo reprojection residuals with a robust
//    loss, points free. A point's depth uncertainty is then modelled where it arises (its
//    disparity in every frame that saw it), instead of freezing the first triangulation's error;
//    far points constrain the rotation through u_l, v and barely the translation, near points
//    both.
//
// The estimate handed to the host is the motion from the pose last reported for the previous
// frame to the current frame's pose after the window adjustment (`output: window`), so that the
// host's chained poses follow the adjusted window and the corrections of recent frames are not
// lost; `output: relative` gives the adjusted previous-to-current motion instead.
//
// Frames where RANSAC finds no consensus return invalid and restart the window at the current
// frame (its pose predicted from the prior), so a failure never poisons later frames.
#include "stereobench/error.h"
#include "stereobench/plugin.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

namespace stereobench {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

struct StereoCamera {
  double fx, fy, cx, cy, baseline_m;
};

// A landmark seen in one frame: left pixel and, with has_right, the right pixel's column.
struct Observation {
  int64_t id = -1;
  int64_t generation = 0;  // the landmark it belongs to (ids are reused after a rejection)
  double u_l = 0, v = 0, u_r = 0;
  bool has_right = false;
};

struct Landmark {
  Eigen::Vector3d world_point = Eigen::Vector3d::Zero();
  // Where it was triangulated: the camera point of its first frame, to re-place it when that
  // frame's pose moves while the landmark has no second observation.
  Eigen::Vector3d anchor_cam_point = Eigen::Vector3d::Zero();
  int64_t generation = 0;
  int observations = 0;  // in the window
};

struct WindowFrame {
  double cam_from_world[6];  // angle-axis rotation, translation
  std::vector<Observation> observations;
};

Eigen::Isometry3d CamFromWorld(const double* p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w(p[0], p[1], p[2]);
  const double angle = w.norm();
  if (angle > 0) t.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  t.translation() = Eigen::Vector3d(p[3], p[4], p[5]);
  return t;
}

void StoreCamFromWorld(const Eigen::Isometry3d& t, double* p) {
  const Eigen::AngleAxisd aa(t.linear());
  const Eigen::Vector3d w = aa.angle() * aa.axis();
  for (int i = 0; i < 3; ++i) {
    p[i] = w[i];
    p[3 + i] = t.translation()[i];
  }
}

Eigen::Matrix3d ExpSo3(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

// The landmark `point` (world frame) in the camera of `pose` (cam_from_world as angle-axis +
// translation) and its left-image residuals (u_l, v) in pixels over the pixel sigma; false
// behind or at the camera. For Ceres (T a Jet) and plain doubles.
template <typename T>
bool LeftResidual(const StereoCamera& k, double u_l, double v, double inv_sigma, const T* pose,
                  const T* point, T* p, T* r) {
  ceres::AngleAxisRotatePoint(pose, point, p);
  p[0] += pose[3];
  p[1] += pose[4];
  p[2] += pose[5];
  if (p[2] <= T(1e-3)) return false;
  const T inv_z = T(1.0) / p[2];
  r[0] = (k.fx * p[0] * inv_z + k.cx - u_l) * inv_sigma;
  r[1] = (k.fy * p[1] * inv_z + k.cy - v) * inv_sigma;
  return true;
}

// Stereo reprojection for Ceres: the left residuals and the right image's u.
struct StereoResidual {
  template <typename T>
  bool operator()(const T* pose, const T* point, T* r) const {
    T p[3];
    if (!LeftResidual(k, u_l, v, inv_sigma, pose, point, p, r)) return false;
    const T inv_z = T(1.0) / p[2];
    r[2] = (k.fx * (p[0] - k.baseline_m) * inv_z + k.cx - u_r) * inv_sigma;
    return true;
  }
  StereoCamera k;
  double u_l, v, u_r, inv_sigma;
};

// A landmark seen in the left image only this frame.
struct MonoResidual {
  template <typename T>
  bool operator()(const T* pose, const T* point, T* r) const {
    T p[3];
    return LeftResidual(k, u_l, v, inv_sigma, pose, point, p, r);
  }
  StereoCamera k;
  double u_l, v, inv_sigma;
};

// A 3D point in the previous camera and its stereo observation in the current frame.
struct Correspondence {
  Eigen::Vector3d p_prev;
  double u_l, v, u_r;
  bool has_right;
  int feature;  // index in the current FeatureSet
};

// The motion prev_from_cur = (R, t) of the current camera in the previous one; a perturbation
// [dt; dw] acts as t + dt, Exp(dw) R, so dt and dw are the translation and rotation vector in
// the previous camera frame (MotionEstimate's covariance convention).
struct Motion {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

// Residuals (pixels) of one correspondence under `m` and their Jacobian in [dt; dw]. Returns the
// number of rows (3 with a right observation, 2 without) or 0 when the point is behind the
// current camera.
int Linearise(const Motion& m, const Correspondence& c, const StereoCamera& k, double* res,
              Eigen::Matrix<double, 3, 6>* jac) {
  const Eigen::Vector3d q = c.p_prev - m.t;
  const Eigen::Vector3d p = m.r.transpose() * q;  // current camera
  if (p.z() <= 1e-3) return 0;
  const double inv_z = 1.0 / p.z();
  res[0] = k.fx * p.x() * inv_z + k.cx - c.u_l;
  res[1] = k.fy * p.y() * inv_z + k.cy - c.v;
  const int rows = c.has_right ? 3 : 2;
  if (c.has_right) res[2] = k.fx * (p.x() - k.baseline_m) * inv_z + k.cx - c.u_r;
  if (jac == nullptr) return rows;
  // d p / d dt = -R^T, d p / d dw = R^T [q]x (Exp(-dw) q = q + q x dw to first order).
  Eigen::Matrix3d q_cross;
  q_cross << 0, -q.z(), q.y(), q.z(), 0, -q.x(), -q.y(), q.x(), 0;
  Eigen::Matrix<double, 3, 6> dp;
  dp.leftCols<3>() = -m.r.transpose();
  dp.rightCols<3>() = m.r.transpose() * q_cross;
  Eigen::Matrix<double, 3, 3> dproj = Eigen::Matrix3d::Zero();
  dproj(0, 0) = k.fx * inv_z;
  dproj(0, 2) = -k.fx * p.x() * inv_z * inv_z;
  dproj(1, 1) = k.fy * inv_z;
  dproj(1, 2) = -k.fy * p.y() * inv_z * inv_z;
  dproj(2, 0) = k.fx * inv_z;
  dproj(2, 2) = -k.fx * (p.x() - k.baseline_m) * inv_z * inv_z;
  *jac = dproj * dp;
  return rows;
}

double ReprojectionError(const Motion& m, const Correspondence& c, const StereoCamera& k) {
  double r[3];
  const int rows = Linearise(m, c, k, r, nullptr);
  if (rows == 0) return std::numeric_limits<double>::infinity();
  double s = 0;
  for (int i = 0; i < rows; ++i) s += r[i] * r[i];
  return std::sqrt(s);
}

// Gauss-Newton on `subset` of `corr` from *m; with huber_px > 0 each correspondence's weight is
// Huber's on its residual norm (iteratively reweighted). Returns false when the normal matrix is
// singular or the iterate leaves the valid region; `normal` receives J^T W J at the result.
bool GaussNewton(const std::vector<Correspondence>& corr, const std::vector<int>& subset,
                 const StereoCamera& k, int iterations, double huber_px, Motion* m,
                 Matrix6d* normal) {
  Matrix6d h;
  for (int it = 0; it < iterations; ++it) {
    h.setZero();
    Vector6d g = Vector6d::Zero();
    int rows_total = 0;
    for (int i : subset) {
      double r[3];
      Eigen::Matrix<double, 3, 6> j;
      const int rows = Linearise(*m, corr[i], k, r, &j);
      if (rows == 0) continue;
      double w = 1.0;
      if (huber_px > 0) {
        double n2 = 0;
        for (int a = 0; a < rows; ++a) n2 += r[a] * r[a];
        const double n = std::sqrt(n2);
        if (n > huber_px) w = huber_px / n;
      }
      for (int a = 0; a < rows; ++a) {
        h.noalias() += w * j.row(a).transpose() * j.row(a);
        g.noalias() += w * j.row(a).transpose() * r[a];
      }
      rows_total += rows;
    }
    if (rows_total < 6) return false;
    const Eigen::LDLT<Matrix6d> ldlt(h);
    if (ldlt.info() != Eigen::Success) return false;
    const Vector6d delta = -ldlt.solve(g);
    if (!delta.allFinite()) return false;
    m->t += delta.head<3>();
    m->r = ExpSo3(delta.tail<3>()) * m->r;
    if (delta.norm() < 1e-9) break;
  }
  if (!m->r.allFinite() || !m->t.allFinite()) return false;
  if (normal != nullptr) {
    // The normal matrix at the final iterate.
    normal->setZero();
    for (int i : subset) {
      double r[3];
      Eigen::Matrix<double, 3, 6> j;
      const int rows = Linearise(*m, corr[i], k, r, &j);
      if (rows == 0) continue;
      for (int a = 0; a < rows; ++a) normal->noalias() += j.row(a).transpose() * j.row(a);
    }
  }
  return true;
}

class SlidingWindowBa : public Estimator {
 public:
  SlidingWindowBa(const ParamValues& p, const HostServices& /*host*/)
      : window_frames_(static_cast<int>(p.GetInt("window_frames"))),
        ransac_iterations_(static_cast<int>(p.GetInt("ransac_iterations"))),
        inlier_px_(p.GetDouble("inlier_threshold_px")),
        min_points_(static_cast<int>(p.GetInt("min_points"))),
        min_inliers_(static_cast<int>(p.GetInt("min_inliers"))),
        huber_px_(p.GetDouble("huber_px")),
        cauchy_(p.GetString("ba_loss") == "cauchy"),
        ceres_solver_(p.GetString("ba_solver") == "ceres"),
        pixel_sigma_px_(p.GetDouble("pixel_sigma_px")),
        ba_iterations_(static_cast<int>(p.GetInt("ba_iterations"))),
        window_output_(p.GetString("output") == "window"),
        covariance_scale_(p.GetDouble("covariance_scale")),
        rng_(static_cast<uint32_t>(p.GetInt("seed"))) {}

  MotionEstimate Estimate(const EstimatorInput& input) override {
    MotionEstimate out;
    if (input.frame == nullptr || input.frame->calibration == nullptr || input.cur == nullptr) {
      throw Error(ErrorCode::kInput,
                  "sliding_window_ba: EstimatorInput without frame, calibration or features");
    }
    const PinholeStereo& rect = input.frame->calibration->rectified;
    if (!(rect.fx > 0 && rect.fy > 0 && rect.baseline_m > 0)) {
      throw Error(ErrorCode::kInput,
                  "sliding_window_ba: the rectified calibration needs fx, fy and baseline_m > 0");
    }
    k_ = StereoCamera{rect.fx, rect.fy, rect.cx, rect.cy, rect.baseline_m};
    const FeatureSet& cur = *input.cur;

    if (input.prev == nullptr || input.prev->features.empty() || window_.empty()) {
      Restart(Eigen::Isometry3d::Identity(), cur);
      out.reason = "first frame: no previous features";
      return out;
    }
    const Eigen::Isometry3d prev_from_world = CamFromWorld(window_.back().cam_from_world);
    Motion prior;
    if (input.cam_prev_from_cam_cur_prior) {
      prior.r = input.cam_prev_from_cam_cur_prior->linear();
      prior.t = input.cam_prev_from_cam_cur_prior->translation();
    }
    auto predicted_cam_from_world = [&] {
      Eigen::Isometry3d prev_from_cur = Eigen::Isometry3d::Identity();
      prev_from_cur.linear() = prior.r;
      prev_from_cur.translation() = prior.t;
      return Eigen::Isometry3d(prev_from_cur.inverse() * prev_from_world);
    };

    // Correspondences: landmarks (in the previous camera) <-> this frame's stereo observations.
    corr_.clear();
    for (size_t i = 0; i < cur.features.size(); ++i) {
      const Feature& f = cur.features[i];
      if (!f.tracked || f.id < 0) continue;
      auto it = landmarks_.find(f.id);
      if (it == landmarks_.end()) continue;
      Correspondence c;
      c.p_prev = prev_from_world * it->second.world_point;
      c.u_l = f.left.x;
      c.v = f.left.y;
      c.has_right = f.has_right && f.disparity_px > 0;
      c.u_r = c.has_right ? f.right.x : 0.0;
      c.feature = static_cast<int>(i);
      corr_.push_back(c);
    }
    const int n = static_cast<int>(corr_.size());
    out.used = n;
    if (n < min_points_) {
      out.reason = "too few tracked features with a landmark: " + std::to_string(n) +
                   " < min_points = " + std::to_string(min_points_);
      Restart(predicted_cam_from_world(), cur);
      return out;
    }

    // RANSAC on minimal sets of 3, each solved by Gauss-Newton from the prior; the prior itself
    // is the first hypothesis.
    std::vector<int> best;
    Motion best_motion = prior;
    CountInliers(prior, &best);
    std::uniform_int_distribution<int> pick(0, n - 1);
    int needed = ransac_iterations_;
    std::vector<int> sample(3), inliers;
    for (int it = 0; it < needed && it < ransac_iterations_; ++it) {
      sample[0] = pick(rng_);
      do sample[1] = pick(rng_);
      while (sample[1] == sample[0]);
      do sample[2] = pick(rng_);
      while (sample[2] == sample[0] || sample[2] == sample[1]);
      Motion m = prior;
      if (!GaussNewton(corr_, sample, k_, 6, 0.0, &m, nullptr)) continue;
      CountInliers(m, &inliers);
      if (inliers.size() > best.size()) {
        best.swap(inliers);
        best_motion = m;
        // Iterations for 99.9 % confidence of one all-inlier sample at this inlier ratio.
        const double w = static_cast<double>(best.size()) / n;
        const double p_good = w * w * w;
        if (p_good >= 1.0) {
          needed = it + 1;
        } else if (p_good > 0) {
          // In double and capped before the cast: a tiny p_good would overflow an int.
          const double n_iter = std::ceil(std::log(1e-3) / std::log1p(-p_good));
          needed = static_cast<int>(std::min(n_iter, static_cast<double>(ransac_iterations_)));
        }
      }
    }
    if (static_cast<int>(best.size()) < min_inliers_) {
      out.reason = "RANSAC found " + std::to_string(best.size()) + " inliers of " +
                   std::to_string(n) + " (min_inliers = " + std::to_string(min_inliers_) + ")";
      out.inliers = static_cast<int>(best.size());
      Restart(predicted_cam_from_world(), cur);
      return out;
    }
    // Refit on the inliers (robust), take the inliers of the refit, refit again.
    Motion motion = best_motion;
    Matrix6d normal;
    if (!GaussNewton(corr_, best, k_, 10, huber_px_, &motion, nullptr)) motion = best_motion;
    CountInliers(motion, &inliers);
    if (static_cast<int>(inliers.size()) < min_inliers_) {
      inliers = best;
      motion = best_motion;
    }
    if (!GaussNewton(corr_, inliers, k_, 10, huber_px_, &motion, &normal)) {
      out.reason = "the refit on " + std::to_string(inliers.size()) + " inliers is degenerate";
      out.inliers = static_cast<int>(inliers.size());
      Restart(predicted_cam_from_world(), cur);
      return out;
    }
    CountInliers(motion, &inliers);
    is_inlier_.assign(cur.features.size(), 0);
    for (int i : inliers) is_inlier_[corr_[i].feature] = 1;
    std::vector<char> is_outlier(cur.features.size(), 0);
    for (const Correspondence& c : corr_) {
      if (!is_inlier_[c.feature]) is_outlier[c.feature] = 1;
    }

    // The current frame joins the window at the motion-only pose.
    Eigen::Isometry3d prev_from_cur = Eigen::Isometry3d::Identity();
    prev_from_cur.linear() = motion.r;
    prev_from_cur.translation() = motion.t;
    const Eigen::Isometry3d cur_from_world = prev_from_cur.inverse() * prev_from_world;
    AddFrame(cur_from_world, cur, is_outlier);
    if (window_frames_ >= 2 && window_.size() >= 2) {
      if (ceres_solver_ ? AdjustCeres() : AdjustSchur()) MoveNewLandmarks();
    }

    const Eigen::Isometry3d world_from_cur = CamFromWorld(window_.back().cam_from_world).inverse();
    const Eigen::Isometry3d world_from_prev_adjusted =
        CamFromWorld(window_[window_.size() - 2].cam_from_world).inverse();
    out.cam_prev_from_cam_cur = window_output_
                                    ? reported_world_from_cam_.inverse() * world_from_cur
                                    : world_from_prev_adjusted.inverse() * world_from_cur;
    reported_world_from_cam_ = world_from_cur;

    double sum_sq = 0;
    for (int i : inliers) {
      const double e = ReprojectionError(motion, corr_[i], k_);
      sum_sq += e * e;
    }
    out.inliers = static_cast<int>(inliers.size());
    out.fitness = inliers.empty() ? std::numeric_limits<double>::quiet_NaN()
                                  : std::sqrt(sum_sq / inliers.size());
    const Eigen::LDLT<Matrix6d> ldlt(normal);
    if (ldlt.info() == Eigen::Success) {
      const Matrix6d cov = ldlt.solve(Matrix6d::Identity()) *
                           (pixel_sigma_px_ * pixel_sigma_px_ * covariance_scale_);
      if (cov.allFinite()) {
        out.covariance = 0.5 * (cov + cov.transpose());
        out.has_covariance = true;
      }
    }
    out.valid = true;
    return out;
  }

  std::vector<Eigen::Vector3d> MapPoints() const override {
    std::vector<Eigen::Vector3d> points;
    points.reserve(landmarks_.size());
    for (const auto& [id, lm] : landmarks_) points.push_back(lm.world_point);
    return points;
  }

 private:
  void CountInliers(const Motion& m, std::vector<int>* inliers) const {
    inliers->clear();
    for (int i = 0; i < static_cast<int>(corr_.size()); ++i) {
      if (ReprojectionError(m, corr_[i], k_) < inlier_px_) inliers->push_back(i);
    }
  }

  // Empties the window and starts it at `cam_from_world` with the frame's stereo points.
  void Restart(const Eigen::Isometry3d& cam_from_world, const FeatureSet& cur) {
    window_.clear();
    landmarks_.clear();
    reported_world_from_cam_ = cam_from_world.inverse();
    AddFrame(cam_from_world, cur, std::vector<char>(cur.features.size(), 0));
  }

  // Appends a frame: observations of the landmarks it tracks (not the RANSAC outliers, whose
  // landmarks are dropped) and new landmarks for its stereo points without one. Drops the oldest
  // frame beyond the window.
  void AddFrame(const Eigen::Isometry3d& cam_from_world, const FeatureSet& cur,
                const std::vector<char>& is_outlier) {
    WindowFrame frame;
    StoreCamFromWorld(cam_from_world, frame.cam_from_world);
    const Eigen::Isometry3d world_from_cam = cam_from_world.inverse();
    frame.observations.reserve(cur.features.size());
    for (size_t i = 0; i < cur.features.size(); ++i) {
      const Feature& f = cur.features[i];
      if (f.id < 0) continue;
      auto it = landmarks_.find(f.id);
      if (it != landmarks_.end() && (is_outlier[i] || !f.tracked)) {
        landmarks_.erase(it);  // its older observations lose their generation
        it = landmarks_.end();
      }
      if (it == landmarks_.end()) {
        if (!f.has_point || !(f.cam_point.z() > 0) || !f.cam_point.allFinite()) continue;
        Landmark lm;
        lm.world_point = world_from_cam * f.cam_point;
        lm.anchor_cam_point = f.cam_point;
        lm.generation = ++generations_;
        it = landmarks_.emplace(f.id, lm).first;
      }
      Observation o;
      o.id = f.id;
      o.generation = it->second.generation;
      o.u_l = f.left.x;
      o.v = f.left.y;
      o.has_right = f.has_right && f.disparity_px > 0;
      o.u_r = o.has_right ? f.right.x : 0.0;
      frame.observations.push_back(o);
      ++it->second.observations;
    }
    window_.push_back(std::move(frame));
    const size_t keep = static_cast<size_t>(std::max(window_frames_, 2));
    while (window_.size() > keep) {
      for (const Observation& o : window_.front().observations) {
        auto it = landmarks_.find(o.id);
        if (it == landmarks_.end() || it->second.generation != o.generation) continue;
        if (--it->second.observations <= 0) landmarks_.erase(it);
      }
      window_.pop_front();
    }
  }

  // Local bundle adjustment of the window with Ceres (ba_solver: ceres): poses (the oldest fixed)
  // and the landmarks seen at least twice, on stereo (or left-only) reprojection with a robust
  // loss, autodiff Jacobians, DENSE_SCHUR.
  bool AdjustCeres() {
    ceres::Problem::Options problem_options;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    std::unique_ptr<ceres::LossFunction> loss(
        cauchy_
            ? static_cast<ceres::LossFunction*>(new ceres::CauchyLoss(huber_px_ / pixel_sigma_px_))
            : new ceres::HuberLoss(huber_px_ / pixel_sigma_px_));
    const double inv_sigma = 1.0 / pixel_sigma_px_;
    int residuals = 0;
    for (size_t fi = 0; fi < window_.size(); ++fi) {
      WindowFrame& frame = window_[fi];
      const Eigen::Isometry3d cam_from_world = CamFromWorld(frame.cam_from_world);
      for (const Observation& o : frame.observations) {
        auto it = landmarks_.find(o.id);
        if (it == landmarks_.end() || it->second.generation != o.generation) continue;
        Landmark& lm = it->second;
        if (lm.observations < 2) continue;
        if ((cam_from_world * lm.world_point).z() <= 0.1) continue;
        ceres::CostFunction* cost;
        if (o.has_right) {
          cost = new ceres::AutoDiffCostFunction<StereoResidual, 3, 6, 3>(
              new StereoResidual{k_, o.u_l, o.v, o.u_r, inv_sigma});
        } else {
          cost = new ceres::AutoDiffCostFunction<MonoResidual, 2, 6, 3>(
              new MonoResidual{k_, o.u_l, o.v, inv_sigma});
        }
        problem.AddResidualBlock(cost, loss.get(), frame.cam_from_world, lm.world_point.data());
        ++residuals;
      }
    }
    if (residuals == 0) return false;
    if (problem.HasParameterBlock(window_.front().cam_from_world)) {
      problem.SetParameterBlockConstant(window_.front().cam_from_world);
    }
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_SCHUR;
    options.max_num_iterations = ba_iterations_;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    options.function_tolerance = 1e-5;
    ceres::Solver::Summary summary;
    // Keep the motion-only state if the solver fails.
    std::vector<std::array<double, 6>> saved_poses;
    for (const WindowFrame& f : window_) {
      std::array<double, 6> a;
      std::copy(f.cam_from_world, f.cam_from_world + 6, a.begin());
      saved_poses.push_back(a);
    }
    ceres::Solve(options, &problem, &summary);
    if (!summary.IsSolutionUsable()) {
      for (size_t i = 0; i < window_.size(); ++i) {
        std::copy(saved_poses[i].begin(), saved_poses[i].end(), window_[i].cam_from_world);
      }
      return false;
    }
    return true;
  }

  // Robust loss rho(s) of a squared whitened residual norm s, and its derivative (the IRLS
  // weight).
  double Rho(double s, double* weight) const {
    const double c = huber_px_ / pixel_sigma_px_;
    if (cauchy_) {
      *weight = 1.0 / (1.0 + s / (c * c));
      return c * c * std::log1p(s / (c * c));
    }
    if (s <= c * c) {
      *weight = 1.0;
      return s;
    }
    const double n = std::sqrt(s);
    *weight = c / n;
    return 2 * c * n - c * c;
  }

  // Whitened stereo (3 rows) or left-only (2 rows) residual of a camera point, and its Jacobian
  // in the camera point; 0 rows when the point is behind the camera.
  int Residual(const Eigen::Vector3d& pc, const Observation& o, double* r,
               Eigen::Matrix3d* jac) const {
    if (pc.z() <= 1e-3) return 0;
    const double s = 1.0 / pixel_sigma_px_;
    const double inv_z = 1.0 / pc.z();
    r[0] = (k_.fx * pc.x() * inv_z + k_.cx - o.u_l) * s;
    r[1] = (k_.fy * pc.y() * inv_z + k_.cy - o.v) * s;
    if (o.has_right) r[2] = (k_.fx * (pc.x() - k_.baseline_m) * inv_z + k_.cx - o.u_r) * s;
    if (jac != nullptr) {
      jac->setZero();
      (*jac)(0, 0) = k_.fx * inv_z * s;
      (*jac)(0, 2) = -k_.fx * pc.x() * inv_z * inv_z * s;
      (*jac)(1, 1) = k_.fy * inv_z * s;
      (*jac)(1, 2) = -k_.fy * pc.y() * inv_z * inv_z * s;
      (*jac)(2, 0) = k_.fx * inv_z * s;
      (*jac)(2, 2) = -k_.fx * (pc.x() - k_.baseline_m) * inv_z * inv_z * s;
    }
    return o.has_right ? 3 : 2;
  }

  // Local bundle adjustment of the window (ba_solver: schur, the default): the same problem as
  // AdjustCeres, solved by Levenberg-Marquardt with analytic Jacobians and the points eliminated
  // per landmark (Schur complement), leaving a dense 6(F-1) system of the free poses. A pose
  // update is left-multiplied: cam_from_world <- [Exp(dphi) | drho] cam_from_world.
  bool AdjustSchur() {
    const int nf = static_cast<int>(window_.size());
    const int np = nf - 1;  // the free poses: frames 1..nf-1
    struct BaObs {
      int frame;
      int lm;
      const Observation* o;
    };
    std::vector<BaObs> obs;
    std::vector<Landmark*> lms;
    std::unordered_map<int64_t, int> index;
    std::vector<Eigen::Isometry3d> poses(nf);
    for (int fi = 0; fi < nf; ++fi) {
      poses[fi] = CamFromWorld(window_[fi].cam_from_world);
      for (const Observation& o : window_[fi].observations) {
        auto it = landmarks_.find(o.id);
        if (it == landmarks_.end() || it->second.generation != o.generation) continue;
        if (it->second.observations < 2) continue;
        if ((poses[fi] * it->second.world_point).z() <= 0.1) continue;
        auto [slot, fresh] = index.emplace(o.id, static_cast<int>(lms.size()));
        if (fresh) lms.push_back(&it->second);
        obs.push_back({fi, slot->second, &o});
      }
    }
    const int nl = static_cast<int>(lms.size());
    if (obs.empty() || nl == 0) return false;
    // Observations grouped by landmark (counting sort).
    std::vector<int> start(nl + 1, 0), order(obs.size());
    for (const BaObs& b : obs) ++start[b.lm + 1];
    for (int i = 0; i < nl; ++i) start[i + 1] += start[i];
    {
      std::vector<int> fill(start.begin(), start.end() - 1);
      for (int i = 0; i < static_cast<int>(obs.size()); ++i) order[fill[obs[i].lm]++] = i;
    }
    std::vector<Eigen::Vector3d> points(nl);
    for (int i = 0; i < nl; ++i) points[i] = lms[i]->world_point;

    auto cost_of = [&](const std::vector<Eigen::Isometry3d>& ps,
                       const std::vector<Eigen::Vector3d>& pts) {
      double cost = 0;
      for (const BaObs& b : obs) {
        double r[3], w;
        const int rows = Residual(ps[b.frame] * pts[b.lm], *b.o, r, nullptr);
        if (rows == 0) return std::numeric_limits<double>::infinity();
        double s = 0;
        for (int a = 0; a < rows; ++a) s += r[a] * r[a];
        cost += Rho(s, &w);
      }
      return cost;
    };

    std::vector<Matrix6d> u(np);
    std::vector<Vector6d> bc(np);
    std::vector<Eigen::Matrix3d> v(nl);
    std::vector<Eigen::Vector3d> bp(nl);
    std::vector<Eigen::Matrix<double, 6, 3>> w_obs(obs.size());
    std::vector<Eigen::Matrix<double, 6, 3>> wv(obs.size());
    std::vector<Eigen::Matrix3d> v_inv(nl);
    Eigen::MatrixXd s_mat(6 * np, 6 * np);
    Eigen::VectorXd rhs(6 * np);
    double lambda = 1e-4;
    bool improved = false;
    double cost = cost_of(poses, points);
    if (!std::isfinite(cost)) return false;
    for (int iter = 0; iter < ba_iterations_; ++iter) {
      for (auto& m : u) m.setZero();
      for (auto& b : bc) b.setZero();
      for (auto& m : v) m.setZero();
      for (auto& b : bp) b.setZero();
      for (size_t i = 0; i < obs.size(); ++i) {
        const BaObs& b = obs[i];
        const Eigen::Vector3d pc = poses[b.frame] * points[b.lm];
        double r[3];
        Eigen::Matrix3d jproj;
        const int rows = Residual(pc, *b.o, r, &jproj);
        w_obs[i].setZero();
        if (rows == 0) continue;  // not reached: cost_of refuses such states
        double s = 0;
        for (int a = 0; a < rows; ++a) s += r[a] * r[a];
        double weight;
        Rho(s, &weight);
        const Eigen::Matrix3d jp = jproj * poses[b.frame].linear();
        Eigen::Matrix<double, 3, 6> jc;
        jc.leftCols<3>() = jproj;
        Eigen::Matrix3d pc_cross;
        pc_cross << 0, -pc.z(), pc.y(), pc.z(), 0, -pc.x(), -pc.y(), pc.x(), 0;
        jc.rightCols<3>() = -jproj * pc_cross;
        const Eigen::Map<const Eigen::Vector3d> rv(r);
        const int f = b.frame - 1;
        if (rows == 3) {
          v[b.lm].noalias() += weight * jp.transpose() * jp;
          bp[b.lm].noalias() += weight * jp.transpose() * rv;
          if (f >= 0) {
            u[f].noalias() += weight * jc.transpose() * jc;
            bc[f].noalias() += weight * jc.transpose() * rv;
            w_obs[i].noalias() = weight * jc.transpose() * jp;
          }
        } else {
          const auto jp2 = jp.topRows<2>();
          const auto jc2 = jc.topRows<2>();
          const auto r2 = rv.head<2>();
          v[b.lm].noalias() += weight * jp2.transpose() * jp2;
          bp[b.lm].noalias() += weight * jp2.transpose() * r2;
          if (f >= 0) {
            u[f].noalias() += weight * jc2.transpose() * jc2;
            bc[f].noalias() += weight * jc2.transpose() * r2;
            w_obs[i].noalias() = weight * jc2.transpose() * jp2;
          }
        }
      }
      bool accepted = false;
      for (int attempt = 0; attempt < 6 && !accepted; ++attempt) {
        s_mat.setZero();
        for (int f = 0; f < np; ++f) {
          Matrix6d d = u[f];
          d.diagonal() *= (1.0 + lambda);
          d.diagonal().array() += 1e-9;
          s_mat.block<6, 6>(6 * f, 6 * f) = d;
          rhs.segment<6>(6 * f) = bc[f];
        }
        for (int l = 0; l < nl; ++l) {
          Eigen::Matrix3d vl = v[l];
          vl.diagonal() *= (1.0 + lambda);
          vl.diagonal().array() += 1e-9;
          v_inv[l] = vl.inverse();
          for (int a = start[l]; a < start[l + 1]; ++a) {
            const int ia = order[a];
            const int fa = obs[ia].frame - 1;
            if (fa < 0) continue;
            wv[ia].noalias() = w_obs[ia] * v_inv[l];
            rhs.segment<6>(6 * fa).noalias() -= wv[ia] * bp[l];
            for (int c = start[l]; c < start[l + 1]; ++c) {
              const int ic = order[c];
              const int fc = obs[ic].frame - 1;
              if (fc < 0) continue;
              s_mat.block<6, 6>(6 * fa, 6 * fc).noalias() -= wv[ia] * w_obs[ic].transpose();
            }
          }
        }
        const Eigen::LDLT<Eigen::MatrixXd> ldlt(s_mat);
        if (ldlt.info() != Eigen::Success) {
          lambda *= 10;
          continue;
        }
        const Eigen::VectorXd dx = -ldlt.solve(rhs);
        if (!dx.allFinite()) {
          lambda *= 10;
          continue;
        }
        std::vector<Eigen::Isometry3d> new_poses = poses;
        for (int f = 0; f < np; ++f) {
          Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
          step.linear() = ExpSo3(dx.segment<3>(6 * f + 3));
          step.translation() = dx.segment<3>(6 * f);
          new_poses[f + 1] = step * poses[f + 1];
        }
        std::vector<Eigen::Vector3d> new_points = points;
        for (int l = 0; l < nl; ++l) {
          Eigen::Vector3d g = bp[l];
          for (int a = start[l]; a < start[l + 1]; ++a) {
            const int ia = order[a];
            const int fa = obs[ia].frame - 1;
            if (fa >= 0) g.noalias() += w_obs[ia].transpose() * dx.segment<6>(6 * fa);
          }
          new_points[l] -= v_inv[l] * g;
        }
        const double new_cost = cost_of(new_poses, new_points);
        if (new_cost < cost) {
          accepted = true;
          const double decrease = (cost - new_cost) / cost;
          cost = new_cost;
          poses.swap(new_poses);
          points.swap(new_points);
          lambda = std::max(lambda * 0.1, 1e-9);
          improved = true;
          if (decrease < 1e-6) iter = ba_iterations_;
        } else {
          lambda *= 10;
        }
      }
      if (!accepted) break;
    }
    if (!improved) return false;
    for (int f = 1; f < nf; ++f) StoreCamFromWorld(poses[f], window_[f].cam_from_world);
    for (int l = 0; l < nl; ++l) lms[l]->world_point = points[l];
    return true;
  }

  // Landmarks seen only by the newest frame move with it.
  void MoveNewLandmarks() {
    const Eigen::Isometry3d world_from_cur = CamFromWorld(window_.back().cam_from_world).inverse();
    for (const Observation& o : window_.back().observations) {
      auto it = landmarks_.find(o.id);
      if (it == landmarks_.end() || it->second.generation != o.generation) continue;
      if (it->second.observations == 1) {
        it->second.world_point = world_from_cur * it->second.anchor_cam_point;
      }
    }
  }

  int window_frames_;
  int ransac_iterations_;
  double inlier_px_;
  int min_points_;
  int min_inliers_;
  double huber_px_;
  bool cauchy_;
  bool ceres_solver_;
  double pixel_sigma_px_;
  int ba_iterations_;
  bool window_output_;
  double covariance_scale_;
  std::mt19937 rng_;

  StereoCamera k_{};
  std::deque<WindowFrame> window_;
  std::unordered_map<int64_t, Landmark> landmarks_;
  int64_t generations_ = 0;
  Eigen::Isometry3d reported_world_from_cam_ = Eigen::Isometry3d::Identity();
  // Per-frame scratch.
  std::vector<Correspondence> corr_;
  std::vector<char> is_inlier_;
};

const StereobenchParamSpec kParams[] = {
    IntParam("window_frames", 5, 1, 50, "",
             "frames in the local bundle adjustment (1 = motion-only, no adjustment)"),
    IntParam("ransac_iterations", 100, 1, 100000, "", "RANSAC iteration cap (3-point samples)"),
    DoubleParam("inlier_threshold_px", 2.0, 0.01, 100.0, "px",
                "stereo reprojection error (norm of u_l, v, u_r residuals) of an inlier"),
    IntParam("min_points", 6, 3, 100000, "", "fewest correspondences to try"),
    IntParam("min_inliers", 10, 3, 100000, "", "fewest inliers of a valid estimate"),
    DoubleParam("huber_px", 1.0, 0.01, 100.0, "px",
                "robust loss scale of the refit and the bundle adjustment"),
    EnumParam("ba_solver", "schur", "schur,ceres",
              "bundle adjustment solver: schur (Levenberg-Marquardt, analytic Jacobians, points "
              "eliminated per landmark) or ceres (autodiff, DENSE_SCHUR; the same problem)"),
    EnumParam("ba_loss", "huber", "huber,cauchy", "robust loss of the bundle adjustment"),
    DoubleParam("pixel_sigma_px", 1.0, 0.01, 100.0, "px",
                "pixel noise of the observations (residual and covariance scale)"),
    IntParam("ba_iterations", 5, 1, 1000, "", "Ceres iteration cap of the bundle adjustment"),
    EnumParam("output", "window", "window,relative",
              "window: motion from the last reported pose to the adjusted current pose; "
              "relative: the adjusted previous-to-current motion"),
    DoubleParam("covariance_scale", 1.0, 1e-6, 1e6, "",
                "factor on the motion-only covariance handed to fusion"),
    IntParam("seed", 1, 0, 2147483647, "", "RANSAC random seed"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::SlidingWindowBa, "sliding_window_ba", "1.0.0",
                            "stereo reprojection RANSAC + motion-only Gauss-Newton, then a Ceres "
                            "local bundle adjustment over a sliding window",
                            stereobench::kParams, SB_FLAG_NEEDS_TRACKS)
