// Estimator `rigid_3d3d`: the rigid motion (rotation and translation, no scale) between the 3D
// points of features tracked from the previous frame, Umeyama/Horn closed form inside RANSAC.
//
// Correspondences are features with the same id and has_point in both frames; the model maps the
// current camera frame into the previous one, p_prev = T * p_cur, so T is cam_prev_from_cam_cur.
// RANSAC draws 3 non-collinear correspondences, counts the others within an inlier threshold and
// stops adaptively at the requested confidence; the best model is refitted on all its inliers
// and the inliers are recounted once.
//
// The inlier threshold is either fixed (inlier_threshold_m) or scaled with depth: stereo depth
// noise grows as z^2 * sigma_d / (fx * b), so at 20 m a 5 cm threshold would reject every correct
// point while at 1 m it would accept gross outliers.
//
// Covariance: with the perturbation T' = (Exp(dw) * R, t + dt), each inlier contributes the
// Jacobian J_i = [-I, [R p_i]x] of its residual; cov([dt; dw]) = s^2 (sum J_i^T J_i)^-1 with s^2
// the residual variance per coordinate, sum |r_i|^2 / (3 n - 6).
#include "stereobench/error.h"
#include "stereobench/plugin.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

namespace stereobench {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

class Rigid3d3d : public Estimator {
 public:
  Rigid3d3d(const ParamValues& p, const HostServices& /*host*/) {
    depth_scaled_ = p.GetString("threshold") == "depth_scaled";
    inlier_threshold_m_ = p.GetDouble("inlier_threshold_m");
    disparity_sigma_px_ = p.GetDouble("disparity_sigma_px");
    weighted_ = p.GetString("weighting") == "inverse_depth_variance";
    threshold_sigmas_ = p.GetDouble("threshold_sigmas");
    max_iterations_ = static_cast<int>(p.GetInt("max_iterations"));
    confidence_ = p.GetDouble("confidence");
    min_inliers_ = static_cast<int>(p.GetInt("min_inliers"));
    max_depth_m_ = p.GetDouble("max_depth_m");
    rng_.seed(static_cast<uint32_t>(p.GetInt("seed")));
  }

  MotionEstimate Estimate(const EstimatorInput& input) override {
    MotionEstimate out;
    if (input.prev == nullptr || input.cur == nullptr || input.prev->features.empty()) {
      out.reason = "no previous frame";
      return out;
    }
    Collect(input);
    const int n = static_cast<int>(prev_pts_.size());
    out.used = n;
    if (n < 3) {
      out.reason = "rigid_3d3d: " + std::to_string(n) +
                   " tracked features with 3D points in both frames, at least 3 needed";
      return out;
    }

    Eigen::Isometry3d best = Eigen::Isometry3d::Identity();
    int best_count = -1;
    const int needed = std::max(3, min_inliers_);
    int iterations = max_iterations_;
    std::uniform_int_distribution<int> pick(0, n - 1);
    for (int it = 0; it < iterations; ++it) {
      int a = pick(rng_), b = pick(rng_), c = pick(rng_);
      if (a == b || a == c || b == c) continue;
      // Nearly collinear triples leave the rotation about their line undetermined.
      const Eigen::Vector3d ab = cur_pts_[b] - cur_pts_[a], ac = cur_pts_[c] - cur_pts_[a];
      if (ab.cross(ac).norm() < 1e-6 * ab.squaredNorm() + 1e-12) continue;
      idx_ = {a, b, c};
      const Eigen::Isometry3d model = Fit(idx_);
      const int count = CountInliers(model, nullptr);
      if (count > best_count) {
        best_count = count;
        best = model;
        // Adaptive stopping: iterations that draw one all-inlier sample with `confidence`.
        const double w = static_cast<double>(count) / n;
        const double p_fail = 1.0 - w * w * w;
        if (p_fail >= 1.0) {
          // No inlier at all (a sample containing outliers fits none): nothing to adapt to.
        } else if (p_fail <= 1e-12) {
          iterations = std::min(iterations, it + 1);
        } else {
          const double k = std::log(1.0 - confidence_) / std::log(p_fail);
          if (k < iterations) iterations = std::max(it + 1, static_cast<int>(std::ceil(k)));
        }
      }
    }
    if (best_count < 3) {
      out.reason = "rigid_3d3d: no non-degenerate sample among " + std::to_string(n) + " points";
      return out;
    }
    // Refit on all inliers, recount, refit once more on the recounted set.
    CountInliers(best, &inliers_);
    for (int round = 0; round < 2 && inliers_.size() >= 3; ++round) {
      best = weighted_ ? WeightedFit(inliers_) : Fit(inliers_);
      CountInliers(best, &inliers_);
    }
    out.inliers = static_cast<int>(inliers_.size());
    if (out.inliers < needed) {
      out.reason = "rigid_3d3d: " + std::to_string(out.inliers) + " inliers of " +
                   std::to_string(n) + ", at least " + std::to_string(needed) + " needed";
      return out;
    }
    best = weighted_ ? WeightedFit(inliers_) : Fit(inliers_);

    Eigen::Matrix<double, 6, 6> info = Eigen::Matrix<double, 6, 6>::Zero();
    double sum_sq = 0;
    for (int i : inliers_) {
      const Eigen::Vector3d q = best.linear() * cur_pts_[i];
      sum_sq += (prev_pts_[i] - (q + best.translation())).squaredNorm();
      Eigen::Matrix<double, 3, 6> j;
      j.leftCols<3>() = -Eigen::Matrix3d::Identity();
      j.rightCols<3>() = Skew(q);
      info += j.transpose() * j;
    }
    const int m = out.inliers;
    const double s2 = sum_sq / std::max(1, 3 * m - 6);
    out.valid = true;
    out.cam_prev_from_cam_cur = best;
    out.fitness = std::sqrt(sum_sq / m);
    // Exact fits give s2 = 0; a tiny floor keeps the covariance invertible downstream.
    out.covariance = std::max(s2, 1e-12) * info.inverse();
    out.has_covariance = out.covariance.allFinite();
    if (!out.has_covariance) out.covariance.setIdentity();
    return out;
  }

