// Detector `shi_tomasi`: KLT "good features to track" as in Birchfield's KLT library, which the
// thesis uses (its KLT parameter table gives the defaults below).
//
// Selection follows KLT's KLTSelectGoodFeatures():
//  1. optional smoothing with a Gaussian of sigma = smooth_sigma_fact * window_px
//     (smoothBeforeSelecting, smooth_sigma_fact 0.1 -> 0.7 px);
//  2. gradients with KLT's derivative-of-Gaussian kernels of sigma grad_sigma on the grey values
//     (0..255), normalised so that a unit ramp has gradient 1;
//  3. for each pixel the 2x2 gradient matrix summed (not averaged) over a window_px x window_px
//     window and its minimum eigenvalue: KLT's trackability, in grey-level^2 / px^2;
//  4. pixels with minimum eigenvalue >= min_eigenvalue (an absolute threshold, KLT's meaning of
//     the thesis's min_eigenvalue 1) are taken strongest first, each one rejected when it lies
//     closer than min_distance_px to one already taken.
// Relation to OpenCV: cv::cornerMinEigenVal(blockSize = w, ksize = 3) returns
// lambda_cv = 4 * lambda_klt / (255^2 * w^2) for the same image gradients (its Sobel derivatives
// are scaled by 1 / (4 * w * 255)), so KLT's threshold 1 at w = 7 is a relative qualityLevel of no
// fixed value (it depends on the strongest corner); that is why an absolute threshold is
// implemented here instead of cv::goodFeaturesToTrack.
// Departures from KLT, each for speed or for the host's needs: a 3x3 non-maximum suppression
// before ranking (KLT sorts every pixel; the result differs only where a suppression disk boundary
// falls between a pixel and its stronger neighbour), candidates ranked lazily from a heap (only as
// many as the selection looks at), pixels whose window reaches past the image never selected,
// Euclidean rather than KLT's square minimum distance, optional grid bucketing and sub-pixel
// refinement (both off by default).
#include "stereobench/error.h"
#include "stereobench/plugin.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace stereobench {
namespace {

// KLT's Gaussian and derivative-of-Gaussian kernels (convolve.c, _computeKernels): taps are kept
// while they exceed 1% of the peak; the Gaussian sums to 1, the derivative maps a unit ramp to 1.
void KltKernels(double sigma, cv::Mat* gauss, cv::Mat* deriv) {
  constexpr int kMaxHalfWidth = 35;
  constexpr double kFactor = 0.01;
  const double max_deriv = sigma * std::exp(-0.5);
  int hw_gauss = kMaxHalfWidth;
  while (hw_gauss > 0 && std::exp(-hw_gauss * hw_gauss / (2 * sigma * sigma)) < kFactor) {
    --hw_gauss;
  }
  int hw_deriv = kMaxHalfWidth;
  while (hw_deriv > 1 &&
         hw_deriv * std::exp(-hw_deriv * hw_deriv / (2 * sigma * sigma)) / max_deriv < kFactor) {
    --hw_deriv;
  }
  gauss->create(2 * hw_gauss + 1, 1, CV_32F);
  double sum = 0;
  for (int i = -hw_gauss; i <= hw_gauss; ++i) sum += std::exp(-i * i / (2 * sigma * sigma));
  for (int i = -hw_gauss; i <= hw_gauss; ++i) {
    gauss->at<float>(i + hw_gauss) =
        static_cast<float>(std::exp(-i * i / (2 * sigma * sigma)) / sum);
  }
  deriv->create(2 * hw_deriv + 1, 1, CV_32F);
  double den = 0;
  for (int i = -hw_deriv; i <= hw_deriv; ++i) den += i * i * std::exp(-i * i / (2 * sigma * sigma));
  // cv::sepFilter2D correlates: tap +i weighs pixel x+i, so +i*g gives d/dx with the right sign.
  for (int i = -hw_deriv; i <= hw_deriv; ++i) {
    deriv->at<float>(i + hw_deriv) =
        static_cast<float>(i * std::exp(-i * i / (2 * sigma * sigma)) / den);
  }
}

// Full 1-D convolution of two tap vectors: filtering with `a` then `b` equals filtering once
// with the result (both for correlation and convolution).
cv::Mat Convolve1D(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat c(a.rows + b.rows - 1, 1, CV_32F, cv::Scalar(0));
  for (int i = 0; i < a.rows; ++i) {
    for (int j = 0; j < b.rows; ++j) c.at<float>(i + j) += a.at<float>(i) * b.at<float>(j);
  }
  return c;
}

// The per-row loops of ShiTomasi::ComputeMinEigen, compiled twice (target_clones: AVX2 and the
// x86-64 baseline, picked at load time by the CPU; no -march; the baseline alone without
// STEREOBENCH_SIMD, plugins/common/simd.h): elementwise float arithmetic only,
// no fused multiply-add (AVX2 does not enable FMA), so both versions give the same bits.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(STEREOBENCH_NO_SIMD)
#define SB_SHI_TOMASI_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define SB_SHI_TOMASI_CLONES
#endif

// Adds (sign = 1) or removes (sign = -1) one gradient row's products from the column sums.
SB_SHI_TOMASI_CLONES void AccumulateProducts(const float* __restrict gx, const float* __restrict gy,
                                             int cols, float sign, float* __restrict sxx,
                                             float* __restrict sxy, float* __restrict syy) {
  for (int x = 0; x < cols; ++x) {
    sxx[x] += sign * (gx[x] * gx[x]);
    sxy[x] += sign * (gx[x] * gy[x]);
    syy[x] += sign * (gy[x] * gy[x]);
  }
}

// win[i] = sum of col[i .. i + w - 1] for i < n = cols - w + 1: w's binary digits pick
// power-of-two partial sums, built in place in pw (cols floats of scratch).
SB_SHI_TOMASI_CLONES void WindowSums(const float* __restrict col, int cols, int w,
                                     float* __restrict pw, float* __restrict win) {
  const int n = cols - w + 1;
  std::copy(col, col + cols, pw);
  std::fill(win, win + n, 0.f);
  int offset = 0;  // columns already summed into win
  for (int span = 1; span <= w; span *= 2) {
    if (w & span) {
      for (int i = 0; i < n; ++i) win[i] += pw[i + offset];
      offset += span;
    }
    if (span * 2 <= w) {
      for (int i = 0; i + span < cols; ++i) pw[i] += pw[i + span];  // now sums of 2 span
    }
  }
}

// t = (a - c)^2 + 4 b^2, the discriminant of the 2x2 gradient matrix [a b; b c].
SB_SHI_TOMASI_CLONES void Discriminant(const float* __restrict a, const float* __restrict b,
                                       const float* __restrict c, int n, float* __restrict t) {
  for (int i = 0; i < n; ++i) {
    const float d = a[i] - c[i];
    t[i] = d * d + 4.f * b[i] * b[i];
  }
}

// e = max(0, (a + c - sqrt_t) / 2): the minimum eigenvalue.
SB_SHI_TOMASI_CLONES void MinEigenvalue(const float* __restrict a, const float* __restrict c,
                                        const float* __restrict sqrt_t, int n,
                                        float* __restrict e) {
  for (int i = 0; i < n; ++i) e[i] = std::max(0.f, 0.5f * (a[i] + c[i] - sqrt_t[i]));
}

struct Candidate {
  float value;
  int x;
  int y;
};

class ShiTomasi : public Detector {
 public:
  // What the schema cannot say; `stereobench validate` reports it at the key (plugin.h).
  static std::vector<ParamProblem> Validate(const ParamValues& p) {
    std::vector<ParamProblem> problems;
    const int64_t window_px = p.GetInt("window_px");
    const int64_t grid_cols = p.GetInt("grid_cols"), grid_rows = p.GetInt("grid_rows");
    if (window_px % 2 == 0) {
      problems.push_back(
          {"window_px", "expected an odd integer, got " + std::to_string(window_px)});
    }
    if ((grid_cols == 0) != (grid_rows == 0)) {
      problems.push_back({grid_cols != 0 ? "grid_cols" : "grid_rows",
                          "grid_cols and grid_rows must both be 0 (no grid) or both > 0, got " +
                              std::to_string(grid_cols) + " x " + std::to_string(grid_rows)});
    }
    return problems;
  }

