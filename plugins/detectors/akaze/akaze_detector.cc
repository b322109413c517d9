// Detector plugin `akaze`: OpenCV's AKAZE (nonlinear scale space, Fast Explicit Diffusion).
// Descriptors are binary M-LDB (Hamming) by default, or float KAZE (L2).
#include "plugins/common/feature2d_detector.h"
#include "stereobench/plugin.h"

#include <opencv2/features2d.hpp>

namespace stereobench {
namespace {

cv::AKAZE::DescriptorType AkazeDescriptor(const std::string& name) {
  if (name == "mldb_upright") return cv::AKAZE::DESCRIPTOR_MLDB_UPRIGHT;
  if (name == "kaze") return cv::AKAZE::DESCRIPTOR_KAZE;
  if (name == "kaze_upright") return cv::AKAZE::DESCRIPTOR_KAZE_UPRIGHT;
  return cv::AKAZE::DESCRIPTOR_MLDB;
}

cv::KAZE::DiffusivityType Diffusivity(const std::string& name) {
  if (name == "pm_g1") return cv::KAZE::DIFF_PM_G1;
  if (name == "weickert") return cv::KAZE::DIFF_WEICKERT;
  if (name == "charbonnier") return cv::KAZE::DIFF_CHARBONNIER;
  return cv::KAZE::DIFF_PM_G2;
}

class AkazeDetector : public Detector {
 public:
  AkazeDetector(const ParamValues& p, const HostServices& /*host*/)
      : n_features_(static_cast<int>(p.GetInt("n_features"))),
        bucketing_(detectors::BucketingOptions::FromParams(p)),
        akaze_(cv::AKAZE::create(AkazeDescriptor(p.GetString("descriptor_type")),
                                 static_cast<int>(p.GetInt("descriptor_size_bits")),
                                 static_cast<int>(p.GetInt("descriptor_channels")),
                                 static_cast<float>(p.GetDouble("threshold")),
                                 static_cast<int>(p.GetInt("n_octaves")),
                                 static_cast<int>(p.GetInt("n_octave_layers")),
                                 Diffusivity(p.GetString("diffusivity")))) {}

  int TargetCount() const override { return n_features_; }

  void Detect(const cv::Mat& image, const cv::Mat& mask, int max_features,
              FeatureSet* out) override {
    detectors::DetectWith("akaze", *akaze_, akaze_.get(), bucketing_, image, mask, max_features,
                          out);
  }

 private:
  int n_features_;
  detectors::BucketingOptions bucketing_;
  cv::Ptr<cv::AKAZE> akaze_;
};

const StereobenchParamSpec kParams[] = {
    SB_DETECTOR_COMMON_PARAMS(1000),
    DoubleParam("threshold", 0.001, 1e-6, 1.0, "",
                "detector response threshold (lower gives more features)"),
    IntParam("n_octaves", 4, 1, 8, "", "maximum octave evolution of the image"),
    IntParam("n_octave_layers", 4, 1, 8, "", "sublevels per scale level"),
    EnumParam("diffusivity", "pm_g2", "pm_g1,pm_g2,weickert,charbonnier",
              "conductivity function of the nonlinear diffusion"),
    EnumParam("descriptor_type", "mldb", "mldb,mldb_upright,kaze,kaze_upright",
              "mldb: binary (Hamming); kaze: 64 floats (L2); _upright: no orientation"),
    IntParam("descriptor_size_bits", 0, 0, 486, "bits", "M-LDB descriptor size, 0 = full"),
    IntParam("descriptor_channels", 3, 1, 3, "", "M-LDB channels (intensity, gradients)"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::AkazeDetector, "akaze", "1.0.0",
                            "AKAZE keypoints + M-LDB (binary) or KAZE (float) descriptors",
                            stereobench::kParams, SB_FLAG_PROVIDES_DESCRIPTORS)
