// Estimator `mean_shift`: the thesis's position estimate. "Each tracked feature gives an estimate
// of the robot's shift. To minimize errors, outliers outside a distance of 40 cms. of the
// estimates average were removed. Once the outliers have been filtered, the average of the
// remaining estimates was calculated."
//
// For a feature seen at p_prev and p_cur (camera frame) under a pure translation t of the camera,
// p_prev = p_cur + t, so t_i = p_prev_i - p_cur_i is one estimate of cam_prev_from_cam_cur's
// translation. The rotation is the identity, as in the thesis (its robot drove straight legs).
// outlier_passes > 1 repeats the gate around the new mean (the thesis does it once).
//
// Covariance: the translation block is the standard error of the mean, S / n with S the sample
// covariance of the kept shifts, plus translation_sigma_floor_m^2; the rotation block is
// rotation_sigma_rad^2: the estimator measures no rotation, and a wide variance tells a fusion
// filter to keep its own heading.
#include "stereobench/error.h"
#include "stereobench/plugin.h"

#include <Eigen/Core>

#include <cmath>
#include <string>
#include <unordered_map>
#include <vector>

namespace stereobench {
namespace {

class MeanShift : public Estimator {
 public:
  MeanShift(const ParamValues& p, const HostServices& /*host*/) {
    outlier_gate_m_ = p.GetDouble("outlier_gate_m");
    min_features_ = static_cast<int>(p.GetInt("min_features"));
    outlier_passes_ = static_cast<int>(p.GetInt("outlier_passes"));
    translation_sigma_floor_m_ = p.GetDouble("translation_sigma_floor_m");
    rotation_sigma_rad_ = p.GetDouble("rotation_sigma_rad");
  }

  MotionEstimate Estimate(const EstimatorInput& input) override {
    MotionEstimate out;
    if (input.prev == nullptr || input.cur == nullptr || input.prev->features.empty()) {
      out.reason = "no previous frame";
      return out;
    }
    by_id_.clear();
    for (size_t i = 0; i < input.prev->features.size(); ++i) {
      const Feature& f = input.prev->features[i];
      if (f.has_point && f.id >= 0) by_id_[f.id] = static_cast<int>(i);
    }
    shifts_.clear();
    for (const Feature& f : input.cur->features) {
      if (!f.has_point || f.id < 0) continue;
      const auto it = by_id_.find(f.id);
      if (it == by_id_.end()) continue;
      shifts_.push_back(input.prev->features[it->second].cam_point - f.cam_point);
    }
    const int n = static_cast<int>(shifts_.size());
    out.used = n;
    if (n < min_features_) {
      out.reason = "mean_shift: " + std::to_string(n) +
                   " tracked features with 3D points in both frames, at least " +
                   std::to_string(min_features_) + " needed";
      return out;
    }

    // The gate is centred on the mean of all estimates, then (optionally) on the kept ones'.
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& t : shifts_) mean += t;
    mean /= n;
    keep_.assign(n, 1);
    int kept = n;
    const double gate2 = outlier_gate_m_ * outlier_gate_m_;
    for (int pass = 0; pass < outlier_passes_; ++pass) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      kept = 0;
      for (int i = 0; i < n; ++i) {
        keep_[i] = (shifts_[i] - mean).squaredNorm() <= gate2;
        if (keep_[i]) {
          sum += shifts_[i];
          ++kept;
        }
      }
      if (kept == 0) break;
      mean = sum / kept;
    }
    out.inliers = kept;
    if (kept < min_features_) {
      out.reason = "mean_shift: " + std::to_string(kept) + " of " + std::to_string(n) +
                   " shifts within " + std::to_string(outlier_gate_m_) +
                   " m of their mean, at least " + std::to_string(min_features_) + " needed";
      return out;
    }

    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    double sum_sq = 0;
    for (int i = 0; i < n; ++i) {
      if (!keep_[i]) continue;
      const Eigen::Vector3d d = shifts_[i] - mean;
      scatter += d * d.transpose();
      sum_sq += d.squaredNorm();
    }
    out.valid = true;
    out.cam_prev_from_cam_cur = Eigen::Isometry3d::Identity();
    out.cam_prev_from_cam_cur.translation() = mean;
    out.fitness = std::sqrt(sum_sq / kept);
    out.covariance.setZero();
    const Eigen::Matrix3d sample_cov =
        kept > 1 ? Eigen::Matrix3d(scatter / (kept - 1)) : Eigen::Matrix3d::Zero();
    out.covariance.topLeftCorner<3, 3>() = sample_cov / kept + translation_sigma_floor_m_ *
                                                                   translation_sigma_floor_m_ *
                                                                   Eigen::Matrix3d::Identity();
    out.covariance.bottomRightCorner<3, 3>() =
        rotation_sigma_rad_ * rotation_sigma_rad_ * Eigen::Matrix3d::Identity();
    out.has_covariance = true;
    return out;
  }

 private:
  double outlier_gate_m_;
  int min_features_;
  int outlier_passes_;
  double translation_sigma_floor_m_;
  double rotation_sigma_rad_;
  std::unordered_map<int64_t, int> by_id_;
  std::vector<Eigen::Vector3d> shifts_;
  std::vector<uint8_t> keep_;
};

const StereobenchParamSpec kParams[] = {
    DoubleParam("outlier_gate_m", 0.40, 0, 1000, "m",
                "shifts farther than this from the mean are outliers (thesis: 40 cm)"),
    IntParam("min_features", 3, 1, 1000000, "",
             "fewer tracked 3D features (before or after the gate) make the estimate invalid"),
    IntParam("outlier_passes", 1, 1, 100, "",
             "times the gate is applied, re-centred on the kept mean (thesis: 1)"),
    DoubleParam("translation_sigma_floor_m", 0.001, 0, 10, "m",
                "added to the standard error of the mean shift, per axis"),
    DoubleParam("rotation_sigma_rad", 1.0, 0, 100, "rad",
                "reported rotation uncertainty (the estimator measures no rotation)"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::MeanShift, "mean_shift", "1.0.0",
                            "thesis: robot shift as the gated mean of per-feature 3D shifts",
                            stereobench::kParams, SB_FLAG_NEEDS_TRACKS)
