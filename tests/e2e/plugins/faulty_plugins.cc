// Test-only plugins with faults. SB_FAULTY_ESTIMATOR builds `test_nan_estimator`, which claims
// a valid estimate every frame but gives a NaN pose on frames 1, 4, 7, ..., a singular (zero)
// covariance on frames 2, 5, 8, ... and an infinite covariance on the others.
// SB_FAULTY_DETECTOR builds `test_faulty_detector`: a grid of corners, and one instance of it (by
// creation order in the process, so that the right image's detector can be picked) throws or
// hangs at a chosen call. Otherwise it builds `test_nan_fusion`, whose pose is NaN on frame 3 and
// the identity elsewhere.
#include "stereobench/plugin.h"

#include <atomic>
#include <limits>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

#ifdef SB_FAULTY_ESTIMATOR
class NanEstimator : public stereobench::Estimator {
 public:
  NanEstimator(const stereobench::ParamValues&, const stereobench::HostServices&) {}
  stereobench::MotionEstimate Estimate(const stereobench::EstimatorInput&) override {
    stereobench::MotionEstimate m;
    m.valid = true;
    m.used = m.inliers = 10;
    m.has_covariance = true;
    switch (frame_++ % 3) {
      case 1:
        m.cam_prev_from_cam_cur.translation().x() = kNan;
        break;
      case 2:
        m.covariance.setZero();
        break;
      default:
        m.covariance(0, 0) = std::numeric_limits<double>::infinity();
    }
    return m;
  }

 private:
  int frame_ = 0;
};
const StereobenchParamSpec kParams[] = {stereobench::IntParam("unused", 0, 0, 1, "", "no effect")};
}  // namespace
STEREOBENCH_REGISTER_PLUGIN(NanEstimator, "test_nan_estimator", "0.0.1",
                            "estimator with numerical faults (tests only)", kParams, SB_FLAG_NONE)
#elif defined(SB_FAULTY_DETECTOR)
std::atomic<int> instances{0};

class FaultyDetector : public stereobench::Detector {
 public:
  FaultyDetector(const stereobench::ParamValues& p, const stereobench::HostServices&)
      : instance_(++instances),
        fail_(p.GetString("fail")),
        fail_instance_(p.GetInt("fail_instance")),
        at_call_(p.GetInt("at_call")) {}
  int TargetCount() const override { return 40; }
  void Detect(const cv::Mat& image, const cv::Mat&, int, stereobench::FeatureSet* out) override {
    if (instance_ == fail_instance_ && calls_ == at_call_) {
      if (fail_ == "throw")
        throw std::runtime_error("thrown on purpose by instance " + std::to_string(instance_));
      if (fail_ == "sleep") {
        for (int i = 0; i < 600; ++i) ::sleep(1);  // far past any test's --frame-timeout
      }
    }
    ++calls_;
    for (int y = 40; y + 40 < image.rows; y += 80) {
      for (int x = 40; x + 40 < image.cols; x += 80) {
        stereobench::Feature f;
        f.left = cv::Point2f(static_cast<float>(x), static_cast<float>(y));
        out->features.push_back(f);
      }
    }
  }

 private:
  int instance_;
  std::string fail_;
  int64_t fail_instance_, at_call_;
  int64_t calls_ = 0;
};
const StereobenchParamSpec kParams[] = {
    stereobench::EnumParam("fail", "none", "none,throw,sleep", "what happens at at_call"),
    stereobench::IntParam("fail_instance", 1, 1, 100, "",
                          "which instance fails, by creation order in the process (1 = first)"),
    stereobench::IntParam("at_call", 0, 0, 1000000, "", "0-based call of Detect that fails"),
};
}  // namespace
STEREOBENCH_REGISTER_PLUGIN(FaultyDetector, "test_faulty_detector", "0.0.1",
                            "detector that throws or hangs (tests only)", kParams, SB_FLAG_NONE)
#else
class NanFusion : public stereobench::Fusion {
 public:
  NanFusion(const stereobench::ParamValues&, const stereobench::HostServices&) {}
  stereobench::FusionOutput Update(const stereobench::FusionInput&) override {
    stereobench::FusionOutput out;
    if (frame_++ == 3) out.world_from_robot.translation().y() = kNan;
    return out;
  }

 private:
  int frame_ = 0;
};
const StereobenchParamSpec kParams[] = {stereobench::IntParam("unused", 0, 0, 1, "", "no effect")};
}  // namespace
STEREOBENCH_REGISTER_PLUGIN(NanFusion, "test_nan_fusion", "0.0.1",
                            "fusion with a NaN pose on frame 3 (tests only)", kParams, SB_FLAG_NONE)
#endif
