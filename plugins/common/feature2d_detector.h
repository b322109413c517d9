// Shared by the OpenCV-based detector plugins (orb, fast, akaze, sift, brisk): runs one
// cv::Feature2D, keeps the strongest keypoints (optionally spread over a grid of cells so that
// one textured corner of the image cannot take every feature), computes descriptors for the kept
// ones only and appends them to a FeatureSet.
//
// Header-only and compiled into each plugin separately: plugins never link one another.
#ifndef STEREOBENCH_PLUGINS_DETECTORS_FEATURE2D_DETECTOR_H_
#define STEREOBENCH_PLUGINS_DETECTORS_FEATURE2D_DETECTOR_H_

#include "stereobench/error.h"
#include "stereobench/params.h"
#include "stereobench/types.h"

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace stereobench {
namespace detectors {

// The parameters every OpenCV detector plugin declares, in its own kParams array.
#define SB_DETECTOR_COMMON_PARAMS(default_n_features)                                             \
  ::stereobench::IntParam("n_features", default_n_features, 1, 100000, "",                        \
                          "features kept per frame (the detector's TargetCount)"),                \
      ::stereobench::IntParam("grid_cols", 1, 1, 64, "",                                          \
                              "bucketing grid columns; 1x1 keeps the globally strongest"),        \
      ::stereobench::IntParam("grid_rows", 1, 1, 64, "",                                          \
                              "bucketing grid rows; each cell gets an equal share first"),        \
      ::stereobench::DoubleParam("candidate_factor", 10.0, 1.0, 100.0, "",                        \
                                 "candidates detected per kept feature when bucketing (> 1 lets " \
                                 "sparse cells be filled)")

struct BucketingOptions {
  int grid_cols = 1;               // cells across the image, >= 1
  int grid_rows = 1;               // cells down the image, >= 1
  double candidate_factor = 10.0;  // candidates per kept feature (orb, sift) when bucketing

  bool enabled() const { return grid_cols * grid_rows > 1; }
  static BucketingOptions FromParams(const ParamValues& p) {
    BucketingOptions o;
    o.grid_cols = static_cast<int>(p.GetInt("grid_cols"));
    o.grid_rows = static_cast<int>(p.GetInt("grid_rows"));
    o.candidate_factor = p.GetDouble("candidate_factor");
    return o;
  }
};

// How many candidates to ask a detector with an internal feature cap (ORB, SIFT) for.
inline int CandidateCount(int n_features, const BucketingOptions& bucketing) {
  if (!bucketing.enabled()) return n_features;
  return static_cast<int>(std::ceil(n_features * bucketing.candidate_factor));
}

// Keeps at most `max_features` of `keypoints` (any order), strongest first. With a grid, each
// cell first gets up to ceil(max / cells) of its strongest keypoints, then the remaining slots go
// to the strongest keypoints left anywhere, so sparse cells do not waste slots.
inline void SelectKeypoints(const cv::Size& image_size, const BucketingOptions& bucketing,
                            int max_features, std::vector<cv::KeyPoint>* keypoints) {
  std::vector<cv::KeyPoint>& kps = *keypoints;
  std::stable_sort(kps.begin(), kps.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
    return a.response > b.response;
  });
  if (static_cast<int>(kps.size()) <= max_features) return;
  if (!bucketing.enabled()) {
    kps.resize(max_features);
    return;
  }
  const int cells = bucketing.grid_cols * bucketing.grid_rows;
  const int quota = (max_features + cells - 1) / cells;
  const double cell_w = static_cast<double>(image_size.width) / bucketing.grid_cols;
  const double cell_h = static_cast<double>(image_size.height) / bucketing.grid_rows;
  std::vector<int> taken_in_cell(cells, 0);
  std::vector<char> taken(kps.size(), 0);
  int n_taken = 0;
  for (size_t i = 0; i < kps.size() && n_taken < max_features; ++i) {
    const int cx = std::clamp(static_cast<int>(kps[i].pt.x / cell_w), 0, bucketing.grid_cols - 1);
    const int cy = std::clamp(static_cast<int>(kps[i].pt.y / cell_h), 0, bucketing.grid_rows - 1);
    int& count = taken_in_cell[cy * bucketing.grid_cols + cx];
    if (count < quota) {
      ++count;
      taken[i] = 1;
      ++n_taken;
    }
  }
  for (size_t i = 0; i < kps.size() && n_taken < max_features; ++i) {
    if (!taken[i]) {
      taken[i] = 1;
      ++n_taken;
    }
  }
  // kps is sorted by response, so keeping the taken ones in order keeps "strongest first".
  size_t w = 0;
  for (size_t i = 0; i < kps.size(); ++i) {
    if (taken[i]) kps[w++] = kps[i];
  }
  kps.resize(w);
}

// Drops keypoints whose (rounded) position is zero in `mask`. OpenCV's detectors honour the mask
// already, but some only approximately (at pyramid levels, or through the descriptor's patch), and
// the interface promises features only where the mask is non-zero.
inline bool OutsideMask(const cv::Mat& mask, const cv::KeyPoint& k) {
  const int x = static_cast<int>(std::lround(k.pt.x));
  const int y = static_cast<int>(std::lround(k.pt.y));
  if (x < 0 || y < 0 || x >= mask.cols || y >= mask.rows) return true;
  return mask.at<uchar>(y, x) == 0;
}
inline void ApplyMask(const cv::Mat& mask, std::vector<cv::KeyPoint>* keypoints) {
  if (mask.empty()) return;
  keypoints->erase(std::remove_if(keypoints->begin(), keypoints->end(),
                                  [&mask](const cv::KeyPoint& k) { return OutsideMask(mask, k); }),
                   keypoints->end());
}

inline void CheckDetectInput(const char* plugin, const cv::Mat& image, const cv::Mat& mask) {
  if (image.empty() || image.type() != CV_8UC1) {
    throw Error(ErrorCode::kInput, std::string(plugin) +
                                       ": Detect expects a non-empty 8-bit gray image (CV_8UC1), "
                                       "got type " +
                                       std::to_string(image.type()) + " of size " +
                                       std::to_string(image.cols) + "x" +
                                       std::to_string(image.rows));
  }
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != image.size())) {
    throw Error(ErrorCode::kInput,
                std::string(plugin) + ": the mask must be empty or CV_8UC1 of the image's size " +
                    std::to_string(image.cols) + "x" + std::to_string(image.rows) + ", got " +
                    std::to_string(mask.cols) + "x" + std::to_string(mask.rows));
  }
}