  ShiTomasi(const ParamValues& p, const HostServices& host) : host_(host) {
    max_features_ = static_cast<int>(p.GetInt("max_features"));
    min_distance_px_ = p.GetDouble("min_distance_px");
    window_px_ = static_cast<int>(p.GetInt("window_px"));
    min_eigenvalue_ = p.GetDouble("min_eigenvalue");
    grad_sigma_ = p.GetDouble("grad_sigma");
    smooth_ = p.GetBool("smooth_before_selecting");
    smooth_sigma_fact_ = p.GetDouble("smooth_sigma_fact");
    border_px_ = static_cast<int>(p.GetInt("border_px"));
    grid_cols_ = static_cast<int>(p.GetInt("grid_cols"));
    grid_rows_ = static_cast<int>(p.GetInt("grid_rows"));
    subpixel_ = p.GetBool("subpixel");
    ThrowIfInvalid("shi_tomasi", Validate(p));
    KltKernels(grad_sigma_, &grad_gauss_, &grad_deriv_);
    const double smooth_sigma = smooth_sigma_fact_ * window_px_;
    smooth_ = smooth_ && smooth_sigma > 0;
    if (smooth_) {
      // Smoothing then differentiating is one separable filter per gradient: fold the
      // smoothing Gaussian into both gradient kernels (one image pass less).
      cv::Mat smooth_gauss, unused;
      KltKernels(smooth_sigma, &smooth_gauss, &unused);
      grad_deriv_ = Convolve1D(grad_deriv_, smooth_gauss);
      grad_gauss_ = Convolve1D(grad_gauss_, smooth_gauss);
    }
  }

