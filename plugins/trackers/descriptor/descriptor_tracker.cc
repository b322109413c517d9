// Tracker plugin `descriptor`: frame-to-frame descriptor matching of the previous frame's
// features against the current detections (TrackInput::detections).
//
// Search regions: when the odometry prior and the feature's previous 3D point are known, the
// point is moved into the current camera (p_cur = cam_prev_from_cam_cur^-1 · p_prev) and projected;
// the match must lie within search_radius_px of that prediction. Without a point but with a
// prior, the previous pixel's ray is rotated (a point at infinity) and the wider
// no_prior_radius_px is used; without a prior, the wider radius around the previous pixel.
// Current detections are binned in a coarse grid, so each previous feature is compared only with
// the detections near its prediction. Matches pass a ratio test and a mutual check.
//
// The output features are the matched detections carrying the previous id; their descriptors
// are copied into the output FeatureSet (rows aligned with descriptor_row), so the next frame can
// be tracked again.
#include "plugins/common/descriptor_distance.h"
#include "stereobench/plugin.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace stereobench {
namespace {

constexpr float kCellPx = 32.0f;  // grid cell of the detection bins

class DescriptorTracker : public Tracker {
 public:
  DescriptorTracker(const ParamValues& p, const HostServices& /*host*/)
      : search_radius_px_(p.GetDouble("search_radius_px")),
        no_prior_radius_px_(p.GetDouble("no_prior_radius_px")),
        ratio_(p.GetDouble("ratio")),
        mutual_check_(p.GetBool("mutual_check")),
        max_hamming_fraction_(p.GetDouble("max_hamming_fraction")),
        max_l2_distance_(p.GetDouble("max_l2_distance")),
        min_depth_m_(p.GetDouble("min_depth_m")) {}