// Appends `keypoints` (and, when non-empty, their `descriptors`, one row each) to `out`.
inline void AppendFeatures(const char* plugin, const std::vector<cv::KeyPoint>& keypoints,
                           const cv::Mat& descriptors, FeatureSet* out) {
  int first_row = -1;
  if (!descriptors.empty()) {
    SB_CHECK(descriptors.rows == static_cast<int>(keypoints.size()));
    if (out->descriptors.empty()) {
      out->descriptors = descriptors;
      first_row = 0;
    } else {
      if (out->descriptors.type() != descriptors.type() ||
          out->descriptors.cols != descriptors.cols) {
        throw Error(ErrorCode::kInput,
                    std::string(plugin) +
                        ": the output FeatureSet already holds descriptors of another type or "
                        "width; use one descriptor kind per FeatureSet");
      }
      first_row = out->descriptors.rows;
      out->descriptors.push_back(descriptors);
    }
  }
  out->features.reserve(out->features.size() + keypoints.size());
  for (size_t i = 0; i < keypoints.size(); ++i) {
    Feature f;
    f.left = keypoints[i].pt;
    f.response = keypoints[i].response;
    f.origin = FeatureOrigin::kDetected;
    f.descriptor_row = first_row >= 0 ? first_row + static_cast<int>(i) : -1;
    out->features.push_back(f);
  }
}

