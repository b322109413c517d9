// Stereo `block_matching`: the feature-map paper's recovery of unmatched features. For every left
// feature without a right correspondence, the block around it is compared with blocks along the
// same row of the rectified right image over a disparity range, and the best one is refined to
// sub-pixel precision and checked (uniqueness, left-right consistency, texture) before it is
// accepted as origin kBlockMatched. It can also run alone, as the only stereo matcher.
//
// Speed: the cost of one feature is computed for all candidate positions at once, one template
// pixel at a time, over contiguous right-image row segments. The inner loop runs over candidates
// on uint8 data with 16-bit accumulators (SAD, census), which the compiler vectorises (SAD: for
// AVX2 or the baseline SSE2; with AVX-512BW, sad_costs.h's kernel keeps 128 sums in registers
// over the whole window; the others: SSE2); no allocation happens per feature.
#include "plugins/common/aligned_vector.h"
#include "plugins/stereo/block_matching/sad_costs.h"
#include "stereobench/error.h"
#include "stereobench/plugin.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace stereobench {
namespace {

enum class Cost { kSad, kSsd, kNcc, kCensus };
enum class Subpixel { kAuto, kParabola, kEquiangular, kNone };

Cost ParseCost(const std::string& s) {
  if (s == "ssd") return Cost::kSsd;
  if (s == "ncc") return Cost::kNcc;
  if (s == "census") return Cost::kCensus;
  return Cost::kSad;
}

Subpixel ParseSubpixel(const std::string& s) {
  if (s == "parabola") return Subpixel::kParabola;
  if (s == "equiangular") return Subpixel::kEquiangular;
  if (s == "none") return Subpixel::kNone;
  return Subpixel::kAuto;
}

class BlockMatching : public StereoMatcher {
 public:
  // What the schema cannot say; `stereobench validate` reports it at the key (plugin.h).
  static std::vector<ParamProblem> Validate(const ParamValues& p) {
    std::vector<ParamProblem> problems;
    const int64_t window_px = p.GetInt("window_px");
    const int64_t min_disparity_px = p.GetInt("min_disparity_px");
    const int64_t max_disparity_px = p.GetInt("max_disparity_px");
    if (window_px % 2 == 0) {
      problems.push_back(
          {"window_px", "expected an odd integer, got " + std::to_string(window_px)});
    }
    if (min_disparity_px > max_disparity_px) {
      problems.push_back({"min_disparity_px", "expected at most max_disparity_px = " +
                                                  std::to_string(max_disparity_px) + ", got " +
                                                  std::to_string(min_disparity_px)});
    }
    return problems;
  }

  BlockMatching(const ParamValues& p, const HostServices& /*host*/) {
    window_px_ = static_cast<int>(p.GetInt("window_px"));
    min_disparity_px_ = static_cast<int>(p.GetInt("min_disparity_px"));
    max_disparity_px_ = static_cast<int>(p.GetInt("max_disparity_px"));
    cost_ = ParseCost(p.GetString("cost"));
    subpixel_ = ParseSubpixel(p.GetString("subpixel"));
    if (subpixel_ == Subpixel::kAuto) {
      // A parabola through an L1 cost (SAD, census) is biased towards the integer disparity
      // (pixel locking: 0.25 px reads as about 0.17 px); the V-shaped equiangular fit matches
      // the cost's shape. Squared costs (SSD, 1 - NCC) are locally quadratic: parabola.
      subpixel_ = (cost_ == Cost::kSad || cost_ == Cost::kCensus) ? Subpixel::kEquiangular
                                                                  : Subpixel::kParabola;
    }
    uniqueness_ratio_ = p.GetDouble("uniqueness_ratio");
    lr_check_ = p.GetBool("lr_check");
    max_lr_diff_px_ = p.GetDouble("max_lr_diff_px");
    min_texture_stddev_ = p.GetDouble("min_texture_stddev");
    use_predicted_disparity_ = p.GetBool("use_predicted_disparity");
    search_radius_px_ = p.GetDouble("search_radius_px");
    ThrowIfInvalid("block_matching", Validate(p));
    const size_t n = static_cast<size_t>(max_disparity_px_ - min_disparity_px_ + 1);
    acc16_.resize(n);
    acc32_.resize(n);
    acc_s_.resize(n);
    acc_ss_.resize(n);
    cost_buf_.resize(n);
    mean8_.resize(n);
  }

