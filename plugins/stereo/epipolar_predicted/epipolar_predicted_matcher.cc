// Stereo plugin `epipolar_predicted`: the stereo matching of the thesis ("KLT stereo
// landmarks"): features are detected in both images; for each left feature the right features
// within max_epipolar_dist_px (thesis: 20) of its epipolar line are candidates, and the one whose
// disparity is closest to the predicted disparity wins, if it lies within a window around it.
// The prediction comes from the odometry, as the thesis's does ("determined with the distance
// moved by the robot ... obtained from the robot's odometry"): a tracked feature's own
// (Feature::predicted_disparity_px: the host moves its previous 3D point by the odometry), else
// the thesis's d = f·B / Z with Z the scene depth reduced by the distance moved: the scene depth
// starts at prior_depth_m on the first frame (the thesis's robot starts about 7 m from the wall,
// 721.5 cm in its Table 2) and every frame loses the forward (optical-axis) distance the
// odometry moved since the previous frame (StereoInput::cam_prev_from_cam_cur_prior), never below
// min_scene_depth_m. With scene_depth: last_matches the depth the distance is taken from is the
// median depth of the previous frame's matches instead (the prior only until a frame matched),
// for scenes that are not one wall ahead. Afterwards duplicates are removed: when two left
// features chose one right feature, the one whose disparity is closer to its prediction keeps it.
//
// Needs (declared): wheel odometry, as the thesis predicts each disparity from the robot's
// odometry, so the pipeline is refused on a sequence without it; a depth prior (a tracker stage,
// whose features carry their previous 3D points); right-image features.
//
// Epipolar lines come from the fundamental matrix F (l_right = F·x_left), so the same code works
// for rectified images (F from K and the baseline: horizontal lines) and for raw ones (F from the
// raw K_l, K_r, R, T of the calibration: `geometry: raw`).
#include "stereobench/plugin.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace stereobench {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& t) {
  Eigen::Matrix3d s;
  s << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  return s;
}

Eigen::Matrix3d ToEigen(const cv::Matx33d& m) {
  Eigen::Matrix3d e;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e(r, c) = m(r, c);
  return e;
}

// F with x_right^T F x_left = 0 for a rig where p_right = R p_left + T.
Eigen::Matrix3d FundamentalMatrix(const Eigen::Matrix3d& k_left, const Eigen::Matrix3d& k_right,
                                  const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  return k_right.inverse().transpose() * Skew(t) * r * k_left.inverse();
}

class EpipolarPredictedMatcher : public StereoMatcher {
 public:
  EpipolarPredictedMatcher(const ParamValues& p, const HostServices& /*host*/)
      : max_epipolar_dist_px_(p.GetDouble("max_epipolar_dist_px")),
        disparity_window_px_(p.GetDouble("disparity_window_px")),
        prior_depth_m_(p.GetDouble("prior_depth_m")),
        prior_disparity_window_px_(p.GetDouble("prior_disparity_window_px")),
        min_disparity_px_(p.GetDouble("min_disparity_px")),
        min_scene_depth_m_(p.GetDouble("min_scene_depth_m")),
        from_last_matches_(p.GetString("scene_depth") == "last_matches"),
        use_raw_(p.GetString("geometry") == "raw"),
        scene_depth_m_(prior_depth_m_) {}

  // The scene depth the last Match predicted the features without their own prediction from
  // (m): prior_depth_m reduced by the distances moved.
  double SceneDepth() const { return scene_depth_m_; }