 private:
  void Collect(const EstimatorInput& input) {
    by_id_.clear();
    for (size_t i = 0; i < input.prev->features.size(); ++i) {
      const Feature& f = input.prev->features[i];
      if (f.has_point && f.id >= 0) by_id_[f.id] = static_cast<int>(i);
    }
    prev_pts_.clear();
    cur_pts_.clear();
    sigma_.clear();
    weight_.clear();
    double fb = 0;
    if (input.frame != nullptr && input.frame->calibration != nullptr) {
      const PinholeStereo& cam = input.frame->calibration->rectified;
      fb = cam.fx * cam.baseline_m;
    }
    for (const Feature& f : input.cur->features) {
      if (!f.has_point || f.id < 0) continue;
      const auto it = by_id_.find(f.id);
      if (it == by_id_.end()) continue;
      const Eigen::Vector3d& p = input.prev->features[it->second].cam_point;
      if (max_depth_m_ > 0 && (p.z() > max_depth_m_ || f.cam_point.z() > max_depth_m_)) continue;
      prev_pts_.push_back(p);
      cur_pts_.push_back(f.cam_point);
      double thr = inlier_threshold_m_;
      if (depth_scaled_ && fb > 0) {
        const double s_prev = p.z() * p.z() * disparity_sigma_px_ / fb;
        const double s_cur = f.cam_point.z() * f.cam_point.z() * disparity_sigma_px_ / fb;
        thr = std::max(thr, threshold_sigmas_ * std::sqrt(s_prev * s_prev + s_cur * s_cur));
      }
      sigma_.push_back(thr * thr);
      // Weight of the final fit: the inverse of the stereo depth variance of both points (the
      // noise of a triangulated point grows as z^2), so far points do not dominate.
      double var = 1.0;
      if (fb > 0) {
        const double s_prev = p.z() * p.z() * disparity_sigma_px_ / fb;
        const double s_cur = f.cam_point.z() * f.cam_point.z() * disparity_sigma_px_ / fb;
        var = s_prev * s_prev + s_cur * s_cur + 1e-6;
      }
      weight_.push_back(1.0 / var);
    }
  }

