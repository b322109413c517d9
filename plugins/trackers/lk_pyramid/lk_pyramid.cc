// Tracker `lk_pyramid`: the thesis's KLT tracking of the previous left features into the new left
// image, with OpenCV's pyramidal Lucas-Kanade (cv::calcOpticalFlowPyrLK).
//
// The thesis's KLT table (pipelines/thesis-klt.yaml sets it): window_size 7 (window_px),
// max_iterations 10, min_displacement 0.1 (epsilon_px: OpenCV's stopping rule is the same
// quantity, the length of the last update in px), max_residue 10 (max_residue: KLT's residue is
// the mean absolute intensity difference per pixel between the two windows, gray levels, which is
// OpenCV's L1 error), search_range 15 (search_range_px: KLT's KLTChangeTCPyramid turns it into
// pyramid levels, subsampling = search_range / half window = 15 / 3.5 = 4.3 -> 2 levels 4x apart,
// here max_level 2: a top level at 1/4 scale), min_eigenvalue 1 (min_eigenvalue: KLT's is the
// smaller eigenvalue of the window's summed gradient products in gray levels per px; OpenCV's
// minEigThreshold divides by the window's pixels and its Scharr derivatives are 32x a central
// difference, scaled by 2^-20 in the products: 1 / (49 * 1024) = 2.0e-5 at 7x7). KLT tracks
// without a forward-backward check and from the previous position (no prior), and so does the
// thesis's pipeline: fb_max_px 0, use_prior false. Departures that remain: KLT also drops a
// feature whose iterations run out (OpenCV keeps the last position) and smooths the images first
// (smooth_sigma_fact 0.1 x the window); OpenCV's pyramid halves each level (KLT's subsampling 4 is
// two of them).
//
// The defaults are a stronger tracker (pipelines/thesis-klt-strong.yaml and the other pipelines):
// window 21 (a 7x7 window holds 49 gradient samples, which makes pyramidal LK noisy and prone to
// lock onto a neighbouring structure), a 1 px forward-backward check, epsilon 0.01 px (the tracked
// position becomes the stereo feature whose 3D shift is the motion estimate, and 0.1 px of
// unconverged flow is a visible share of a 1-2 px disparity at range), max_level 3 and the flow
// started at the previous 3D point projected through the odometry prior; no residue check.
//
// Lost features are dropped: LK status 0, an end point outside the image, a residue above
// max_residue (when > 0), a forward-backward disagreement above fb_max_px (when > 0), or an
// eigenvalue below min_eigenvalue.
#include "stereobench/error.h"
#include "stereobench/plugin.h"

#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace stereobench {
namespace {

class LkPyramid : public Tracker {
 public:
  LkPyramid(const ParamValues& p, const HostServices& /*host*/) {
    window_px_ = static_cast<int>(p.GetInt("window_px"));
    max_level_ = static_cast<int>(p.GetInt("max_level"));
    max_iterations_ = static_cast<int>(p.GetInt("max_iterations"));
    epsilon_px_ = p.GetDouble("epsilon_px");
    fb_max_px_ = p.GetDouble("fb_max_px");
    max_residue_ = p.GetDouble("max_residue");
    const double search_range_px = p.GetDouble("search_range_px");
    if (search_range_px > 0) max_level_ = KltMaxLevel(window_px_, search_range_px);
    min_eigenvalue_ = p.GetDouble("min_eigenvalue");
    use_prior_ = p.GetBool("use_prior");
    border_px_ = p.GetDouble("border_px");
    retry_below_fraction_ = p.GetDouble("retry_below_fraction");
    retry_extra_levels_ = static_cast<int>(p.GetInt("retry_extra_levels"));
  }