  void Match(const StereoInput& input, FeatureSet* left) override {
    if (input.right_features == nullptr) {
      throw Error(ErrorCode::kInput,
                  "epipolar_predicted: StereoInput::right_features is null; the host must run the "
                  "detector on the right image (the plugin declares SB_FLAG_NEEDS_RIGHT_FEATURES)");
    }
    if (input.frame == nullptr || input.frame->calibration == nullptr) {
      throw Error(ErrorCode::kInput,
                  "epipolar_predicted: StereoInput::frame->calibration is null; the epipolar "
                  "geometry needs the stereo calibration");
    }
    const StereoCalibration& calib = *input.frame->calibration;
    const PinholeStereo& rect = calib.rectified;
    if (rect.fx <= 0 || rect.baseline_m <= 0) {
      throw Error(ErrorCode::kInput,
                  "epipolar_predicted: calibration has fx = " + std::to_string(rect.fx) +
                      ", baseline_m = " + std::to_string(rect.baseline_m) + "; both must be > 0");
    }
    const Eigen::Matrix3d f = Fundamental(calib);
    const FeatureSet& right = *input.right_features;
    const size_t n_left = left->features.size();
    const size_t n_right = right.features.size();
    // The scene depth, reduced by the forward distance the odometry moved since the last frame.
    if (input.cam_prev_from_cam_cur_prior) {
      scene_depth_m_ =
          std::max(min_scene_depth_m_,
                   scene_depth_m_ - input.cam_prev_from_cam_cur_prior->translation().z());
    }
    if (n_left == 0 || n_right == 0) return;

    // The thesis's prediction for features without their own: d = f·B / Z.
    const double prior_disparity_px = rect.fx * rect.baseline_m / scene_depth_m_;
    // The disparity window bounds x_right whatever F is, so right features sorted by x give each
    // left feature its few candidates by binary search; the epipolar distance is checked on those.
    by_x_.clear();
    for (size_t j = 0; j < n_right; ++j)
      by_x_.emplace_back(right.features[j].left.x, static_cast<int>(j));
    std::sort(by_x_.begin(), by_x_.end());
    constexpr double kInf = std::numeric_limits<double>::infinity();
    choice_.assign(n_left, -1);
    choice_err_.assign(n_left, kInf);
    for (size_t i = 0; i < n_left; ++i) {
      const Feature& fl = left->features[i];
      if (fl.has_right) continue;
      const Eigen::Vector3d line = f * Eigen::Vector3d(fl.left.x, fl.left.y, 1.0);
      const double norm = std::hypot(line.x(), line.y());
      if (norm <= 0) continue;
      const bool own = fl.predicted_disparity_px > 0;
      const double predicted = own ? fl.predicted_disparity_px : prior_disparity_px;
      const double window = own ? disparity_window_px_ : prior_disparity_window_px_;
      const double max_line_value = max_epipolar_dist_px_ * norm;
      // d = x_left - x_right in [max(min_disparity, predicted - window), predicted + window].
      const double d_lo = std::max(min_disparity_px_, predicted - window);
      const double d_hi = predicted + window;
      if (d_lo > d_hi) continue;
      const float x_lo = static_cast<float>(fl.left.x - d_hi);
      const float x_hi = static_cast<float>(fl.left.x - d_lo);
      auto it = std::lower_bound(by_x_.begin(), by_x_.end(),
                                 std::make_pair(x_lo, std::numeric_limits<int>::min()));
      // Ties in |d - predicted| go to the smaller disparity (the thesis picks "the lowest
      // disparity near the predicted one"), then to the feature nearer the line.
      double best_d = kInf, best_line = kInf;
      for (; it != by_x_.end() && it->first <= x_hi; ++it) {
        const cv::Point2f& xr = right.features[it->second].left;
        const double line_value = std::abs(line.x() * xr.x + line.y() * xr.y + line.z());
        if (line_value > max_line_value) continue;
        const double d = fl.left.x - xr.x;
        const double err = std::abs(d - predicted);
        const bool better =
            err < choice_err_[i] ||
            (err == choice_err_[i] && (d < best_d || (d == best_d && line_value < best_line)));
        if (better) {
          choice_err_[i] = err;
          choice_[i] = it->second;
          best_d = d;
          best_line = line_value;
        }
      }
    }

    // Duplicate removal: one left feature per right feature, the one closest to its prediction.
    owner_.assign(n_right, -1);
    for (size_t i = 0; i < n_left; ++i) {
      const int j = choice_[i];
      if (j < 0) continue;
      if (owner_[j] < 0 || choice_err_[i] < choice_err_[owner_[j]]) owner_[j] = static_cast<int>(i);
    }
    for (size_t i = 0; i < n_left; ++i) {
      const int j = choice_[i];
      if (j < 0 || owner_[j] != static_cast<int>(i)) continue;
      Feature& fl = left->features[i];
      fl.right = right.features[j].left;
      fl.has_right = true;
      fl.disparity_px = fl.left.x - fl.right.x;
      fl.origin = FeatureOrigin::kStereoMatched;
    }
    if (from_last_matches_) {
      // The median depth of this frame's matches becomes the scene depth the next frame's
      // distance moved is taken from.
      depths_.clear();
      for (size_t i = 0; i < n_left; ++i) {
        const int j = choice_[i];
        if (j < 0 || owner_[j] != static_cast<int>(i)) continue;
        const double d = left->features[i].disparity_px;
        if (d > 0) depths_.push_back(rect.fx * rect.baseline_m / d);
      }
      if (!depths_.empty()) {
        std::nth_element(depths_.begin(), depths_.begin() + depths_.size() / 2, depths_.end());
        scene_depth_m_ = std::max(min_scene_depth_m_, depths_[depths_.size() / 2]);
      }
    }
  }