  int TargetCount() const override { return max_features_; }
  double MinDistancePx() const override { return min_distance_px_; }

  void Detect(const cv::Mat& image, const cv::Mat& mask, int max_features,
              FeatureSet* out) override {
    if (image.empty() || image.type() != CV_8UC1) {
      throw Error(ErrorCode::kInput, "shi_tomasi: expected a non-empty CV_8UC1 image, got type " +
                                         std::to_string(image.type()));
    }
    if (!mask.empty() && (mask.size() != image.size() || mask.type() != CV_8UC1)) {
      throw Error(ErrorCode::kInput, "shi_tomasi: the mask must be CV_8UC1 of the image's size");
    }
    if (max_features <= 0) return;
    ComputeMinEigen(image);
    CollectCandidates(mask);
    Select(image.cols, image.rows, max_features);
    if (subpixel_ && !selected_.empty()) {
      const int half = window_px_ / 2;
      cv::cornerSubPix(image, selected_, cv::Size(half, half), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 20, 0.01));
    }
    out->features.reserve(out->features.size() + selected_.size());
    for (size_t i = 0; i < selected_.size(); ++i) {
      Feature f;
      f.left = selected_[i];
      f.response = selected_value_[i];
      f.origin = FeatureOrigin::kDetected;
      out->features.push_back(f);
    }
  }

 private:
  // min_eig_ = KLT trackability of every pixel whose window lies inside the image, 0 elsewhere.
  // One pass over the gradient rows: the products' column sums over the window's rows are kept
  // as running sums (recomputed from scratch every kReanchorRows rows, so that float rounding of
  // the additions and subtractions cannot accumulate), each row's window sums are formed from
  // power-of-two partial sums, and the minimum eigenvalue is taken right away. This replaces
  // three product images, three box filters and a fourth pass, and every loop vectorises.
  void ComputeMinEigen(const cv::Mat& image) {
    cv::sepFilter2D(image, gx_, CV_32F, grad_deriv_, grad_gauss_);
    cv::sepFilter2D(image, gy_, CV_32F, grad_gauss_, grad_deriv_);
    const int rows = image.rows, cols = image.cols, w = window_px_, h = w / 2;
    min_eig_.create(image.size(), CV_32F);
    min_eig_.setTo(0);
    border_ = border_px_ >= 0 ? border_px_ : h + std::max(grad_deriv_.rows, grad_gauss_.rows) / 2;
    if (rows < w || cols < w) return;
    for (int ch = 0; ch < 3; ++ch) col_[ch].assign(cols, 0.f);
    auto add_row = [&](int y, float sign) {
      AccumulateProducts(gx_.ptr<float>(y), gy_.ptr<float>(y), cols, sign, col_[0].data(),
                         col_[1].data(), col_[2].data());
    };
    const int n = cols - 2 * h;  // output pixels per row: x = h .. cols - h - 1
    for (int ch = 0; ch < 3; ++ch) {
      pow_[ch].resize(cols);
      win_[ch].resize(cols);
    }
    disc_.create(1, n, CV_32F);
    for (int y = h; y < rows - h; ++y) {
      if ((y - h) % kReanchorRows == 0) {
        for (int ch = 0; ch < 3; ++ch) std::fill(col_[ch].begin(), col_[ch].end(), 0.f);
        for (int k = y - h; k <= y + h; ++k) add_row(k, 1.f);
      } else {
        add_row(y + h, 1.f);
        add_row(y - h - 1, -1.f);
      }
      for (int ch = 0; ch < 3; ++ch)
        WindowSums(col_[ch].data(), cols, w, pow_[ch].data(), win_[ch].data());
      // Minimum eigenvalue (a + c - sqrt((a - c)^2 + 4 b^2)) / 2, with OpenCV's SIMD sqrt.
      Discriminant(win_[0].data(), win_[1].data(), win_[2].data(), n, disc_.ptr<float>(0));
      cv::sqrt(disc_, disc_);
      MinEigenvalue(win_[0].data(), win_[2].data(), disc_.ptr<float>(0), n,
                    min_eig_.ptr<float>(y) + h);
    }
  }

