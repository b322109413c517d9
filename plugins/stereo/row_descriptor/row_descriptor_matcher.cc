// Stereo plugin `row_descriptor`: the feature-matching stereo of Kim & Kim ("Generation of
// Feature Map for Improving Localization of Mobile Robot based on Stereo Camera"): features are
// detected in both rectified images and matched by descriptor; a pair is kept when the two
// features "are located on the same y-coordinate", and its disparity is d = x_left - x_right
// (depth b·f/d, triangulated by the host).
//
// Two searches:
// - `global` (the paper, the default): "the feature points, which are extracted by feature
//   extraction and matched by feature matching method, are a pair and located on the same
//   y-coordinate": each left feature is matched by descriptor against every right feature (ratio
//   test and cross-check over all of them), and a match is then kept only when its two points lie
//   on the same row (within max_row_diff_px) with a disparity in [min_disparity_px,
//   max_disparity_px]. A feature whose best descriptor match is elsewhere in the image, or whose
//   match is ambiguous with a feature elsewhere, is left unmatched: the loss that the paper's
//   block-matching recovery makes up for.
// - `row`: the row constraint guides the search instead of filtering its result: each left
//   feature is compared only with the right features of its row band [y - max_row_diff_px,
//   y + max_row_diff_px] whose disparity is in range (right features sorted by row once per
//   frame), and the ratio test and cross-check run among those candidates. More pairs survive
//   (a repeated pattern elsewhere in the image does not make a match ambiguous) at less cost.
#include "plugins/common/aligned_vector.h"
#include "plugins/common/descriptor_distance.h"
#include "plugins/common/subpixel_disparity.h"
#include "plugins/stereo/row_descriptor/scan_row.h"
#include "stereobench/plugin.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

namespace stereobench {
namespace {

struct RowDescriptorOptions {
  bool global = true;                   // search: global (paper) or row (band-restricted)
  double max_row_diff_px = 1.0;         // |y_left - y_right| bound, px, >= 0
  double min_disparity_px = 1.0;        // smallest accepted x_left - x_right, px
  double max_disparity_px = 128.0;      // largest accepted x_left - x_right, px
  bool subpixel = true;                 // refine disparities by SAD along the row
  int subpixel_radius_px = 5;           // refinement search, +- px around the keypoints' disparity
  double max_subpixel_change_px = 3.0;  // largest refinement accepted, px
  bool keep_unrefined = false;          // keep a pair whose refinement failed (quantised)
  double ratio = 0.8;                   // best / second-best distance must be below it, (0, 1]
  bool cross_check = true;              // the right feature's best left match must be this one
  double max_hamming_fraction = 0.25;   // binary: gate as a fraction of the bits, 0 = none
  double max_l2_distance = 0;           // float: L2 gate, 0 = none
};

class RowDescriptorMatcher : public StereoMatcher {
 public:
  // What the schema cannot say; `stereobench validate` reports it at the key (plugin.h).
  static std::vector<ParamProblem> Validate(const ParamValues& p) {
    const double min_disparity_px = p.GetDouble("min_disparity_px");
    const double max_disparity_px = p.GetDouble("max_disparity_px");
    if (min_disparity_px <= max_disparity_px) return {};
    return {{"min_disparity_px", "expected at most max_disparity_px = " +
                                     FormatParamValue(ParamValue(max_disparity_px)) + ", got " +
                                     FormatParamValue(ParamValue(min_disparity_px))}};
  }

  RowDescriptorMatcher(const ParamValues& p, const HostServices& /*host*/) {
    o_.global = p.GetString("search") == "global";
    o_.max_row_diff_px = p.GetDouble("max_row_diff_px");
    o_.min_disparity_px = p.GetDouble("min_disparity_px");
    o_.max_disparity_px = p.GetDouble("max_disparity_px");
    o_.subpixel = p.GetBool("subpixel");
    o_.subpixel_radius_px = static_cast<int>(p.GetInt("subpixel_radius_px"));
    o_.max_subpixel_change_px = p.GetDouble("max_subpixel_change_px");
    o_.keep_unrefined = p.GetBool("keep_unrefined");
    o_.ratio = p.GetDouble("ratio");
    o_.cross_check = p.GetBool("cross_check");
    o_.max_hamming_fraction = p.GetDouble("max_hamming_fraction");
    o_.max_l2_distance = p.GetDouble("max_l2_distance");
    ThrowIfInvalid("row_descriptor", Validate(p));
  }

