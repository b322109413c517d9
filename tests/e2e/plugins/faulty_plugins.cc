// Test-only plugins with numerical faults. SB_FAULTY_ESTIMATOR builds `test_nan_estimator`,
// which claims a valid estimate every frame but gives a NaN pose on frames 1, 4, 7, ..., a
// singular (zero) covariance on frames 2, 5, 8, ... and an infinite covariance on the others.
// Otherwise it builds `test_nan_fusion`, whose pose is NaN on frame 3 and the identity elsewhere.
#include "stereobench/plugin.h"

#include <limits>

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
const StereobenchParamSpec kParams[] = {
    stereobench::IntParam("unused", 0, 0, 1, "", "no effect")};
}  // namespace
STEREOBENCH_REGISTER_PLUGIN(NanEstimator, "test_nan_estimator", "0.0.1",
                            "estimator with numerical faults (tests only)", kParams, SB_FLAG_NONE)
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
const StereobenchParamSpec kParams[] = {
    stereobench::IntParam("unused", 0, 0, 1, "", "no effect")};
}  // namespace
STEREOBENCH_REGISTER_PLUGIN(NanFusion, "test_nan_fusion", "0.0.1",
                            "fusion with a NaN pose on frame 3 (tests only)", kParams, SB_FLAG_NONE)
#endif
