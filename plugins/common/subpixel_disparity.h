// Sub-pixel refinement of a rectified stereo correspondence found by a feature matcher.
//
// Keypoints of most detectors sit on their pyramid level's pixel grid (ORB's level k is scaled by
// 1.2^k), so x_left - x_right of two keypoints is quantised to a pixel or more. A quantised
// disparity keeps a far point at the same depth while the camera moves toward it, which makes the
// 3D points look as if they travelled with the camera and drags a registration such as ICP toward
// "no motion". Matching a small window of the left image along the same row of the right image
// around the feature match, and fitting a V to the cost minimum (unbiased for SAD), restores the
// sub-pixel disparity. Header-only: compiled into each plugin that uses it.
#ifndef STEREOBENCH_PLUGINS_COMMON_SUBPIXEL_DISPARITY_H_
#define STEREOBENCH_PLUGINS_COMMON_SUBPIXEL_DISPARITY_H_

#include <opencv2/core.hpp>

#include <cmath>
#include <cstdint>
#include <limits>

namespace stereobench {

// Refines `*disparity_px` (x_left - x_right, rectified) of the feature at `left_px` by SAD over a
// (2 half_window_px + 1)^2 window, searching +-radius_px around the given disparity. Leaves it
// unchanged and returns false when the windows leave the images, the cost has no unique interior
// minimum (flat or repetitive texture), or the refined value moves by more than max_change_px.
// Two keypoints of ORB's level k sit on a 1.2^k px grid (3.6 px at level 7), so their disparity
// can be off by more than a pixel: the search and the change allowed must cover that.
inline bool RefineDisparitySubpixel(const cv::Mat& left, const cv::Mat& right, cv::Point2f left_px,
                                    float* disparity_px, int half_window_px = 4, int radius_px = 2,
                                    double max_change_px = 1.0) {
  if (left.empty() || right.empty() || left.type() != CV_8UC1 || right.type() != CV_8UC1 ||
      left.size() != right.size()) {
    return false;
  }
  const int h = half_window_px;
  const int xl = static_cast<int>(std::lround(left_px.x));
  const int y = static_cast<int>(std::lround(left_px.y));
  // The disparity of the integer left pixel xl: the right match of xl sits at xl - d.
  const int d0 = static_cast<int>(std::lround(*disparity_px + (xl - left_px.x)));
  const int d_lo = d0 - radius_px - 1, d_hi = d0 + radius_px + 1;
  if (y - h < 0 || y + h >= left.rows || xl - h < 0 || xl + h >= left.cols) return false;
  if (xl - d_hi - h < 0 || xl - d_lo + h >= right.cols) return false;

  int costs[32];
  const int n = d_hi - d_lo + 1;
  if (n > 32) return false;
  for (int k = 0; k < n; ++k) {
    const int xr = xl - (d_lo + k);
    int sum = 0;
    for (int dy = -h; dy <= h; ++dy) {
      const uint8_t* __restrict a = left.ptr<uint8_t>(y + dy) + xl - h;
      const uint8_t* __restrict b = right.ptr<uint8_t>(y + dy) + xr - h;
      for (int dx = 0; dx <= 2 * h; ++dx) sum += a[dx] > b[dx] ? a[dx] - b[dx] : b[dx] - a[dx];
    }
    costs[k] = sum;
  }
  int best = 1;
  for (int k = 2; k < n - 1; ++k) {
    if (costs[k] < costs[best]) best = k;
  }
  const int cb = costs[best], cp = costs[best - 1], cn = costs[best + 1];
  // A unique interior minimum: both neighbours strictly higher.
  if (cp <= cb || cn <= cb) return false;
  const double delta = 0.5 * (cp - cn) / static_cast<double>(std::max(cp, cn) - cb);
  const double refined = (d_lo + best) + delta;
  // The refined disparity of the feature's own x equals that of xl (same right-image shift).
  if (std::abs(refined - *disparity_px) > max_change_px || !std::isfinite(refined)) return false;
  *disparity_px = static_cast<float>(refined);
  return true;
}

}  // namespace stereobench

#endif  // STEREOBENCH_PLUGINS_COMMON_SUBPIXEL_DISPARITY_H_