  void Match(const StereoInput& input, FeatureSet* left) override {
    if (input.frame == nullptr) {
      throw Error(ErrorCode::kInternal, "block_matching: StereoInput::frame is null");
    }
    const cv::Mat& l = input.frame->left;
    const cv::Mat& r = input.frame->right;
    if (l.type() != CV_8UC1 || r.type() != CV_8UC1 || l.size() != r.size()) {
      throw Error(ErrorCode::kInput,
                  "block_matching: expected two CV_8UC1 images of the same size");
    }
    for (Feature& f : left->features) {
      if (!f.has_right) MatchOne(l, r, &f);
    }
  }

 private:
  // Costs (smaller is better) of the window centred at (tx, ty) in `tmpl` against the windows
  // centred at (x_begin + k, ty) in `search`, k in [0, n), written to cost_buf_ (to acc16_ when
  // IntegerCosts()).
  void Costs(const cv::Mat& tmpl, int tx, int ty, const cv::Mat& search, int x_begin, int n) {
    const int h = window_px_ / 2;
    float* cost = cost_buf_.data();
    switch (cost_) {
      case Cost::kSad: {
        // 16-bit accumulators hold window_px^2 * 255 up to window_px = 15.
        if (window_px_ <= 15) {
          uint16_t* acc = acc16_.data();
          block_matching_detail::SadCosts16(tmpl.ptr<uint8_t>(ty - h) + tx - h, tmpl.step[0],
                                            search.ptr<uint8_t>(ty - h) + x_begin - h,
                                            search.step[0], window_px_, n, acc);
          // The costs stay in acc16_ (IntegerCosts()).
        } else {
          int32_t* __restrict acc = acc32_.data();
          std::fill(acc, acc + n, 0);
          for (int dy = -h; dy <= h; ++dy) {
            const uint8_t* trow = tmpl.ptr<uint8_t>(ty + dy) + tx;
            const uint8_t* srow = search.ptr<uint8_t>(ty + dy) + x_begin;
            for (int dx = -h; dx <= h; ++dx) {
              const int t = trow[dx];
              const uint8_t* s = srow + dx;
              for (int k = 0; k < n; ++k) acc[k] += std::abs(t - static_cast<int>(s[k]));
            }
          }
          for (int k = 0; k < n; ++k) cost[k] = static_cast<float>(acc[k]);
        }
        break;
      }
      case Cost::kSsd: {
        int32_t* __restrict acc = acc32_.data();
        std::fill(acc, acc + n, 0);
        for (int dy = -h; dy <= h; ++dy) {
          const uint8_t* trow = tmpl.ptr<uint8_t>(ty + dy) + tx;
          const uint8_t* srow = search.ptr<uint8_t>(ty + dy) + x_begin;
          for (int dx = -h; dx <= h; ++dx) {
            const int t = trow[dx];
            const uint8_t* s = srow + dx;
            for (int k = 0; k < n; ++k) {
              const int d = t - static_cast<int>(s[k]);
              acc[k] += d * d;
            }
          }
        }
        for (int k = 0; k < n; ++k) cost[k] = static_cast<float>(acc[k]);
        break;
      }
      case Cost::kNcc: {
        int32_t* __restrict acc_ts = acc32_.data();
        int32_t* __restrict acc_s = acc_s_.data();
        int32_t* __restrict acc_ss = acc_ss_.data();
        std::fill(acc_ts, acc_ts + n, 0);
        std::fill(acc_s, acc_s + n, 0);
        std::fill(acc_ss, acc_ss + n, 0);
        int64_t sum_t = 0, sum_tt = 0;
        for (int dy = -h; dy <= h; ++dy) {
          const uint8_t* trow = tmpl.ptr<uint8_t>(ty + dy) + tx;
          const uint8_t* srow = search.ptr<uint8_t>(ty + dy) + x_begin;
          for (int dx = -h; dx <= h; ++dx) {
            const int t = trow[dx];
            sum_t += t;
            sum_tt += t * t;
            const uint8_t* s = srow + dx;
            for (int k = 0; k < n; ++k) {
              const int v = s[k];
              acc_ts[k] += t * v;
              acc_s[k] += v;
              acc_ss[k] += v * v;
            }
          }
        }
        const double area = static_cast<double>(window_px_) * window_px_;
        const double var_t = area * static_cast<double>(sum_tt) -
                             static_cast<double>(sum_t) * static_cast<double>(sum_t);
        for (int k = 0; k < n; ++k) {
          const double var_s = area * acc_ss[k] - static_cast<double>(acc_s[k]) * acc_s[k];
          const double cov = area * acc_ts[k] - static_cast<double>(sum_t) * acc_s[k];
          cost[k] = (var_t > 0 && var_s > 0)
                        ? static_cast<float>(1.0 - cov / std::sqrt(var_t * var_s))
                        : 2.0f;
        }
        break;
      }
      case Cost::kCensus: {
        // Census over the whole window, one bit per pixel: "brighter than the window mean" (the
        // modified census transform; comparing with the centre pixel instead makes every window
        // centred on an extremum all-zero, hence alike). The cost is the Hamming distance
        // between the template's bits and the candidate's. Integer arithmetic: v * area > sum.
        const int area = window_px_ * window_px_;
        int32_t* __restrict acc_s = acc_s_.data();
        std::fill(acc_s, acc_s + n, 0);
        int32_t sum_t = 0;
        for (int dy = -h; dy <= h; ++dy) {
          const uint8_t* trow = tmpl.ptr<uint8_t>(ty + dy) + tx;
          const uint8_t* srow = search.ptr<uint8_t>(ty + dy) + x_begin;
          for (int dx = -h; dx <= h; ++dx) {
            sum_t += trow[dx];
            const uint8_t* s = srow + dx;
            for (int k = 0; k < n; ++k) acc_s[k] += s[k];
          }
        }
        // For integer v, v * area > sum <=> v > floor(sum / area): compare in uint8.
        uint8_t* __restrict mean = mean8_.data();
        for (int k = 0; k < n; ++k) mean[k] = static_cast<uint8_t>(acc_s[k] / area);
        const uint8_t t_mean = static_cast<uint8_t>(sum_t / area);
        uint16_t* __restrict acc = acc16_.data();
        std::fill(acc, acc + n, 0);
        for (int dy = -h; dy <= h; ++dy) {
          const uint8_t* trow = tmpl.ptr<uint8_t>(ty + dy) + tx;
          const uint8_t* srow = search.ptr<uint8_t>(ty + dy) + x_begin;
          for (int dx = -h; dx <= h; ++dx) {
            const uint8_t t_bit = trow[dx] > t_mean ? 1 : 0;
            const uint8_t* __restrict s = srow + dx;
            for (int k = 0; k < n; ++k) {
              const uint8_t s_bit = s[k] > mean[k] ? 1 : 0;
              acc[k] = static_cast<uint16_t>(acc[k] + (s_bit ^ t_bit));
            }
          }
        }
        for (int k = 0; k < n; ++k) cost[k] = acc[k];
        break;
      }
    }
  }