  void Track(const TrackInput& input, FeatureSet* tracked) override {
    if (input.prev_image == nullptr || input.image == nullptr || input.prev == nullptr) {
      throw Error(ErrorCode::kInternal, "lk_pyramid: TrackInput without images or features");
    }
    const cv::Mat& prev_image = *input.prev_image;
    const cv::Mat& image = *input.image;
    if (prev_image.type() != CV_8UC1 || image.type() != CV_8UC1 ||
        prev_image.size() != image.size()) {
      throw Error(ErrorCode::kInput, "lk_pyramid: expected two CV_8UC1 images of the same size");
    }
    const std::vector<Feature>& prev = input.prev->features;
    if (prev.empty()) return;

    prev_pts_.resize(prev.size());
    cur_pts_.resize(prev.size());
    bool any_prior = false;
    const bool can_predict = use_prior_ && input.cam_prev_from_cam_cur_prior.has_value() &&
                             input.calibration != nullptr && input.calibration->rectified.fx > 0;
    Eigen::Isometry3d cam_cur_from_cam_prev = Eigen::Isometry3d::Identity();
    if (can_predict) cam_cur_from_cam_prev = input.cam_prev_from_cam_cur_prior->inverse();
    for (size_t i = 0; i < prev.size(); ++i) {
      prev_pts_[i] = prev[i].left;
      cur_pts_[i] = prev[i].left;
      if (!can_predict || !prev[i].has_point) continue;
      // Where the previous 3D point lands in the current camera under the odometry prior.
      const PinholeStereo& cam = input.calibration->rectified;
      const Eigen::Vector3d q = cam_cur_from_cam_prev * prev[i].cam_point;
      if (q.z() <= 1e-3) continue;
      const cv::Point2f predicted(static_cast<float>(cam.fx * q.x() / q.z() + cam.cx),
                                  static_cast<float>(cam.fy * q.y() / q.z() + cam.cy));
      if (predicted.x < 0 || predicted.y < 0 || predicted.x > image.cols - 1 ||
          predicted.y > image.rows - 1) {
        continue;
      }
      cur_pts_[i] = predicted;
      any_prior = true;
    }

    const cv::Size window(window_px_, window_px_);
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                    max_iterations_, epsilon_px_);
    // Each image's pyramid (with its Scharr derivatives) is built once: the previous frame's is
    // kept from the last call when the previous image is the one tracked into then (checked by
    // content, not by address), and both flows use the same two pyramids.
    if (!(last_image_.size() == prev_image.size() && last_image_.type() == prev_image.type() &&
          SameContent(last_image_, prev_image))) {
      cv::buildOpticalFlowPyramid(prev_image, last_pyramid_, window, max_level_, true);
    }
    cv::buildOpticalFlowPyramid(image, pyramid_, window, max_level_, true);
    const std::vector<cv::Point2f> initial = cur_pts_;
    const int flags = any_prior ? cv::OPTFLOW_USE_INITIAL_FLOW : 0;
    Flow(last_pyramid_, pyramid_, max_level_, flags, criteria);
    size_t kept = Select(prev, image, nullptr);
    // A prediction far off (a turn starting while the prior is the previous frame's motion: 3
    // degrees of unexpected yaw are 36 px at f = 718 px) loses most tracks with a pyramid sized
    // for the prediction's usual error. Then the flow is run once more from the same start with
    // retry_extra_levels more levels, and the result that keeps more features is used.
    if (retry_below_fraction_ > 0 && retry_extra_levels_ > 0 &&
        kept < retry_below_fraction_ * prev.size()) {
      const int level = max_level_ + retry_extra_levels_;
      std::vector<cv::Mat> deep_prev, deep_cur;
      cv::buildOpticalFlowPyramid(prev_image, deep_prev, window, level, true);
      cv::buildOpticalFlowPyramid(image, deep_cur, window, level, true);
      std::vector<cv::Point2f> first_pts = cur_pts_, first_back = back_pts_;
      std::vector<uint8_t> first_status = status_, first_back_status = back_status_;
      std::vector<float> first_error = error_;
      cur_pts_ = initial;
      Flow(deep_prev, deep_cur, level, flags, criteria);
      const size_t retried = Select(prev, image, nullptr);
      if (retried <= kept) {
        cur_pts_.swap(first_pts);
        back_pts_.swap(first_back);
        status_.swap(first_status);
        back_status_.swap(first_back_status);
        error_.swap(first_error);
      }
    }
    image.copyTo(last_image_);
    std::swap(last_pyramid_, pyramid_);
    Select(prev, image, tracked);
  }

 public:
  // The highest pyramid level OpenCV needs to cover KLT's search range: KLT's KLTChangeTCPyramid
  // (subsampling = search range / half window; < 1: one level; <= 3, 5, 9: two levels 2, 4 or 8x
  // apart; beyond: levels of 8x up to the range) as the power of two of its coarsest level.
  static int KltMaxLevel(int window_px, double search_range_px) {
    const double subsampling = search_range_px / (0.5 * window_px);
    if (subsampling < 1.0) return 0;
    if (subsampling <= 3.0) return 1;
    if (subsampling <= 5.0) return 2;
    if (subsampling <= 9.0) return 3;
    const int levels = static_cast<int>(std::log(7.0 * subsampling + 1.0) / std::log(8.0) + 0.99);
    return std::min(8, 3 * (levels - 1));
  }

 private:
  // Forward (and with fb_max_px > 0 backward) flow of prev_pts_ from cur_pts_ (the start when
  // flags has OPTFLOW_USE_INITIAL_FLOW) between two pyramids of `level` levels.
  void Flow(const std::vector<cv::Mat>& from, const std::vector<cv::Mat>& to, int level, int flags,
            const cv::TermCriteria& criteria) {
    const cv::Size window(window_px_, window_px_);
    cv::calcOpticalFlowPyrLK(from, to, prev_pts_, cur_pts_, status_, error_, window, level,
                             criteria, flags, min_eigenvalue_);
    if (fb_max_px_ > 0) {
      // Backward flow from the forward end points, started at the original positions.
      back_pts_ = prev_pts_;
      cv::calcOpticalFlowPyrLK(to, from, cur_pts_, back_pts_, back_status_, back_error_, window,
                               level, criteria, cv::OPTFLOW_USE_INITIAL_FLOW, min_eigenvalue_);
    }
  }

