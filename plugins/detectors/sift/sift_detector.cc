// Detector plugin `sift`: OpenCV's SIFT (difference-of-Gaussians keypoints, 128-float
// descriptors compared with the L2 distance).
#include "plugins/common/feature2d_detector.h"
#include "stereobench/plugin.h"

#include <opencv2/features2d.hpp>

namespace stereobench {
namespace {

class SiftDetector : public Detector {
 public:
  SiftDetector(const ParamValues& p, const HostServices& /*host*/)
      : n_features_(static_cast<int>(p.GetInt("n_features"))),
        bucketing_(detectors::BucketingOptions::FromParams(p)),
        sift_(cv::SIFT::create(detectors::CandidateCount(n_features_, bucketing_),
                               static_cast<int>(p.GetInt("n_octave_layers")),
                               p.GetDouble("contrast_threshold"), p.GetDouble("edge_threshold"),
                               p.GetDouble("sigma_px"))) {}

  int TargetCount() const override { return n_features_; }

  void Detect(const cv::Mat& image, const cv::Mat& mask, int max_features,
              FeatureSet* out) override {
    detectors::DetectWith("sift", *sift_, sift_.get(), bucketing_, image, mask, max_features, out,
                          detectors::CandidateCount(n_features_, bucketing_));
  }

 private:
  int n_features_;
  detectors::BucketingOptions bucketing_;
  cv::Ptr<cv::SIFT> sift_;
};

const StereobenchParamSpec kParams[] = {
    SB_DETECTOR_COMMON_PARAMS(1000),
    IntParam("n_octave_layers", 3, 1, 10, "", "layers per octave (Lowe: 3)"),
    DoubleParam("contrast_threshold", 0.04, 0.0, 1.0, "",
                "rejects weak extrema in low-contrast regions"),
    DoubleParam("edge_threshold", 10.0, 1.0, 100.0, "",
                "rejects edge-like extrema (principal curvature ratio)"),
    DoubleParam("sigma_px", 1.6, 0.1, 10.0, "px", "Gaussian blur of the first octave"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::SiftDetector, "sift", "1.0.0",
                            "SIFT keypoints + 128-float descriptors", stereobench::kParams,
                            SB_FLAG_PROVIDES_DESCRIPTORS)