  // SAD with windows up to 15 px leaves its costs in acc16_ as integers (exact in float too), where
  // the searches for the best and second-best cost below vectorise.
  bool IntegerCosts() const { return cost_ == Cost::kSad && window_px_ <= 15; }

  // The index of the smallest of n costs (the first of equal ones).
  static int ArgMin(const float* cost, int n) {
    int best = 0;
    for (int k = 1; k < n; ++k) {
      if (cost[k] < cost[best]) best = k;
    }
    return best;
  }
  static int ArgMin(const uint16_t* cost, int n) {
    uint16_t m = cost[0];
    for (int k = 1; k < n; ++k) m = std::min(m, cost[k]);
    int k = 0;
    while (cost[k] != m) ++k;
    return k;
  }
  int ArgMinCost(int n) const {
    return IntegerCosts() ? ArgMin(acc16_.data(), n) : ArgMin(cost_buf_.data(), n);
  }
  float CostAt(int k) const { return IntegerCosts() ? acc16_[k] : cost_buf_[k]; }

  // The smallest cost more than one candidate away from `best`, infinity when there is none (two
  // plain loops, which vectorise for the 16-bit costs).
  template <typename T>
  static float SecondCost(const T* cost, int n, int best) {
    if (best < 2 && best > n - 3) return std::numeric_limits<float>::infinity();
    T m = std::numeric_limits<T>::has_infinity ? std::numeric_limits<T>::infinity()
                                               : std::numeric_limits<T>::max();
    for (int k = 0; k < best - 1; ++k) m = std::min(m, cost[k]);
    for (int k = best + 2; k < n; ++k) m = std::min(m, cost[k]);
    return m;
  }

