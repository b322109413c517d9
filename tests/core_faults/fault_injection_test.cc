// Fault injection between a source and the pipeline: each fault on constructed frames.
#include "stereobench/host/fault_injection.h"

#include "stereobench/error.h"
#include "stereobench/host/dataset_spec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace stereobench {
namespace {

SequenceInfo Info() {
  SequenceInfo info;
  info.calibration.rectified = {500, 500, 320, 240, 0.12, 640, 480};
  info.robot = RobotModel{0.1, 0.5, 1000};
  return info;
}

// Frame i: images filled with the value i, one encoder sample at its time with 100 ticks per
// frame on both wheels.
SourceFrame Frame(int i) {
  SourceFrame f;
  f.frame.index = i;
  f.frame.t_ns = i * 100'000'000LL;
  f.frame.left = cv::Mat(4, 4, CV_8UC1, cv::Scalar(i));
  f.frame.right = cv::Mat(4, 4, CV_8UC1, cv::Scalar(i));
  f.odometry.push_back({f.frame.t_ns, 100LL * i, 100LL * i});
  return f;
}

ParamValues Faults(const std::string& name, ParamValue value) {
  ParamValues p;
  p.Set(name, std::move(value));
  return p;
}

TEST(FaultInjection, NoFaultsChangesNothing) {
  FaultInjector faults(ParamValues{}, Info());
  EXPECT_FALSE(faults.active());
  EXPECT_EQ(faults.Describe(), "none");
  for (int i = 0; i < 5; ++i) {
    SourceFrame f = Frame(i);
    ASSERT_TRUE(faults.Apply(&f));
    EXPECT_EQ(f.odometry[0].left_ticks, 100 * i);
    EXPECT_EQ(f.frame.right.at<uint8_t>(0, 0), i);
    EXPECT_EQ(f.frame.calibration, &faults.calibration());
  }
}

TEST(FaultInjection, EncoderScaleLengthensEveryIncrement) {
  FaultInjector faults(Faults("encoder_scale", 0.05), Info());
  EXPECT_TRUE(faults.active());
  for (int i = 0; i < 5; ++i) {
    SourceFrame f = Frame(i);
    ASSERT_TRUE(faults.Apply(&f));
    EXPECT_EQ(f.odometry[0].left_ticks, 105 * i) << i;
    EXPECT_EQ(f.odometry[0].right_ticks, 105 * i) << i;
  }
}

TEST(FaultInjection, DroppedFramesHandTheirEncoderSamplesOn) {
  FaultInjector faults(Faults("frame_drop", 0.5), Info());
  int delivered = 0;
  size_t samples = 0;
  for (int i = 0; i < 200; ++i) {
    SourceFrame f = Frame(i);
    if (!faults.Apply(&f)) continue;
    ++delivered;
    samples += f.odometry.size();
    // The samples arrive in time order, the last one is this frame's.
    EXPECT_EQ(f.odometry.back().t_ns, f.frame.t_ns);
    for (size_t k = 1; k < f.odometry.size(); ++k) {
      EXPECT_LT(f.odometry[k - 1].t_ns, f.odometry[k].t_ns);
    }
  }
  EXPECT_EQ(delivered + faults.dropped_frames(), 200);
  EXPECT_GT(faults.dropped_frames(), 70);  // 100 expected; binomial sd 7
  EXPECT_LT(faults.dropped_frames(), 130);
  // Every sample reaches a delivered frame except those after the last delivered one.
  EXPECT_GE(samples + 10, 200u);
}

TEST(FaultInjection, DesynchronisedRightImageIsFramesOld) {
  FaultInjector faults(Faults("desync_frames", int64_t{2}), Info());
  for (int i = 0; i < 6; ++i) {
    SourceFrame f = Frame(i);
    ASSERT_TRUE(faults.Apply(&f));
    EXPECT_EQ(f.frame.left.at<uint8_t>(0, 0), i);
    EXPECT_EQ(f.frame.right.at<uint8_t>(0, 0), std::max(0, i - 2)) << i;
  }
}

TEST(FaultInjection, SlipEventsLoseLeftWheelTravel) {
  ParamValues p;
  p.Set("encoder_slip_rate_hz", 1000.0);     // every 0.1 s step slips
  p.Set("encoder_slip_m", 0.0628318530718);  // a tenth of a wheel turn = 100 ticks
  FaultInjector faults(p, Info());
  SourceFrame f0 = Frame(0), f1 = Frame(1);
  faults.Apply(&f0);
  faults.Apply(&f1);
  EXPECT_EQ(faults.slip_events(), 1);
  EXPECT_EQ(f1.odometry[0].left_ticks, 0);  // 100 counted, 100 slipped
  EXPECT_EQ(f1.odometry[0].right_ticks, 100);
}

TEST(FaultInjection, CalibrationPerturbation) {
  ParamValues p;
  p.Set("focal_scale", 0.02);
  p.Set("baseline_scale", -0.1);
  p.Set("mount_yaw_deg", 3.0);
  FaultInjector faults(p, Info());
  EXPECT_DOUBLE_EQ(faults.calibration().rectified.fx, 510);
  EXPECT_DOUBLE_EQ(faults.calibration().rectified.fy, 510);
  EXPECT_DOUBLE_EQ(faults.calibration().rectified.baseline_m, 0.108);
  const Eigen::AngleAxisd yaw(faults.calibration().robot_from_cam.linear());
  EXPECT_NEAR(yaw.angle() * 180 / M_PI, 3.0, 1e-9);
  EXPECT_NEAR(std::abs(yaw.axis().z()), 1.0, 1e-9);
}

TEST(FaultInjection, ImageNoiseHasTheRequestedSpread) {
  FaultInjector faults(Faults("image_noise_sigma", 8.0), Info());
  SourceFrame f;
  f.frame.left = cv::Mat(200, 200, CV_8UC1, cv::Scalar(128));
  f.frame.right = f.frame.left;  // shared buffer: the source's image must not be modified
  const cv::Mat original = f.frame.left;
  ASSERT_TRUE(faults.Apply(&f));
  cv::Scalar mean, sd;
  cv::meanStdDev(f.frame.left, mean, sd);
  EXPECT_NEAR(mean[0], 128, 0.5);
  EXPECT_NEAR(sd[0], 8, 0.4);
  EXPECT_EQ(original.at<uint8_t>(0, 0), 128);
}

// One source plugin with a `seed` parameter.
class OneSourceCatalog : public PluginCatalog {
 public:
  const StereobenchPluginInfo* Find(uint32_t kind, const std::string& name) const override {
    return kind == SB_KIND_SOURCE && name == "synthetic" ? &info_ : nullptr;
  }
  std::vector<const StereobenchPluginInfo*> OfKind(uint32_t kind) const override {
    return kind == SB_KIND_SOURCE ? std::vector<const StereobenchPluginInfo*>{&info_}
                                  : std::vector<const StereobenchPluginInfo*>{};
  }