  // Weighted Horn/Umeyama (no scale): minimises sum w_i |prev_i - (R cur_i + t)|^2.
  Eigen::Isometry3d WeightedFit(const std::vector<int>& idx) const {
    double total = 0;
    Eigen::Vector3d c_src = Eigen::Vector3d::Zero(), c_dst = Eigen::Vector3d::Zero();
    for (int i : idx) {
      total += weight_[i];
      c_src += weight_[i] * cur_pts_[i];
      c_dst += weight_[i] * prev_pts_[i];
    }
    c_src /= total;
    c_dst /= total;
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    for (int i : idx) h += weight_[i] * (cur_pts_[i] - c_src) * (prev_pts_[i] - c_dst).transpose();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = svd.matrixV() * d * svd.matrixU().transpose();
    t.translation() = c_dst - t.linear() * c_src;
    return t;
  }

  Eigen::Isometry3d Fit(const std::vector<int>& idx) {
    src_.resize(3, static_cast<Eigen::Index>(idx.size()));
    dst_.resize(3, static_cast<Eigen::Index>(idx.size()));
    for (size_t k = 0; k < idx.size(); ++k) {
      src_.col(k) = cur_pts_[idx[k]];
      dst_.col(k) = prev_pts_[idx[k]];
    }
    Eigen::Isometry3d t;
    t.matrix() = Eigen::umeyama(src_, dst_, false);
    return t;
  }

  int CountInliers(const Eigen::Isometry3d& model, std::vector<int>* inliers) const {
    if (inliers != nullptr) inliers->clear();
    int count = 0;
    for (size_t i = 0; i < prev_pts_.size(); ++i) {
      if ((prev_pts_[i] - model * cur_pts_[i]).squaredNorm() <= sigma_[i]) {
        ++count;
        if (inliers != nullptr) inliers->push_back(static_cast<int>(i));
      }
    }
    return count;
  }

  bool depth_scaled_;
  double inlier_threshold_m_;
  double disparity_sigma_px_;
  double threshold_sigmas_;
  int max_iterations_;
  double confidence_;
  int min_inliers_;
  double max_depth_m_;
  std::mt19937 rng_;
  std::unordered_map<int64_t, int> by_id_;
  std::vector<Eigen::Vector3d> prev_pts_, cur_pts_;
  std::vector<double> sigma_;   // squared inlier threshold of each correspondence, m^2
  std::vector<double> weight_;  // 1 / depth variance of each correspondence, 1/m^2
  bool weighted_;
  std::vector<int> idx_, inliers_;
  Eigen::Matrix3Xd src_, dst_;
};

const StereobenchParamSpec kParams[] = {
    EnumParam("threshold", "depth_scaled", "fixed,depth_scaled",
              "inlier threshold: inlier_threshold_m, or that floor raised by the stereo depth "
              "noise"),
    DoubleParam("inlier_threshold_m", 0.05, 1e-6, 1000, "m",
                "3D residual threshold (fixed mode), floor of the depth-scaled one"),
    EnumParam("weighting", "inverse_depth_variance", "none,inverse_depth_variance",
              "weights of the refit on the inliers: equal, or 1 / stereo depth variance"),
    DoubleParam("disparity_sigma_px", 0.5, 0, 100, "px",
                "disparity noise behind the depth-scaled threshold z^2 sigma_d / (fx b)"),
    DoubleParam("threshold_sigmas", 3, 0, 100, "",
                "depth-scaled threshold in standard deviations of the combined depth noise"),
    IntParam("max_iterations", 500, 1, 1000000, "", "RANSAC iterations at most"),
    DoubleParam("confidence", 0.999, 0.5, 0.999999, "",
                "probability of drawing one outlier-free sample, for adaptive stopping"),
    IntParam("min_inliers", 6, 3, 1000000, "", "fewer inliers make the estimate invalid"),
    DoubleParam("max_depth_m", 0, 0, 1e6, "m",
                "ignore points farther than this in either frame; 0 = no limit"),
    IntParam("seed", 42, 0, 4294967295.0, "", "seed of the RANSAC sampler (runs are repeatable)"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::Rigid3d3d, "rigid_3d3d", "1.0.0",
                            "RANSAC + Umeyama rigid motion between tracked 3D points",
                            stereobench::kParams, SB_FLAG_NEEDS_TRACKS)