  // Standard deviation of the grey values of the window centred at (x, y).
  double WindowStddev(const cv::Mat& img, int x, int y) const {
    const int h = window_px_ / 2;
    int64_t sum = 0, sum_sq = 0;
    for (int dy = -h; dy <= h; ++dy) {
      const uint8_t* row = img.ptr<uint8_t>(y + dy) + x;
      for (int dx = -h; dx <= h; ++dx) {
        sum += row[dx];
        sum_sq += row[dx] * row[dx];
      }
    }
    const double area = static_cast<double>(window_px_) * window_px_;
    const double mean = sum / area;
    return std::sqrt(std::max(0.0, sum_sq / area - mean * mean));
  }

  void MatchOne(const cv::Mat& l, const cv::Mat& r, Feature* f) {
    const int h = window_px_ / 2;
    const int width = l.cols, height = l.rows;
    const int xl = static_cast<int>(std::lround(f->left.x));
    const int y = static_cast<int>(std::lround(f->left.y));
    if (xl - h < 0 || xl + h >= width || y - h < 0 || y + h >= height) return;
    if (min_texture_stddev_ > 0 && WindowStddev(l, xl, y) < min_texture_stddev_) return;

    int d_lo = min_disparity_px_, d_hi = max_disparity_px_;
    if (use_predicted_disparity_ && f->predicted_disparity_px > 0) {
      d_lo = std::max(d_lo,
                      static_cast<int>(std::floor(f->predicted_disparity_px - search_radius_px_)));
      d_hi = std::min(d_hi,
                      static_cast<int>(std::ceil(f->predicted_disparity_px + search_radius_px_)));
    }
    const int x_begin = std::max(h, xl - d_hi);
    const int x_end = std::min(width - 1 - h, xl - d_lo);  // inclusive
    const int n = x_end - x_begin + 1;
    if (n < 3) return;

    Costs(l, xl, y, r, x_begin, n);
    const int best = ArgMinCost(n);
    // A minimum at either end of the range is not bracketed: the true match may lie outside it
    // (beyond the image edge or the disparity limits), so the candidate is not trusted.
    if (best == 0 || best == n - 1) return;
    if (uniqueness_ratio_ < 1.0) {
      const float second = IntegerCosts() ? SecondCost(acc16_.data(), n, best)
                                          : SecondCost(cost_buf_.data(), n, best);
      if (std::isfinite(second) && !(CostAt(best) < uniqueness_ratio_ * second)) return;
    }
    const double c_minus = CostAt(best - 1), c0 = CostAt(best), c_plus = CostAt(best + 1);
    double offset = 0.0;
    if (subpixel_ == Subpixel::kParabola) {
      const double denom = c_minus - 2.0 * c0 + c_plus;
      if (denom > 0) offset = 0.5 * (c_minus - c_plus) / denom;
    } else if (subpixel_ == Subpixel::kEquiangular) {
      // Symmetric V fit, unbiased for costs linear in the offset (SAD).
      const double slope = std::max(c_minus, c_plus) - c0;
      if (slope > 0) offset = 0.5 * (c_minus - c_plus) / slope;
    }
    offset = std::clamp(offset, -0.5, 0.5);
    const int xr = x_begin + best;

    if (lr_check_) {
      // Match the chosen right window back into the left image over the full disparity range:
      // a range narrowed by the prediction would make the check agree with a wrong prediction.
      const int xs_begin = std::max(h, xr + min_disparity_px_);
      const int xs_end = std::min(width - 1 - h, xr + max_disparity_px_);
      const int m = xs_end - xs_begin + 1;
      if (m < 1) return;
      Costs(r, xr, y, l, xs_begin, m);
      const int back = xs_begin + ArgMinCost(m);
      if (std::abs(back - xl) > max_lr_diff_px_) return;
    }

    // The block sits at the rounded left pixel; the disparity is that pixel's, and the right
    // point keeps the left feature's sub-pixel position (disparity locally constant).
    const double disparity = xl - (xr + offset);
    if (disparity <= 0) return;
    f->disparity_px = static_cast<float>(disparity);
    f->right = cv::Point2f(static_cast<float>(f->left.x - disparity), f->left.y);
    f->has_right = true;
    f->origin = FeatureOrigin::kBlockMatched;
  }