// Sorts keypoints by decreasing response, permuting the descriptor rows alongside.
inline void SortByResponse(std::vector<cv::KeyPoint>* keypoints, cv::Mat* descriptors) {
  const std::vector<cv::KeyPoint>& kps = *keypoints;
  std::vector<int> order(kps.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&kps](int a, int b) { return kps[a].response > kps[b].response; });
  bool identity = true;
  for (size_t i = 0; i < order.size() && identity; ++i) identity = order[i] == static_cast<int>(i);
  if (identity) return;
  std::vector<cv::KeyPoint> sorted_kps(kps.size());
  cv::Mat sorted_desc(descriptors->rows, descriptors->cols, descriptors->type());
  const size_t row_bytes = descriptors->cols * descriptors->elemSize();
  for (size_t i = 0; i < order.size(); ++i) {
    sorted_kps[i] = kps[order[i]];
    if (!descriptors->empty()) {
      std::memcpy(sorted_desc.ptr(static_cast<int>(i)), descriptors->ptr(order[i]), row_bytes);
    }
  }
  *keypoints = std::move(sorted_kps);
  if (!descriptors->empty()) *descriptors = sorted_desc;
}

// The whole Detect() of a plugin: detect candidates, mask, select, describe, append.
// `extractor` may be null (keypoints only). `detector_cap`: how many keypoints `detector` keeps
// itself (ORB's and SIFT's nfeatures), 0 when it keeps all it finds.
//
// When the extractor is the detector, there is no grid and the detector keeps no more than are
// wanted, one detectAndCompute call does both: ORB then builds its image pyramid once instead of
// twice (KITTI 1226x370, 1500 features, 8 levels: 7.9 against 9.4 ms), SIFT its scale space (93
// against 124 ms); the keypoints and descriptors are the same as detect() then compute() give.
// Otherwise only the kept keypoints are described (AKAZE and BRISK find every keypoint above
// their threshold, many more than are kept).
inline void DetectWith(const char* plugin, cv::Feature2D& detector, cv::Feature2D* extractor,
                       const BucketingOptions& bucketing, const cv::Mat& image, const cv::Mat& mask,
                       int max_features, FeatureSet* out, int detector_cap = 0) {
  CheckDetectInput(plugin, image, mask);
  if (max_features <= 0) return;
  std::vector<cv::KeyPoint> keypoints;
  if (extractor == &detector && !bucketing.enabled() && detector_cap > 0 &&
      detector_cap <= max_features) {
    cv::Mat descriptors;
    detector.detectAndCompute(image, mask, keypoints, descriptors);
    if (!mask.empty()) {
      // As ApplyMask, keeping the descriptor rows alongside.
      std::vector<cv::KeyPoint> inside;
      cv::Mat inside_desc;
      for (size_t i = 0; i < keypoints.size(); ++i) {
        if (OutsideMask(mask, keypoints[i])) continue;
        inside.push_back(keypoints[i]);
        if (!descriptors.empty()) inside_desc.push_back(descriptors.row(static_cast<int>(i)));
      }
      keypoints = std::move(inside);
      descriptors = inside_desc;
    }
    // As SelectKeypoints without a grid: strongest first (stable), at most max_features.
    SortByResponse(&keypoints, &descriptors);
    if (static_cast<int>(keypoints.size()) > max_features) {
      keypoints.resize(max_features);
      if (!descriptors.empty()) descriptors = descriptors.rowRange(0, max_features);
    }
    AppendFeatures(plugin, keypoints, descriptors, out);
    return;
  }
  detector.detect(image, keypoints, mask);
  ApplyMask(mask, &keypoints);
  SelectKeypoints(image.size(), bucketing, max_features, &keypoints);
  cv::Mat descriptors;
  if (extractor != nullptr && !keypoints.empty()) {
    // compute() drops keypoints it cannot describe (too close to the border), and ORB's groups
    // the rest by pyramid level, so restore "strongest first" afterwards.
    extractor->compute(image, keypoints, descriptors);
    SortByResponse(&keypoints, &descriptors);
  }
  AppendFeatures(plugin, keypoints, descriptors, out);
}

}  // namespace detectors
}  // namespace stereobench

#endif  // STEREOBENCH_PLUGINS_DETECTORS_FEATURE2D_DETECTOR_H_