  void Match(const StereoInput& input, FeatureSet* left) override {
    if (input.right_features == nullptr) {
      throw Error(ErrorCode::kInput,
                  "row_descriptor: StereoInput::right_features is null; the host must run the "
                  "detector on the right image (the plugin declares SB_FLAG_NEEDS_RIGHT_FEATURES)");
    }
    const FeatureSet& right = *input.right_features;
    if (left->features.empty() || right.features.empty()) return;
    const DescriptorDistance distance(left->descriptors, right.descriptors, "row_descriptor");
    const float gate = distance.Gate(o_.max_hamming_fraction, o_.max_l2_distance);

    constexpr float kInf = std::numeric_limits<float>::infinity();
    const size_t n_left = left->features.size();
    best_right_.assign(n_left, -1);
    best_right_dist_.assign(n_left, kInf);
    // For the cross-check and duplicate removal: the best left feature of each right feature over
    // every pair compared (all pairs in the global search; in the row search the candidate
    // relation is symmetric, so this is the right feature's best match among the left features
    // whose band contains it).
    best_left_.assign(right.features.size(), -1);
    best_left_dist_.assign(right.features.size(), kInf);

    if (o_.global) {
      MatchGlobally(*left, right, distance, gate);
    } else {
      MatchInRowBands(*left, right, distance, gate);
    }

    if (!o_.cross_check) {
      // Still one left feature per right feature: the closest descriptor keeps it.
      best_left_.assign(right.features.size(), -1);
      best_left_dist_.assign(right.features.size(), kInf);
      for (size_t i = 0; i < n_left; ++i) {
        const int j = best_right_[i];
        if (j >= 0 && best_right_dist_[i] < best_left_dist_[j]) {
          best_left_dist_[j] = best_right_dist_[i];
          best_left_[j] = static_cast<int>(i);
        }
      }
    }
    for (size_t i = 0; i < n_left; ++i) {
      const int j = best_right_[i];
      if (j < 0 || best_left_[j] != static_cast<int>(i)) continue;
      Feature& f = left->features[i];
      const FeatureOrigin origin_before = f.origin;
      f.right = right.features[j].left;
      f.has_right = true;
      f.disparity_px = f.left.x - f.right.x;
      f.origin = FeatureOrigin::kStereoMatched;
      // Keypoint positions are quantised to their pyramid level's grid; refine pairs on the same
      // row (within a pixel) to sub-pixel disparity, keeping right.x = left.x - disparity.
      // (A pair off the row, possible with max_row_diff_px > 1, has no row to refine along and
      // keeps the keypoints' disparity.)
      if (!o_.subpixel || input.frame == nullptr || std::abs(f.right.y - f.left.y) > 1.0f) {
        continue;
      }
      const bool refined = RefineDisparitySubpixel(
          input.frame->left, input.frame->right, f.left, &f.disparity_px,
          /*half_window_px=*/4, o_.subpixel_radius_px, o_.max_subpixel_change_px);
      if (refined) {
        f.right.x = f.left.x - f.disparity_px;
        f.disparity_px = f.left.x - f.right.x;  // exactly, after float rounding
      } else if (!o_.keep_unrefined) {
        // A pair left at the keypoints' quantised disparity keeps a far point at one depth while
        // the camera approaches it: such points look as if they travelled with the camera and
        // drag a registration against the map toward "no motion" (ICP alone ended at 3.15 m of
        // the 4 m synthetic straight run, seed 1, with them; 3.9 m without). Left unmatched, the
        // feature goes to the next stereo stage (the paper's block matching) or is dropped.
        f.has_right = false;
        f.disparity_px = 0;
        f.origin = origin_before;
      }
    }
  }

 private:
  // search: row. Fills best_right_/best_right_dist_ (after the ratio test and the gate) and
  // best_left_/best_left_dist_ over the candidates of each band.
  void MatchInRowBands(const FeatureSet& left_set, const FeatureSet& right,
                       const DescriptorDistance& distance, float gate) {
    // Right features with a descriptor, sorted by row.
    by_row_.clear();
    for (size_t j = 0; j < right.features.size(); ++j) {
      if (right.features[j].descriptor_row >= 0) {
        by_row_.emplace_back(right.features[j].left.y, static_cast<int>(j));
      }
    }
    std::sort(by_row_.begin(), by_row_.end());
    constexpr float kInf = std::numeric_limits<float>::infinity();
    const size_t n_left = left_set.features.size();
    const float dy = static_cast<float>(o_.max_row_diff_px);
    for (size_t i = 0; i < n_left; ++i) {
      const Feature& f = left_set.features[i];
      if (f.has_right || f.descriptor_row < 0) continue;
      float best = kInf, second = kInf;
      int best_j = -1;
      auto it = std::lower_bound(by_row_.begin(), by_row_.end(),
                                 std::make_pair(f.left.y - dy, std::numeric_limits<int>::min()));
      for (; it != by_row_.end() && it->first <= f.left.y + dy; ++it) {
        const Feature& r = right.features[it->second];
        const double d = f.left.x - r.left.x;
        if (d < o_.min_disparity_px || d > o_.max_disparity_px) continue;
        const float dist = distance(f.descriptor_row, r.descriptor_row);
        if (dist < best) {
          second = best;
          best = dist;
          best_j = it->second;
        } else if (dist < second) {
          second = dist;
        }
        if (dist < best_left_dist_[it->second]) {
          best_left_dist_[it->second] = dist;
          best_left_[it->second] = static_cast<int>(i);
        }
      }
      if (best_j < 0) continue;
      if (o_.ratio < 1.0 && second < kInf && best >= o_.ratio * second)
        continue;  // ambiguous along the row
      if (best > gate) continue;
      best_right_[i] = best_j;
      best_right_dist_[i] = best;
    }
  }