  void Track(const TrackInput& input, FeatureSet* tracked) override {
    if (input.prev == nullptr || input.detections == nullptr) {
      throw Error(ErrorCode::kInput,
                  "descriptor tracker: TrackInput::prev and TrackInput::detections must be set");
    }
    const FeatureSet& prev = *input.prev;
    const FeatureSet& det = *input.detections;
    if (prev.features.empty() || det.features.empty()) return;
    const DescriptorDistance distance(prev.descriptors, det.descriptors, "descriptor tracker");
    const float gate = distance.Gate(max_hamming_fraction_, max_l2_distance_);
    BinDetections(det);

    const bool has_prior = input.cam_prev_from_cam_cur_prior.has_value();
    const bool has_camera = input.calibration != nullptr && input.calibration->rectified.fx > 0;
    Eigen::Isometry3d cam_cur_from_cam_prev = Eigen::Isometry3d::Identity();
    if (has_prior) cam_cur_from_cam_prev = input.cam_prev_from_cam_cur_prior->inverse();

    constexpr float kInf = std::numeric_limits<float>::infinity();
    const size_t n_prev = prev.features.size();
    best_det_.assign(n_prev, -1);
    best_det_dist_.assign(n_prev, kInf);
    predicted_disparity_.assign(n_prev, 0.0f);
    best_prev_.assign(det.features.size(), -1);
    best_prev_dist_.assign(det.features.size(), kInf);

    for (size_t i = 0; i < n_prev; ++i) {
      const Feature& f = prev.features[i];
      if (f.descriptor_row < 0) continue;
      cv::Point2f center = f.left;
      double radius = no_prior_radius_px_;
      if (has_prior && has_camera) {
        const PinholeStereo& k = input.calibration->rectified;
        if (f.has_point) {
          const Eigen::Vector3d p = cam_cur_from_cam_prev * f.cam_point;
          if (p.z() > min_depth_m_) {
            center = cv::Point2f(static_cast<float>(k.fx * p.x() / p.z() + k.cx),
                                 static_cast<float>(k.fy * p.y() / p.z() + k.cy));
            radius = search_radius_px_;
            predicted_disparity_[i] = static_cast<float>(k.fx * k.baseline_m / p.z());
          }
        } else {
          const Eigen::Vector3d ray =
              cam_cur_from_cam_prev.linear() *
              Eigen::Vector3d((f.left.x - k.cx) / k.fx, (f.left.y - k.cy) / k.fy, 1.0);
          if (ray.z() > 0) {
            center = cv::Point2f(static_cast<float>(k.fx * ray.x() / ray.z() + k.cx),
                                 static_cast<float>(k.fy * ray.y() / ray.z() + k.cy));
          }
        }
      }
      float best = kInf, second = kInf;
      int best_j = -1;
      const float r2 = static_cast<float>(radius * radius);
      ForEachDetectionNear(center, static_cast<float>(radius), [&](int j) {
        const Feature& d = det.features[j];
        const float dx = d.left.x - center.x, dy = d.left.y - center.y;
        if (dx * dx + dy * dy > r2) return;
        const float dist = distance(f.descriptor_row, d.descriptor_row);
        if (dist < best) {
          second = best;
          best = dist;
          best_j = j;
        } else if (dist < second) {
          second = dist;
        }
        if (dist < best_prev_dist_[j]) {
          best_prev_dist_[j] = dist;
          best_prev_[j] = static_cast<int>(i);
        }
      });
      if (best_j < 0) continue;
      if (ratio_ < 1.0 && second < kInf && best >= ratio_ * second) continue;
      if (best > gate) continue;
      best_det_[i] = best_j;
      best_det_dist_[i] = best;
    }

    if (!mutual_check_) {
      // Still one previous feature per detection: the closest descriptor keeps it.
      best_prev_.assign(det.features.size(), -1);
      best_prev_dist_.assign(det.features.size(), kInf);
      for (size_t i = 0; i < n_prev; ++i) {
        const int j = best_det_[i];
        if (j >= 0 && best_det_dist_[i] < best_prev_dist_[j]) {
          best_prev_dist_[j] = best_det_dist_[i];
          best_prev_[j] = static_cast<int>(i);
        }
      }
    }

    // Output: the matched detections with the previous identity, descriptors copied.
    int n_out = 0;
    for (size_t i = 0; i < n_prev; ++i) {
      const int j = best_det_[i];
      if (j >= 0 && best_prev_[j] == static_cast<int>(i)) ++n_out;
    }
    if (n_out == 0) return;
    int row = tracked->descriptors.empty() ? 0 : tracked->descriptors.rows;
    if (row > 0 && (tracked->descriptors.type() != det.descriptors.type() ||
                    tracked->descriptors.cols != det.descriptors.cols)) {
      throw Error(ErrorCode::kInput,
                  "descriptor tracker: the output FeatureSet holds descriptors of another kind");
    }
    cv::Mat rows(n_out, det.descriptors.cols, det.descriptors.type());
    tracked->features.reserve(tracked->features.size() + n_out);
    int k = 0;
    for (size_t i = 0; i < n_prev; ++i) {
      const int j = best_det_[i];
      if (j < 0 || best_prev_[j] != static_cast<int>(i)) continue;
      const Feature& p = prev.features[i];
      Feature f = det.features[j];
      f.id = p.id;
      f.tracked = true;
      f.track_length = p.track_length + 1;
      f.origin = FeatureOrigin::kTracked;
      f.has_right = false;
      f.right = cv::Point2f();
      f.disparity_px = 0;
      f.has_point = false;
      f.cam_point.setZero();
      f.matched_by = -1;
      f.predicted_disparity_px = predicted_disparity_[i];
      det.descriptors.row(f.descriptor_row).copyTo(rows.row(k));
      f.descriptor_row = row + k;
      tracked->features.push_back(f);
      ++k;
    }
    if (row == 0) {
      tracked->descriptors = rows;
    } else {
      tracked->descriptors.push_back(rows);
    }
  }

