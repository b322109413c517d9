// Detector plugin `fast`: OpenCV's FAST corners, keypoints only.
//
// FAST has no descriptor, and plugin flags are static, so this plugin never declares
// SB_FLAG_PROVIDES_DESCRIPTORS and never fills FeatureSet::descriptors: it is for trackers and
// matchers that work on pixels (KLT, epipolar_predicted, block_matching). For FAST corners with a
// binary descriptor use `orb` (its keypoints are FAST corners; `score_type: fast`, `n_levels: 1`).
#include "plugins/common/feature2d_detector.h"
#include "stereobench/plugin.h"

#include <opencv2/features2d.hpp>

namespace stereobench {
namespace {

cv::FastFeatureDetector::DetectorType FastType(const std::string& name) {
  if (name == "5_8") return cv::FastFeatureDetector::TYPE_5_8;
  if (name == "7_12") return cv::FastFeatureDetector::TYPE_7_12;
  return cv::FastFeatureDetector::TYPE_9_16;
}

class FastDetector : public Detector {
 public:
  FastDetector(const ParamValues& p, const HostServices& /*host*/)
      : n_features_(static_cast<int>(p.GetInt("n_features"))),
        bucketing_(detectors::BucketingOptions::FromParams(p)),
        fast_(cv::FastFeatureDetector::create(static_cast<int>(p.GetInt("threshold")),
                                              p.GetBool("nonmax_suppression"),
                                              FastType(p.GetString("type")))) {}

  int TargetCount() const override { return n_features_; }

  void Detect(const cv::Mat& image, const cv::Mat& mask, int max_features,
              FeatureSet* out) override {
    detectors::DetectWith("fast", *fast_, nullptr, bucketing_, image, mask, max_features, out);
  }

 private:
  int n_features_;
  detectors::BucketingOptions bucketing_;
  cv::Ptr<cv::FastFeatureDetector> fast_;
};

const StereobenchParamSpec kParams[] = {
    SB_DETECTOR_COMMON_PARAMS(1000),
    IntParam("threshold", 20, 1, 255, "gray levels",
             "intensity difference between the centre and the circle"),
    BoolParam("nonmax_suppression", true, "keep only local maxima of the FAST score"),
    EnumParam("type", "9_16", "9_16,7_12,5_8", "contiguous pixels _ circle size"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::FastDetector, "fast", "1.0.0",
                            "FAST corners (no descriptors; use orb for FAST + binary descriptors)",
                            stereobench::kParams, SB_FLAG_NONE)