  // Local maxima (3x3, ties kept) above the threshold, outside the border and inside the mask,
  // arranged as a max-heap: the selection pops them strongest first and stops as soon as it has
  // its features, instead of sorting every candidate of the image.
  void CollectCandidates(const cv::Mat& mask) {
    cv::dilate(min_eig_, dilated_, cv::Mat());
    candidates_.clear();
    sorted_.clear();
    const float threshold = static_cast<float>(std::max(min_eigenvalue_, 1e-12));
    for (int y = border_; y < min_eig_.rows - border_; ++y) {
      const float* e = min_eig_.ptr<float>(y);
      const float* d = dilated_.ptr<float>(y);
      const uint8_t* m = mask.empty() ? nullptr : mask.ptr<uint8_t>(y);
      for (int x = border_; x < min_eig_.cols - border_; ++x) {
        if (e[x] >= threshold && e[x] == d[x] && (m == nullptr || m[x] != 0)) {
          candidates_.push_back({e[x], x, y});
        }
      }
    }
    std::make_heap(candidates_.begin(), candidates_.end(), Weaker);
  }

  // Heap order: "a is weaker than b". Ties broken by position so that the order, and therefore
  // the selection, does not depend on the heap's internals.
  static bool Weaker(const Candidate& a, const Candidate& b) {
    if (a.value != b.value) return a.value < b.value;
    if (a.y != b.y) return a.y > b.y;
    return a.x > b.x;
  }

  // The k-th strongest candidate (0-based), or null past the last; pops the heap as needed.
  const Candidate* Ranked(size_t k) {
    while (sorted_.size() <= k && !candidates_.empty()) {
      std::pop_heap(candidates_.begin(), candidates_.end(), Weaker);
      sorted_.push_back(candidates_.back());
      candidates_.pop_back();
    }
    return k < sorted_.size() ? &sorted_[k] : nullptr;
  }

  // Greedy selection with the minimum distance enforced through a grid of cells of side
  // min_distance_px (only the 3x3 neighbouring cells can hold a conflicting feature), and, with
  // bucketing, a per-bucket quota in a first pass and the strongest leftovers in a second.
  void Select(int width, int height, int max_features) {
    selected_.clear();
    selected_value_.clear();
    const double min_d = min_distance_px_;
    const double cell = std::max(min_d, 1.0);
    const int cells_x = static_cast<int>(std::ceil(width / cell)) + 1;
    const int cells_y = static_cast<int>(std::ceil(height / cell)) + 1;
    cells_.assign(static_cast<size_t>(cells_x) * cells_y, std::vector<cv::Point2f>());
    taken_.clear();
    const bool grid = grid_cols_ > 0;
    const int buckets = grid ? grid_cols_ * grid_rows_ : 1;
    const int quota = grid ? (max_features + buckets - 1) / buckets : max_features;
    bucket_count_.assign(buckets, 0);

    auto far_enough = [&](const Candidate& c) {
      if (min_d <= 0) return true;
      const int cx = static_cast<int>(c.x / cell), cy = static_cast<int>(c.y / cell);
      for (int j = std::max(cy - 1, 0); j <= std::min(cy + 1, cells_y - 1); ++j) {
        for (int i = std::max(cx - 1, 0); i <= std::min(cx + 1, cells_x - 1); ++i) {
          for (const cv::Point2f& q : cells_[j * cells_x + i]) {
            const double dx = q.x - c.x, dy = q.y - c.y;
            if (dx * dx + dy * dy < min_d * min_d) return false;
          }
        }
      }
      return true;
    };
    auto take = [&](size_t k) {
      const Candidate& c = sorted_[k];
      cells_[static_cast<int>(c.y / cell) * cells_x + static_cast<int>(c.x / cell)].emplace_back(
          static_cast<float>(c.x), static_cast<float>(c.y));
      taken_[k] = 1;
    };
    auto bucket_of = [&](const Candidate& c) {
      if (!grid) return 0;
      const int bx = std::min(c.x * grid_cols_ / width, grid_cols_ - 1);
      const int by = std::min(c.y * grid_rows_ / height, grid_rows_ - 1);
      return by * grid_cols_ + bx;
    };

    int count = 0;
    for (size_t k = 0; count < max_features; ++k) {
      const Candidate* c = Ranked(k);
      if (c == nullptr) break;
      taken_.push_back(0);
      const int b = bucket_of(*c);
      if (bucket_count_[b] >= quota || !far_enough(*c)) continue;
      take(k);
      ++bucket_count_[b];
      ++count;
    }
    if (grid) {
      // The strongest leftovers: those the first pass passed over, then the ones it never saw.
      for (size_t k = 0; count < max_features; ++k) {
        const Candidate* c = Ranked(k);
        if (c == nullptr) break;
        if (k >= taken_.size()) taken_.push_back(0);
        if (taken_[k] || !far_enough(*c)) continue;
        take(k);
        ++count;
      }
    }
    // Output strongest first: sorted_ is in rank order.
    for (size_t k = 0; k < taken_.size(); ++k) {
      if (!taken_[k]) continue;
      selected_.emplace_back(static_cast<float>(sorted_[k].x), static_cast<float>(sorted_[k].y));
      selected_value_.push_back(sorted_[k].value);
    }
  }

