#include "stereobench/host/fault_injection.h"

#include <Eigen/Geometry>

#include <cmath>

namespace stereobench {

const std::vector<StereobenchParamSpec>& FaultParamSpecs() {
  static const std::vector<StereobenchParamSpec> specs = {
      DoubleParam("encoder_scale", 0, -0.5, 0.5, "",
                  "relative error of both wheels' increments (0.05 = 5 % too long)"),
      DoubleParam("encoder_slip_rate_hz", 0, 0, 100, "1/s",
                  "sudden slip events per second: the left wheel loses encoder_slip_m"),
      DoubleParam("encoder_slip_m", 0.05, 0, 10, "m", "wheel travel lost in one slip event"),
      DoubleParam("encoder_drop", 0, 0, 1, "", "fraction of encoder increments lost (not counted)"),
      DoubleParam("frame_drop", 0, 0, 0.99, "", "fraction of stereo frames dropped"),
      IntParam("desync_frames", 0, 0, 100, "frames", "right image delayed by this many frames"),
      DoubleParam("focal_scale", 0, -0.5, 0.5, "",
                  "relative error of fx and fy in the calibration the pipeline sees"),
      DoubleParam("baseline_scale", 0, -0.5, 0.5, "", "relative error of the baseline"),
      DoubleParam("mount_yaw_deg", 0, -45, 45, "deg",
                  "error of the camera's mounting yaw in robot_from_cam"),
      DoubleParam("image_noise_sigma", 0, 0, 100, "gray levels",
                  "Gaussian noise added to both images"),
      IntParam("seed", 1, 0, 2147483647, "", "seed of the injected faults"),
  };
  return specs;
}

FaultInjector::FaultInjector(const ParamValues& faults, const SequenceInfo& info)
    : robot_(info.robot), calibration_(info.calibration) {
  const std::vector<StereobenchParamSpec>& specs = FaultParamSpecs();
  values_ = ParamValues::Defaults(specs.data(), static_cast<uint32_t>(specs.size()));
  for (const auto& [name, value] : faults.values()) values_.Set(name, value);
  encoder_scale_ = values_.GetDouble("encoder_scale");
  encoder_slip_rate_hz_ = values_.GetDouble("encoder_slip_rate_hz");
  encoder_slip_m_ = values_.GetDouble("encoder_slip_m");
  encoder_drop_ = values_.GetDouble("encoder_drop");
  frame_drop_ = values_.GetDouble("frame_drop");
  desync_frames_ = static_cast<int>(values_.GetInt("desync_frames"));
  image_noise_sigma_ = values_.GetDouble("image_noise_sigma");
  rng_.seed(static_cast<uint64_t>(values_.GetInt("seed")));

  PinholeStereo& r = calibration_.rectified;
  r.fx *= 1.0 + values_.GetDouble("focal_scale");
  r.fy *= 1.0 + values_.GetDouble("focal_scale");
  r.baseline_m *= 1.0 + values_.GetDouble("baseline_scale");
  const double yaw = values_.GetDouble("mount_yaw_deg") * M_PI / 180.0;
  calibration_.robot_from_cam.linear() =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      calibration_.robot_from_cam.linear();
  for (const StereobenchParamSpec& s : specs) {
    if (std::string(s.name) != "seed" && std::string(s.name) != "encoder_slip_m" &&
        values_.GetDouble(s.name) != s.default_number) {
      active_ = true;
    }
  }
}

std::string FaultInjector::Describe() const {
  std::string out;
  for (const StereobenchParamSpec& s : FaultParamSpecs()) {
    const std::string name = s.name;
    if (name == "seed" || values_.GetDouble(name) == s.default_number) continue;
    out += (out.empty() ? "" : ", ") + name + "=" + FormatParamValue(values_.values().at(name));
  }
  return out.empty() ? "none" : out + ", seed=" + std::to_string(values_.GetInt("seed"));
}

void FaultInjector::ApplyEncoders(std::vector<WheelOdometrySample>* samples) {
  const bool encoder_faults = encoder_scale_ != 0 || encoder_slip_rate_hz_ > 0 || encoder_drop_ > 0;
  if (!encoder_faults) return;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double slip_ticks =
      robot_ ? encoder_slip_m_ / (2 * M_PI * robot_->wheel_radius_m) * robot_->ticks_per_rev : 0;
  for (WheelOdometrySample& s : *samples) {
    if (!have_raw_) {
      have_raw_ = true;
      last_raw_ = s;
      out_left_ = s.left_ticks;
      out_right_ = s.right_ticks;
      continue;
    }
    double d_left = static_cast<double>(s.left_ticks - last_raw_.left_ticks) * (1 + encoder_scale_);
    double d_right =
        static_cast<double>(s.right_ticks - last_raw_.right_ticks) * (1 + encoder_scale_);
    const double dt_s = (s.t_ns - last_raw_.t_ns) * 1e-9;
    last_raw_ = s;
    if (encoder_drop_ > 0 && uniform(rng_) < encoder_drop_) {
      d_left = d_right = 0;
      ++dropped_increments_;
    }
    if (encoder_slip_rate_hz_ > 0 && uniform(rng_) < encoder_slip_rate_hz_ * dt_s) {
      d_left -= std::copysign(slip_ticks, d_left == 0 ? 1.0 : d_left);
      ++slip_events_;
    }
    out_left_ += std::llround(d_left);
    out_right_ += std::llround(d_right);
    s.left_ticks = out_left_;
    s.right_ticks = out_right_;
  }
}

bool FaultInjector::Apply(SourceFrame* frame) {
  frame->frame.calibration = &calibration_;
  if (!active_) return true;
  ApplyEncoders(&frame->odometry);
  if (desync_frames_ > 0 && !frame->frame.right.empty()) {
    right_history_.push_back(frame->frame.right);
    if (static_cast<int>(right_history_.size()) > desync_frames_ + 1) right_history_.pop_front();
    frame->frame.right = right_history_.front();
  }
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  if (frame_drop_ > 0 && uniform(rng_) < frame_drop_) {
    carried_.insert(carried_.end(), frame->odometry.begin(), frame->odometry.end());
    ++dropped_frames_;
    return false;
  }
  if (!carried_.empty()) {
    frame->odometry.insert(frame->odometry.begin(), carried_.begin(), carried_.end());
    carried_.clear();
  }
  if (image_noise_sigma_ > 0) {
    cv::RNG noise(rng_());
    for (cv::Mat* image : {&frame->frame.left, &frame->frame.right}) {
      if (image->empty()) continue;
      cv::Mat n(image->size(), CV_16SC1);
      noise.fill(n, cv::RNG::NORMAL, 0, image_noise_sigma_);
      cv::Mat noisy;
      cv::add(*image, n, noisy, cv::noArray(), CV_8UC1);  // saturating, into a new buffer
      *image = noisy;
    }
  }
  return true;
}

}  // namespace stereobench