  // search: global. The distances of every eligible left feature to every right feature; the
  // ratio test and the cross-check over all of them; then the row and disparity filter on the
  // surviving matches.
  void MatchGlobally(const FeatureSet& left_set, const FeatureSet& right,
                     const DescriptorDistance& distance, float gate) {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    const size_t n_left = left_set.features.size();
    left_rows_.clear();
    right_rows_.clear();
    for (size_t i = 0; i < n_left; ++i) {
      const Feature& f = left_set.features[i];
      if (!f.has_right && f.descriptor_row >= 0) left_rows_.push_back(static_cast<int>(i));
    }
    for (size_t j = 0; j < right.features.size(); ++j) {
      if (right.features[j].descriptor_row >= 0) right_rows_.push_back(static_cast<int>(j));
    }
    if (left_rows_.empty() || right_rows_.empty()) return;
    const cv::Mat& ld = left_set.descriptors;
    const cv::Mat& rd = right.descriptors;
    left_desc_.create(static_cast<int>(left_rows_.size()), ld.cols, ld.type());
    right_desc_.create(static_cast<int>(right_rows_.size()), rd.cols, rd.type());
    // (Rows copied with memcpy: a Mat header per row costs more than the 32 bytes.)
    const size_t row_bytes = ld.cols * ld.elemSize();
    for (size_t a = 0; a < left_rows_.size(); ++a) {
      std::memcpy(left_desc_.ptr(static_cast<int>(a)),
                  ld.ptr(left_set.features[left_rows_[a]].descriptor_row), row_bytes);
    }
    for (size_t b = 0; b < right_rows_.size(); ++b) {
      std::memcpy(right_desc_.ptr(static_cast<int>(b)),
                  rd.ptr(right.features[right_rows_[b]].descriptor_row), row_bytes);
    }
    // Binary: one row of Hamming distances at a time, scanned in integers: with AVX-512
    // VPOPCNTD, for 32 and 64-byte descriptors (ORB, BRISK), computed sixteen at a time from a
    // word-major copy of the right descriptors as they are scanned (ScanHammingRowAvx512: 1500 x
    // 1500 ORB descriptors in 1.1 against 2.2 ms); otherwise a row of distances
    // (DescriptorDistance::HammingRow) and then its scan. Float: OpenCV's batchDistance (L2) for
    // the whole matrix.
    const bool binary = distance.binary();
    const size_t n_right = right_rows_.size();
    const int fused_dwords =
        binary && (row_bytes == 32 || row_bytes == 64) && descriptor_detail::Avx512PopcntAvailable()
            ? static_cast<int>(row_bytes / 4)
            : 0;
    if (binary) {
      if (fused_dwords > 0) {
        row_descriptor_detail::TransposeDescriptors(right_desc_.ptr<uchar>(0), right_desc_.step[0],
                                                    n_right, fused_dwords, &right_words_);
      } else {
        hamming_row_.resize(n_right);
      }
      col_best_int_.assign(n_right, std::numeric_limits<int>::max());
    } else {
      cv::batchDistance(left_desc_, right_desc_, distances_, CV_32F, cv::noArray(), cv::NORM_L2);
      col_best_float_.assign(n_right, kInf);
    }
    col_arg_.assign(n_right, -1);

    for (size_t a = 0; a < left_rows_.size(); ++a) {
      const int i = left_rows_[a];
      float best = kInf, second = kInf;
      int best_b = -1;
      if (binary) {
        constexpr int kNone = std::numeric_limits<int>::max();
        int ibest = kNone, isecond = kNone;
        if (fused_dwords == 8 || fused_dwords == 16) {
          const auto scan = fused_dwords == 8 ? row_descriptor_detail::ScanHammingRow<8>
                                              : row_descriptor_detail::ScanHammingRow<16>;
          scan(left_desc_.ptr<uchar>(static_cast<int>(a)), right_words_.data(), n_right, i, kNone,
               col_best_int_.data(), col_arg_.data(), &ibest, &isecond, &best_b);
        } else {
          DescriptorDistance::HammingRow(left_desc_, static_cast<int>(a), right_desc_,
                                         hamming_row_.data());
          row_descriptor_detail::ScanIntRow(hamming_row_.data(), n_right, i, kNone,
                                            col_best_int_.data(), col_arg_.data(), &ibest, &isecond,
                                            &best_b);
        }
        best = static_cast<float>(ibest);
        second = isecond == kNone ? kInf : static_cast<float>(isecond);
      } else {
        row_descriptor_detail::ScanRow(distances_.ptr<float>(static_cast<int>(a)), 0, n_right, i,
                                       col_best_float_.data(), col_arg_.data(), &best, &second,
                                       &best_b);
      }
      if (best_b < 0) continue;
      if (o_.ratio < 1.0 && second < kInf && best >= o_.ratio * second) continue;  // ambiguous
      if (best > gate) continue;
      // The paper's geometric condition, on the match found: same row, disparity in range.
      const Feature& f = left_set.features[i];
      const Feature& r = right.features[right_rows_[best_b]];
      const double d = f.left.x - r.left.x;
      if (std::abs(f.left.y - r.left.y) > o_.max_row_diff_px || d < o_.min_disparity_px ||
          d > o_.max_disparity_px) {
        continue;
      }
      best_right_[i] = right_rows_[best_b];
      best_right_dist_[i] = best;
    }
    // The cross-check's view: each right feature's best left feature over all of them.
    for (size_t b = 0; b < n_right; ++b) {
      if (col_arg_[b] < 0) continue;
      best_left_[right_rows_[b]] = col_arg_[b];
      best_left_dist_[right_rows_[b]] =
          binary ? static_cast<float>(col_best_int_[b]) : col_best_float_[b];
    }
  }