  int window_px_;
  int min_disparity_px_;
  int max_disparity_px_;
  Cost cost_;
  Subpixel subpixel_;
  double uniqueness_ratio_;
  bool lr_check_;
  double max_lr_diff_px_;
  double min_texture_stddev_;
  bool use_predicted_disparity_;
  double search_radius_px_;
  // Per-feature buffers sized once for the full disparity range.
  // (Cache-line aligned: the vector loops read and write them a register at a time.)
  AlignedVector<uint16_t> acc16_;
  AlignedVector<int32_t> acc32_, acc_s_, acc_ss_;
  AlignedVector<float> cost_buf_;
  AlignedVector<uint8_t> mean8_;
};

const StereobenchParamSpec kParams[] = {
    IntParam("window_px", 11, 3, 31, "px", "odd side of the square matching block"),
    IntParam("min_disparity_px", 1, 0, 4096, "px",
             "smallest disparity searched (x_left - x_right)"),
    IntParam("max_disparity_px", 128, 1, 4096, "px", "largest disparity searched"),
    EnumParam("cost", "sad", "sad,ssd,ncc,census",
              "block cost: sum of absolute/squared differences, 1 - NCC, census Hamming"),
    EnumParam("subpixel", "auto", "auto,parabola,equiangular,none",
              "sub-pixel fit of the best cost and its two neighbours; auto = equiangular for "
              "sad/census, parabola for ssd/ncc"),
    DoubleParam("uniqueness_ratio", 0.9, 0, 1, "",
                "accept when best cost < ratio * best cost outside +-1 px of it; 1 = off"),
    BoolParam("lr_check", true, "match the right block back into the left image"),
    DoubleParam("max_lr_diff_px", 1, 0, 100, "px",
                "largest left-right disagreement accepted by the consistency check"),
    DoubleParam("min_texture_stddev", 2, 0, 255, "grey",
                "reject left blocks whose grey-value standard deviation is below this"),
    BoolParam("use_predicted_disparity", true,
              "narrow the search around Feature::predicted_disparity_px when it is > 0"),
    DoubleParam("search_radius_px", 8, 0, 4096, "px",
                "half-width of the search around a predicted disparity"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::BlockMatching, "block_matching", "1.0.0",
                            "block matching along the epipolar row for unmatched left features",
                            stereobench::kParams, SB_FLAG_NEEDS_RIGHT_IMAGE)