 private:
  // Sorts the detections (with descriptors) into kCellPx cells over their bounding box.
  void BinDetections(const FeatureSet& det) {
    float min_x = std::numeric_limits<float>::max(), min_y = min_x;
    float max_x = std::numeric_limits<float>::lowest(), max_y = max_x;
    for (const Feature& d : det.features) {
      min_x = std::min(min_x, d.left.x);
      min_y = std::min(min_y, d.left.y);
      max_x = std::max(max_x, d.left.x);
      max_y = std::max(max_y, d.left.y);
    }
    origin_ = cv::Point2f(min_x, min_y);
    cols_ = static_cast<int>((max_x - min_x) / kCellPx) + 1;
    rows_ = static_cast<int>((max_y - min_y) / kCellPx) + 1;
    cell_start_.assign(static_cast<size_t>(cols_) * rows_ + 1, 0);
    for (const Feature& d : det.features) {
      if (d.descriptor_row >= 0) ++cell_start_[CellOf(d.left) + 1];
    }
    for (size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
    cell_items_.resize(cell_start_.back());
    fill_ = cell_start_;
    for (size_t j = 0; j < det.features.size(); ++j) {
      if (det.features[j].descriptor_row >= 0) {
        cell_items_[fill_[CellOf(det.features[j].left)]++] = static_cast<int>(j);
      }
    }
  }

  int CellOf(const cv::Point2f& p) const {
    const int cx = std::clamp(static_cast<int>((p.x - origin_.x) / kCellPx), 0, cols_ - 1);
    const int cy = std::clamp(static_cast<int>((p.y - origin_.y) / kCellPx), 0, rows_ - 1);
    return cy * cols_ + cx;
  }

  template <class Fn>
  void ForEachDetectionNear(const cv::Point2f& c, float radius, Fn&& fn) const {
    const int x0 = static_cast<int>(std::floor((c.x - radius - origin_.x) / kCellPx));
    const int x1 = static_cast<int>(std::floor((c.x + radius - origin_.x) / kCellPx));
    const int y0 = static_cast<int>(std::floor((c.y - radius - origin_.y) / kCellPx));
    const int y1 = static_cast<int>(std::floor((c.y + radius - origin_.y) / kCellPx));
    for (int cy = std::max(y0, 0); cy <= std::min(y1, rows_ - 1); ++cy) {
      for (int cx = std::max(x0, 0); cx <= std::min(x1, cols_ - 1); ++cx) {
        const int cell = cy * cols_ + cx;
        for (int k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) fn(cell_items_[k]);
      }
    }
  }

  double search_radius_px_;
  double no_prior_radius_px_;
  double ratio_;
  bool mutual_check_;
  double max_hamming_fraction_;
  double max_l2_distance_;
  double min_depth_m_;
  // Per-frame scratch.
  cv::Point2f origin_;
  int cols_ = 1, rows_ = 1;
  std::vector<int> cell_start_, cell_items_, fill_;
  std::vector<int> best_det_, best_prev_;
  std::vector<float> best_det_dist_, best_prev_dist_, predicted_disparity_;
};

const StereobenchParamSpec kParams[] = {
    DoubleParam("search_radius_px", 20.0, 1.0, 10000.0, "px",
                "search radius around a point predicted from the odometry prior"),
    DoubleParam("no_prior_radius_px", 100.0, 1.0, 10000.0, "px",
                "search radius without a prior or without the feature's 3D point"),
    DoubleParam("ratio", 0.8, 0.01, 1.0, "",
                "Lowe ratio: best distance must be < ratio * second best (1 = off)"),
    BoolParam("mutual_check", true, "keep a match only when each is the other's best"),
    DoubleParam("max_hamming_fraction", 0.25, 0.0, 1.0, "",
                "binary descriptors: largest Hamming distance as a fraction of the bits (0.25 = "
                "64 of ORB's 256), 0 = none"),
    DoubleParam("max_l2_distance", 0.0, 0.0, 1e9, "",
                "float descriptors (SIFT, KAZE): largest L2 distance, 0 = none"),
    DoubleParam("min_depth_m", 0.05, 0.0, 1e6, "m",
                "a predicted point nearer than this (or behind) uses the wide radius"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::DescriptorTracker, "descriptor", "1.0.0",
                            "frame-to-frame descriptor matching with an odometry-predicted window",
                            stereobench::kParams, SB_FLAG_NEEDS_DESCRIPTORS)
