// Detector `example_harris`: Harris corners (OpenCV's goodFeaturesToTrack with the Harris
// measure), the example of a plugin built outside the stereobench tree (CMakeLists.txt beside
// this file). It includes the installed API headers only.
#include <opencv2/imgproc.hpp>

#include <stereobench/error.h>
#include <stereobench/plugin.h>
#include <string>
#include <vector>

namespace example {

class ExampleHarris : public stereobench::Detector {
 public:
  ExampleHarris(const stereobench::ParamValues& p, const stereobench::HostServices& /*host*/)
      : max_features_(static_cast<int>(p.GetInt("max_features"))),
        quality_level_(p.GetDouble("quality_level")),
        min_distance_px_(p.GetDouble("min_distance_px")),
        harris_k_(p.GetDouble("harris_k")) {}

  int TargetCount() const override { return max_features_; }

  void Detect(const cv::Mat& image, const cv::Mat& mask, int max_features,
              stereobench::FeatureSet* out) override {
    if (image.empty() || image.type() != CV_8UC1) {
      throw stereobench::Error(stereobench::ErrorCode::kInput,
                               "example_harris: expected a non-empty CV_8UC1 image, got type " +
                                   std::to_string(image.type()));
    }
    if (max_features <= 0) return;
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(image, corners, max_features, quality_level_, min_distance_px_, mask,
                            /*blockSize=*/3, /*useHarrisDetector=*/true, harris_k_);
    // Strongest first (goodFeaturesToTrack's order); the response only ranks them.
    for (size_t i = 0; i < corners.size(); ++i) {
      stereobench::Feature f;
      f.left = corners[i];
      f.response = static_cast<float>(corners.size() - i);
      f.origin = stereobench::FeatureOrigin::kDetected;
      out->features.push_back(f);
    }
  }

 private:
  int max_features_;
  double quality_level_;
  double min_distance_px_;
  double harris_k_;
};

const StereobenchParamSpec kParams[] = {
    stereobench::IntParam("max_features", 400, 1, 100000, "", "features kept per frame"),
    stereobench::DoubleParam("quality_level", 0.01, 1e-6, 1.0, "",
                             "weakest corner kept, relative to the strongest"),
    stereobench::DoubleParam("min_distance_px", 10.0, 0.0, 1000.0, "px",
                             "smallest distance between two corners"),
    stereobench::DoubleParam("harris_k", 0.04, 0.0, 0.25, "", "Harris detector free parameter"),
};

}  // namespace example

STEREOBENCH_REGISTER_PLUGIN(example::ExampleHarris, "example_harris", "1.0.0",
                            "Harris corners (the out-of-tree plugin example)", example::kParams,
                            SB_FLAG_NONE)