 private:
  const StereobenchParamSpec params_[1] = {IntParam("seed", 1, 0, 100, "", "seed")};
  const StereobenchPluginInfo info_ = {sizeof(StereobenchPluginInfo),
                                       STEREOBENCH_ABI_VERSION,
                                       SB_KIND_SOURCE,
                                       1,
                                       0,
                                       "synthetic",
                                       "1",
                                       "",
                                       "",
                                       params_,
                                       1,
                                       nullptr,
                                       nullptr};
};

TEST(FaultInjection, DatasetSpecCarriesValidatedFaults) {
  OneSourceCatalog catalog;
  const DatasetSpec spec = ParseDatasetSpec(
      "synthetic:straight?fault.frame_drop=0.2&seed=3&fault.desync_frames=1", catalog);
  EXPECT_EQ(spec.params.GetInt("seed"), 3);
  EXPECT_DOUBLE_EQ(spec.faults.GetDouble("frame_drop"), 0.2);
  EXPECT_EQ(spec.faults.GetInt("desync_frames"), 1);
  EXPECT_EQ(CanonicalDatasetSpec(spec),
            "synthetic:straight?seed=3&fault.desync_frames=1&fault.frame_drop=0.2");
  try {
    ParseDatasetSpec("synthetic:straight?fault.frame_drop=2&fault.framedrop=0.1", catalog);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("fault.frame_drop: expected a number in [0, 0.99], got '2'"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("fault.framedrop: unknown fault"), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean 'frame_drop'?"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace stereobench
