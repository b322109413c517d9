// Fault injection on any source, for robustness studies and tests. Faults are given in a dataset
// spec as `fault.NAME=value` query keys, next to the source's own parameters:
//
//   synthetic:straight?seed=1&fault.encoder_scale=0.05&fault.frame_drop=0.1
//
// so that an experiment can list injected variants of a sequence as sequences of their own. The
// host applies them between the source and the pipeline; the manifest records them.
#ifndef STEREOBENCH_HOST_FAULT_INJECTION_H_
#define STEREOBENCH_HOST_FAULT_INJECTION_H_

#include "stereobench/interfaces.h"
#include "stereobench/params.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <deque>
#include <random>
#include <string>
#include <vector>

namespace stereobench {

// The declared fault parameters (names without the "fault." prefix).
const std::vector<StereobenchParamSpec>& FaultParamSpecs();

class FaultInjector {
 public:
  // `faults` holds the given fault values (missing ones take their defaults: no fault).
  FaultInjector(const ParamValues& faults, const SequenceInfo& info);

  // True when any fault is switched on.
  bool active() const { return active_; }
  // The calibration the pipeline sees: the source's, with focal length, baseline and mounting
  // perturbed.
  const StereoCalibration& calibration() const { return calibration_; }
  // Applies the per-frame faults in place. Returns false when the frame is dropped; its encoder
  // samples then go to the next delivered frame.
  bool Apply(SourceFrame* frame);

  int64_t dropped_frames() const { return dropped_frames_; }
  int64_t slip_events() const { return slip_events_; }
  int64_t dropped_increments() const { return dropped_increments_; }
  // "encoder_scale=0.05, frame_drop=0.1" (the faults switched on), or "none".
  std::string Describe() const;

 private:
  void ApplyEncoders(std::vector<WheelOdometrySample>* samples);

  ParamValues values_;
  bool active_ = false;
  std::optional<RobotModel> robot_;
  StereoCalibration calibration_;
  std::mt19937_64 rng_;
  double encoder_scale_, encoder_slip_rate_hz_, encoder_slip_m_, encoder_drop_, frame_drop_,
      image_noise_sigma_;
  int desync_frames_;
  // Encoder state: the last raw sample seen and the faulty cumulative ticks delivered.
  bool have_raw_ = false;
  WheelOdometrySample last_raw_;
  int64_t out_left_ = 0, out_right_ = 0;
  std::vector<WheelOdometrySample> carried_;  // samples of dropped frames
  std::deque<cv::Mat> right_history_;         // for the left/right desynchronisation
  int64_t dropped_frames_ = 0, slip_events_ = 0, dropped_increments_ = 0;
};

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_FAULT_INJECTION_H_
