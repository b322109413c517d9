// Replenishment: new detections fill the places of the features the tracker lost, up to the
// detector's target count, spaced by the detector's MinDistancePx().
#include "pipeline_stages.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>
#include <vector>

namespace stereobench {
namespace internal {

// A grid of cell size min_distance_px keeps the cost linear in the number of features.
int Replenish(const FeatureSet& detections, int target, float min_distance_px, int64_t* next_id,
              FeatureSet* features) {
  if (static_cast<int>(features->size()) >= target) return 0;
  const float cell = std::max(min_distance_px, 1.0f);
  const float min_d2 = min_distance_px * min_distance_px;
  std::unordered_map<int64_t, std::vector<cv::Point2f>> grid;
  auto key = [cell](const cv::Point2f& p) {
    const int64_t cx = static_cast<int64_t>(std::floor(p.x / cell));
    const int64_t cy = static_cast<int64_t>(std::floor(p.y / cell));
    // Shifted as unsigned: a negative cell index shifted left is undefined in C++17.
    return static_cast<int64_t>((static_cast<uint64_t>(cx) << 32) ^
                                (static_cast<uint64_t>(cy) & 0xffffffffu));
  };
  auto near = [&](const cv::Point2f& p) {
    const int64_t cx = static_cast<int64_t>(std::floor(p.x / cell));
    const int64_t cy = static_cast<int64_t>(std::floor(p.y / cell));
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        auto it = grid.find(static_cast<int64_t>((static_cast<uint64_t>(cx + dx) << 32) ^
                                                 (static_cast<uint64_t>(cy + dy) & 0xffffffffu)));
        if (it == grid.end()) continue;
        for (const cv::Point2f& q : it->second) {
          const cv::Point2f d = p - q;
          if (d.x * d.x + d.y * d.y < min_d2) return true;
        }
      }
    }
    return false;
  };
  // Without a spacing there is nothing to look up: no grid (1,500 hashed cells a frame).
  if (min_distance_px > 0) {
    for (const Feature& f : features->features) grid[key(f.left)].push_back(f.left);
  }

  const bool with_descriptors = !detections.descriptors.empty();
  std::vector<int> chosen;
  for (size_t i = 0; i < detections.size(); ++i) {
    if (static_cast<int>(features->size() + chosen.size()) >= target) break;
    const Feature& d = detections.features[i];
    if (min_distance_px > 0) {
      if (near(d.left)) continue;
      grid[key(d.left)].push_back(d.left);
    }
    chosen.push_back(static_cast<int>(i));
  }
  if (chosen.empty()) return 0;
  cv::Mat new_rows;
  if (with_descriptors) {
    new_rows.create(static_cast<int>(chosen.size()), detections.descriptors.cols,
                    detections.descriptors.type());
  }
  const size_t row_bytes =
      with_descriptors ? detections.descriptors.cols * detections.descriptors.elemSize() : 0;
  features->features.reserve(features->size() + chosen.size());
  int base_row = features->descriptors.rows;
  for (size_t k = 0; k < chosen.size(); ++k) {
    Feature f = detections.features[chosen[k]];
    f.id = (*next_id)++;
    f.tracked = false;
    f.track_length = 0;
    f.has_right = false;
    f.has_point = false;
    f.matched_by = -1;
    f.origin = FeatureOrigin::kDetected;
    if (with_descriptors && f.descriptor_row >= 0) {
      std::memcpy(new_rows.ptr(static_cast<int>(k)), detections.descriptors.ptr(f.descriptor_row),
                  row_bytes);
      f.descriptor_row = base_row + static_cast<int>(k);
    } else {
      f.descriptor_row = -1;
    }
    features->features.push_back(f);
  }
  if (with_descriptors) {
    if (features->descriptors.empty()) {
      features->descriptors = new_rows;
    } else if (features->descriptors.type() == new_rows.type() &&
               features->descriptors.cols == new_rows.cols) {
      cv::vconcat(features->descriptors, new_rows, features->descriptors);
    }
  }
  return static_cast<int>(chosen.size());
}

}  // namespace internal
}  // namespace stereobench
