// Detector plugin `orb`: OpenCV's ORB (oriented FAST keypoints over a scale pyramid, rotated
// BRIEF descriptors, 32-byte binary, compared with the Hamming distance).
//
// This is also the plugin for "FAST corners with a binary descriptor": ORB's keypoints are FAST
// corners; `score_type: fast` ranks them by the FAST score and `n_levels: 1` keeps one scale.
#include "plugins/common/feature2d_detector.h"
#include "stereobench/plugin.h"

#include <opencv2/features2d.hpp>

namespace stereobench {
namespace {

class OrbDetector : public Detector {
 public:
  OrbDetector(const ParamValues& p, const HostServices& /*host*/)
      : n_features_(static_cast<int>(p.GetInt("n_features"))),
        bucketing_(detectors::BucketingOptions::FromParams(p)) {
    const cv::ORB::ScoreType score =
        p.GetString("score_type") == "fast" ? cv::ORB::FAST_SCORE : cv::ORB::HARRIS_SCORE;
    orb_ = cv::ORB::create(
        detectors::CandidateCount(n_features_, bucketing_),
        static_cast<float>(p.GetDouble("scale_factor")), static_cast<int>(p.GetInt("n_levels")),
        static_cast<int>(p.GetInt("edge_threshold_px")),
        /*firstLevel=*/0, static_cast<int>(p.GetInt("wta_k")), score,
        static_cast<int>(p.GetInt("patch_size_px")), static_cast<int>(p.GetInt("fast_threshold")));
  }

  int TargetCount() const override { return n_features_; }

  void Detect(const cv::Mat& image, const cv::Mat& mask, int max_features,
              FeatureSet* out) override {
    detectors::DetectWith("orb", *orb_, orb_.get(), bucketing_, image, mask, max_features, out,
                          detectors::CandidateCount(n_features_, bucketing_));
  }

 private:
  int n_features_;
  detectors::BucketingOptions bucketing_;
  cv::Ptr<cv::ORB> orb_;
};

const StereobenchParamSpec kParams[] = {
    SB_DETECTOR_COMMON_PARAMS(1000),
    DoubleParam("scale_factor", 1.2, 1.01, 4.0, "", "pyramid decimation ratio between levels"),
    IntParam("n_levels", 8, 1, 16, "", "pyramid levels (1 = single scale)"),
    IntParam("edge_threshold_px", 31, 0, 200, "px",
             "border where no feature is detected; keep >= patch_size_px"),
    IntParam("patch_size_px", 31, 2, 200, "px", "patch of the oriented BRIEF descriptor"),
    IntParam("fast_threshold", 20, 1, 255, "gray levels", "FAST intensity threshold"),
    IntParam("wta_k", 2, 2, 4, "",
             "points per BRIEF comparison; 3 and 4 need NORM_HAMMING2, which the row_descriptor "
             "and descriptor plugins do not use: keep 2"),
    EnumParam("score_type", "harris", "harris,fast", "keypoint ranking score"),
};

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::OrbDetector, "orb", "1.0.0",
                            "ORB: oriented FAST keypoints + rotated BRIEF binary descriptors",
                            stereobench::kParams, SB_FLAG_PROVIDES_DESCRIPTORS)