  // The features the last Flow() kept (see the file comment for the rules), appended to
  // `tracked` when non-null; returns their number.
  size_t Select(const std::vector<Feature>& prev, const cv::Mat& image, FeatureSet* tracked) {
    const bool fb = fb_max_px_ > 0;
    const float x_max = static_cast<float>(image.cols - 1 - border_px_);
    const float y_max = static_cast<float>(image.rows - 1 - border_px_);
    const float lo = static_cast<float>(border_px_);
    if (tracked != nullptr) tracked->features.reserve(tracked->features.size() + prev.size());
    size_t kept = 0;
    for (size_t i = 0; i < prev.size(); ++i) {
      if (!status_[i]) continue;
      const cv::Point2f& p = cur_pts_[i];
      if (!(p.x >= lo && p.y >= lo && p.x <= x_max && p.y <= y_max)) continue;
      if (max_residue_ > 0 && !(error_[i] <= max_residue_)) continue;
      if (fb) {
        if (!back_status_[i]) continue;
        const cv::Point2f d = back_pts_[i] - prev_pts_[i];
        if (d.x * d.x + d.y * d.y > fb_max_px_ * fb_max_px_) continue;
      }
      ++kept;
      if (tracked == nullptr) continue;
      Feature f;
      f.id = prev[i].id;
      f.left = p;
      f.response = prev[i].response;
      f.tracked = true;
      f.track_length = prev[i].track_length + 1;
      f.origin = FeatureOrigin::kTracked;
      f.has_right = false;
      // The descriptor, if any, belongs to the previous image and is not carried over.
      tracked->features.push_back(f);
    }
    return kept;
  }

  static bool SameContent(const cv::Mat& a, const cv::Mat& b) {
    for (int y = 0; y < a.rows; ++y) {
      if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
    }
    return true;
  }

  int window_px_;
  int max_level_;
  int max_iterations_;
  double epsilon_px_;
  double fb_max_px_;
  double max_residue_;
  double min_eigenvalue_;
  bool use_prior_;
  double border_px_;
  double retry_below_fraction_;
  int retry_extra_levels_;
  std::vector<cv::Point2f> prev_pts_, cur_pts_, back_pts_;
  std::vector<uint8_t> status_, back_status_;
  std::vector<float> error_, back_error_;
  cv::Mat last_image_;  // the image of the last call's current frame
  std::vector<cv::Mat> last_pyramid_, pyramid_;
};

const StereobenchParamSpec kParams[] = {
    IntParam("window_px", 21, 3, 101, "px",
             "side of the LK integration window (thesis KLT window_size: 7; see the .cc why 21)"),
    IntParam("max_level", 3, 0, 8, "",
             "pyramid levels above the image (0 = no pyramid); replaced by search_range_px > 0"),
    DoubleParam("search_range_px", 0, 0, 10000, "px",
                "KLT's search_range: the pyramid levels as KLT derives them from it and the "
                "window (thesis: 15, i.e. max_level 2 at window 7); 0 = use max_level"),
    IntParam("max_iterations", 10, 1, 1000, "", "LK iterations per level (thesis: 10)"),
    DoubleParam("epsilon_px", 0.01, 0, 10, "px",
                "stop iterating when the update is shorter (thesis min_displacement: 0.1)"),
    DoubleParam("max_residue", 0, 0, 255, "gray levels",
                "drop features whose final residue (mean absolute difference per window pixel) "
                "is larger (thesis KLT max_residue: 10); 0 = no check"),
    DoubleParam("fb_max_px", 1, 0, 100, "px",
                "drop features whose forward-backward round trip misses by more; 0 = no check "
                "(thesis KLT: none)"),
    DoubleParam("min_eigenvalue", 1e-4, 0, 1, "",
                "OpenCV minEigThreshold (min eigenvalue / window pixels, Scharr units); "
                "thesis KLT 1 at 7x7 = 1 / (49 * 1024) = 2.0e-5"),
    BoolParam("use_prior", true,
              "start the flow at the previous 3D point projected through the odometry prior "
              "(thesis KLT: no, from the previous position)"),
    DoubleParam("border_px", 0, 0, 1000, "px", "drop features ending closer to the image edge"),
    DoubleParam("retry_below_fraction", 0, 0, 1, "",
                "when fewer than this fraction of the previous features are tracked, track "
                "again from the same start with retry_extra_levels more pyramid levels and keep "
                "the result with more features (a prediction far off: a turn that starts); "
                "0 = never"),
    IntParam("retry_extra_levels", 3, 0, 6, "",
             "pyramid levels added for the retry (each doubles the search range)"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::LkPyramid, "lk_pyramid", "1.0.0",
                            "pyramidal Lucas-Kanade tracking of the previous left features",
                            stereobench::kParams, SB_FLAG_NONE)