 private:
  Eigen::Matrix3d Fundamental(const StereoCalibration& calib) const {
    if (use_raw_) {
      if (!calib.raw) {
        throw Error(ErrorCode::kConfig,
                    "epipolar_predicted: geometry: raw needs the unrectified calibration "
                    "(StereoCalibration::raw), which this sequence does not have; use "
                    "geometry: rectified");
      }
      const RawStereo& raw = *calib.raw;
      return FundamentalMatrix(ToEigen(raw.left.K), ToEigen(raw.right.K), ToEigen(raw.R),
                               Eigen::Vector3d(raw.T[0], raw.T[1], raw.T[2]));
    }
    const PinholeStereo& r = calib.rectified;
    Eigen::Matrix3d k;
    k << r.fx, 0, r.cx, 0, r.fy, r.cy, 0, 0, 1;
    // The right camera sits baseline_m along the left camera's +x: p_right = p_left - (b, 0, 0).
    return FundamentalMatrix(k, k, Eigen::Matrix3d::Identity(),
                             Eigen::Vector3d(-r.baseline_m, 0, 0));
  }

  double max_epipolar_dist_px_;
  double disparity_window_px_;
  double prior_depth_m_;
  double prior_disparity_window_px_;
  double min_disparity_px_;
  double min_scene_depth_m_;
  bool from_last_matches_;
  bool use_raw_;
  double scene_depth_m_;  // Z of the thesis's d = f·B / Z for this frame
  std::vector<double> depths_;
  // Per-frame scratch.
  std::vector<std::pair<float, int>> by_x_;
  std::vector<int> choice_, owner_;
  std::vector<double> choice_err_;
};

const StereobenchParamSpec kParams[] = {
    DoubleParam("max_epipolar_dist_px", 20.0, 0.0, 1000.0, "px",
                "candidates lie within this distance of the epipolar line (thesis: 20)"),
    DoubleParam("disparity_window_px", 10.0, 0.0, 10000.0, "px",
                "|d - predicted| bound when the feature has its own prediction (odometry)"),
    DoubleParam("prior_depth_m", 7.0, 0.01, 1e6, "m",
                "approximate scene depth Z on the first frame, reduced every frame by the "
                "forward distance the odometry moved; features without their own prediction "
                "get d = fx*b/Z (thesis: the robot starts about 7 m from the lab wall, 721.5 cm "
                "in its Table 2)"),
    DoubleParam("min_scene_depth_m", 0.5, 0.01, 1e6, "m",
                "the scene depth never drops below this (a robot that drove past it)"),
    EnumParam("scene_depth", "start", "start,last_matches",
              "what the distance moved is taken from: the first frame's prior_depth_m (start, "
              "the thesis) or the median depth of the previous frame's matches (last_matches)"),
    DoubleParam("prior_disparity_window_px", 64.0, 0.0, 10000.0, "px",
                "|d - fx*b/Z| bound for features predicted from the scene depth"),
    DoubleParam("min_disparity_px", 1.0, -10000.0, 10000.0, "px",
                "smallest disparity x_left - x_right kept (> 0 to triangulate)"),
    EnumParam("geometry", "rectified", "rectified,raw",
              "F from the rectified model, or from the raw K, R, T (for unrectified images)"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::EpipolarPredictedMatcher, "epipolar_predicted", "1.0.0",
                            "epipolar-line candidates, closest to the predicted disparity, "
                            "duplicates removed (thesis)",
                            stereobench::kParams,
                            SB_FLAG_NEEDS_RIGHT_IMAGE | SB_FLAG_NEEDS_RIGHT_FEATURES |
                                SB_FLAG_NEEDS_PRIOR_DEPTH | SB_FLAG_NEEDS_ODOMETRY)