  RowDescriptorOptions o_;
  // Per-frame scratch, kept to avoid reallocating.
  std::vector<std::pair<float, int>> by_row_;
  std::vector<int> best_right_, best_left_;
  std::vector<float> best_right_dist_, best_left_dist_;
  std::vector<int> left_rows_, right_rows_;  // global: features with a descriptor
  cv::Mat left_desc_, right_desc_, distances_;
  // (Cache-line aligned: the vector scans read and write them a register at a time.)
  AlignedVector<int> hamming_row_, col_best_int_, col_arg_;
  AlignedVector<uint32_t> right_words_;  // global, fused scan: the right descriptors word-major
  std::vector<float> col_best_float_;
};

const StereobenchParamSpec kParams[] = {
    EnumParam("search", "global", "global,row",
              "global (paper): descriptor matching over all right features, then keep the pairs "
              "on the same row; row: compare only with the right features of the row band"),
    DoubleParam("max_row_diff_px", 1.0, 0.0, 100.0, "px",
                "largest |y_left - y_right| of a pair (paper: same y-coordinate, rectified)"),
    DoubleParam("min_disparity_px", 1.0, 0.0, 10000.0, "px",
                "smallest disparity x_left - x_right kept (> 0: in front of the rig)"),
    DoubleParam("max_disparity_px", 128.0, 0.0, 10000.0, "px",
                "largest disparity kept (nearest depth fx*b/max)"),
    DoubleParam("ratio", 0.8, 0.01, 1.0, "",
                "Lowe ratio: best distance must be < ratio * second best in the band (1 = off)"),
    BoolParam("cross_check", true, "keep a pair only when each is the other's best match"),
    BoolParam("subpixel", true,
              "refine each same-row pair's disparity to sub-pixel by SAD along the row (keypoints "
              "sit on their pyramid level's grid)"),
    IntParam("subpixel_radius_px", 5, 1, 14, "px",
             "refinement search around the keypoints' disparity (ORB's level 7 grid: 3.6 px)"),
    DoubleParam("max_subpixel_change_px", 3.0, 0.0, 14.0, "px",
                "largest change of a keypoint pair's disparity the refinement may make"),
    BoolParam("keep_unrefined", false,
              "keep a pair whose refinement failed at its quantised keypoint disparity (drags "
              "ICP toward no motion); false: left unmatched for the next stage"),
    DoubleParam("max_hamming_fraction", 0.25, 0.0, 1.0, "",
                "binary descriptors: largest Hamming distance as a fraction of the bits (0.25 = "
                "64 of ORB's 256), 0 = none"),
    DoubleParam("max_l2_distance", 0.0, 0.0, 1e9, "",
                "float descriptors (SIFT, KAZE): largest L2 distance, 0 = none"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::RowDescriptorMatcher, "row_descriptor", "1.0.0",
                            "descriptor matching of left/right features on the same row (Kim)",
                            stereobench::kParams,
                            SB_FLAG_NEEDS_RIGHT_IMAGE | SB_FLAG_NEEDS_RIGHT_FEATURES |
                                SB_FLAG_NEEDS_DESCRIPTORS)