  const HostServices& host_;
  int max_features_;
  double min_distance_px_;
  int window_px_;
  double min_eigenvalue_;
  double grad_sigma_;
  bool smooth_;
  double smooth_sigma_fact_;
  int border_px_;
  int grid_cols_;
  int grid_rows_;
  bool subpixel_;
  int border_ = 0;
  cv::Mat grad_gauss_, grad_deriv_;  // with the smoothing folded in when it is on
  // Per-frame buffers, kept between frames to avoid reallocation.
  static constexpr int kReanchorRows = 16;
  cv::Mat gx_, gy_, min_eig_, dilated_, disc_;
  // Per channel (xx, xy, yy): column sums of the gradient products over the window's rows,
  // power-of-two partial sums along the row, and the window sums of the row.
  std::vector<float> col_[3], pow_[3], win_[3];
  std::vector<Candidate> candidates_;  // max-heap (Weaker) of the unranked ones
  std::vector<Candidate> sorted_;      // the ranked ones, strongest first
  std::vector<uint8_t> taken_;
  std::vector<std::vector<cv::Point2f>> cells_;
  std::vector<int> bucket_count_;
  std::vector<cv::Point2f> selected_;
  std::vector<float> selected_value_;
};

const StereobenchParamSpec kParams[] = {
    IntParam("max_features", 25, 1, 100000, "",
             "features kept per frame, tracked + replaced (thesis: 25); TargetCount()"),
    DoubleParam("min_distance_px", 20, 0, 10000, "px",
                "minimum distance between two selected features (KLT mindist, thesis: 20)"),
    IntParam("window_px", 7, 3, 63, "px",
             "odd side of the window the gradient matrix is summed over (KLT window_size: 7)"),
    DoubleParam("min_eigenvalue", 1, 0, 1e12, "grey^2/px^2",
                "absolute KLT threshold on the window-summed min eigenvalue (thesis: 1)"),
    DoubleParam("grad_sigma", 1, 0.1, 10, "px",
                "sigma of the derivative-of-Gaussian gradient kernels (KLT grad_sigma: 1)"),
    BoolParam("smooth_before_selecting", true,
              "smooth the image with sigma = smooth_sigma_fact * window_px first (KLT: TRUE)"),
    DoubleParam("smooth_sigma_fact", 0.1, 0, 10, "",
                "smoothing sigma as a fraction of window_px (KLT smooth_sigma_fact: 0.1)"),
    IntParam("border_px", -1, -1, 10000, "px",
             "pixels skipped at each image edge; -1 = window half + gradient kernel half"),
    IntParam("grid_cols", 0, 0, 1000, "",
             "bucketing grid columns for an even spread; 0 = no grid (with grid_rows)"),
    IntParam("grid_rows", 0, 0, 1000, "",
             "bucketing grid rows; each bucket takes ceil(max/buckets) first, leftovers after"),
    BoolParam("subpixel", false,
              "refine positions with cv::cornerSubPix over window_px (KLT: integer pixels)"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(
    stereobench::ShiTomasi, "shi_tomasi", "1.0.0",
    "KLT good features to track (Birchfield's KLT min-eigenvalue selection)", stereobench::kParams,
    SB_FLAG_NONE)
