// Tracker `lk_pyramid`: the thesis's KLT tracking of the previous left features into the new left
// image, with OpenCV's pyramidal Lucas-Kanade (cv::calcOpticalFlowPyrLK).
//
// Defaults and the thesis's KLT table: max_iterations 10 is the thesis's value. Its window_size 7
// is kept available (window_px: 7) but the default is 21: a 7x7 window holds 49 gradient samples,
// which makes pyramidal LK noisy and prone to lock onto a neighbouring structure, and the coarse
// pyramid levels shrink it below any useful support; 21 is OpenCV's default and tracks the motions
// of a driving robot reliably. The thesis's min_displacement 0.1 px is a stopping rule; OpenCV's
// epsilon is the same quantity (the step length in px), default 0.01 here because the tracked
// position becomes the stereo feature whose 3D shift is the motion estimate, and 0.1 px of
// unconverged flow is a visible share of a 1-2 px disparity at range. Its search_range 15 px
// corresponds to 2-3 pyramid levels at window 7; max_level 3 covers about 8x the window.
//
// Lost features are dropped: LK status 0, an end point outside the image, a forward-backward
// disagreement above fb_max_px, or an eigenvalue below min_eigenvalue.
#include "stereobench/error.h"
#include "stereobench/plugin.h"

#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>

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
    min_eigenvalue_ = p.GetDouble("min_eigenvalue");
    use_prior_ = p.GetBool("use_prior");
    border_px_ = p.GetDouble("border_px");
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
    const int flags = any_prior ? cv::OPTFLOW_USE_INITIAL_FLOW : 0;
    cv::calcOpticalFlowPyrLK(last_pyramid_, pyramid_, prev_pts_, cur_pts_, status_, error_, window,
                             max_level_, criteria, flags, min_eigenvalue_);
    const bool fb = fb_max_px_ > 0;
    if (fb) {
      // Backward flow from the forward end points, started at the original positions.
      back_pts_ = prev_pts_;
      cv::calcOpticalFlowPyrLK(pyramid_, last_pyramid_, cur_pts_, back_pts_, back_status_, error_,
                               window, max_level_, criteria, cv::OPTFLOW_USE_INITIAL_FLOW,
                               min_eigenvalue_);
    }
    image.copyTo(last_image_);
    std::swap(last_pyramid_, pyramid_);

    const float x_max = static_cast<float>(image.cols - 1 - border_px_);
    const float y_max = static_cast<float>(image.rows - 1 - border_px_);
    const float lo = static_cast<float>(border_px_);
    tracked->features.reserve(tracked->features.size() + prev.size());
    for (size_t i = 0; i < prev.size(); ++i) {
      if (!status_[i]) continue;
      const cv::Point2f& p = cur_pts_[i];
      if (!(p.x >= lo && p.y >= lo && p.x <= x_max && p.y <= y_max)) continue;
      if (fb) {
        if (!back_status_[i]) continue;
        const cv::Point2f d = back_pts_[i] - prev_pts_[i];
        if (d.x * d.x + d.y * d.y > fb_max_px_ * fb_max_px_) continue;
      }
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
  }

 private:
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
  double min_eigenvalue_;
  bool use_prior_;
  double border_px_;
  std::vector<cv::Point2f> prev_pts_, cur_pts_, back_pts_;
  std::vector<uint8_t> status_, back_status_;
  std::vector<float> error_;
  cv::Mat last_image_;  // the image of the last call's current frame
  std::vector<cv::Mat> last_pyramid_, pyramid_;
};

const StereobenchParamSpec kParams[] = {
    IntParam("window_px", 21, 3, 101, "px",
             "side of the LK integration window (thesis KLT window_size: 7; see the .cc why 21)"),
    IntParam("max_level", 3, 0, 8, "", "pyramid levels above the image (0 = no pyramid)"),
    IntParam("max_iterations", 10, 1, 1000, "", "LK iterations per level (thesis: 10)"),
    DoubleParam("epsilon_px", 0.01, 0, 10, "px",
                "stop iterating when the update is shorter (thesis min_displacement: 0.1)"),
    DoubleParam("fb_max_px", 1, 0, 100, "px",
                "drop features whose forward-backward round trip misses by more; 0 = no check"),
    DoubleParam("min_eigenvalue", 1e-4, 0, 1, "",
                "OpenCV minEigThreshold (min eigenvalue / window pixels, Scharr units); "
                "thesis KLT 1 at 7x7 = 2e-5"),
    BoolParam("use_prior", true,
              "start the flow at the previous 3D point projected through the odometry prior"),
    DoubleParam("border_px", 0, 0, 1000, "px", "drop features ending closer to the image edge"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::LkPyramid, "lk_pyramid", "1.0.0",
                            "pyramidal Lucas-Kanade tracking of the previous left features",
                            stereobench::kParams, SB_FLAG_NONE)
