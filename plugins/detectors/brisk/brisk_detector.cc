// Detector plugin `brisk`: OpenCV's BRISK (AGAST corners over scale space, 64-byte binary
// descriptors compared with the Hamming distance).
#include "plugins/common/feature2d_detector.h"
#include "stereobench/plugin.h"

#include <opencv2/features2d.hpp>

namespace stereobench {
namespace {

class BriskDetector : public Detector {
 public:
  BriskDetector(const ParamValues& p, const HostServices& /*host*/)
      : n_features_(static_cast<int>(p.GetInt("n_features"))),
        bucketing_(detectors::BucketingOptions::FromParams(p)),
        brisk_(cv::BRISK::create(static_cast<int>(p.GetInt("threshold")),
                                 static_cast<int>(p.GetInt("n_octaves")),
                                 static_cast<float>(p.GetDouble("pattern_scale")))) {}

  int TargetCount() const override { return n_features_; }

  void Detect(const cv::Mat& image, const cv::Mat& mask, int max_features,
              FeatureSet* out) override {
    detectors::DetectWith("brisk", *brisk_, brisk_.get(), bucketing_, image, mask, max_features,
                          out);
  }

 private:
  int n_features_;
  detectors::BucketingOptions bucketing_;
  cv::Ptr<cv::BRISK> brisk_;
};

const StereobenchParamSpec kParams[] = {
    SB_DETECTOR_COMMON_PARAMS(1000),
    IntParam("threshold", 30, 1, 255, "gray levels", "AGAST detection threshold"),
    IntParam("n_octaves", 3, 0, 8, "", "detection octaves (0 = single scale)"),
    DoubleParam("pattern_scale", 1.0, 0.1, 10.0, "", "scale of the sampling pattern"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::BriskDetector, "brisk", "1.0.0",
                            "BRISK keypoints + 64-byte binary descriptors", stereobench::kParams,
                            SB_FLAG_PROVIDES_DESCRIPTORS)
