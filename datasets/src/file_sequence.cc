#include "stereobench/datasets/file_sequence.h"

#include "stereobench/error.h"

#include <exception>
#include <future>
#include <utility>

namespace stereobench {
namespace datasets {

void FileSequence::Clear() {
  frames_.clear();
  next_frame_ = 0;
  delivered_ = 0;
  odometry_.clear();
  next_sample_ = 0;
  skipped_.clear();
}

void FileSequence::Problem(const std::string& message) {
  if (!skip_errors_) throw Error(ErrorCode::kInput, message);
  host_.Warn(source_ + ": skipping frame: " + message);
  skipped_.push_back(message);
}

void FileSequence::SetFrames(std::vector<Frame> frames) {
  frames_ = std::move(frames);
  next_frame_ = 0;
  delivered_ = 0;
}

void FileSequence::SetOdometry(std::vector<WheelOdometrySample> samples) {
  odometry_ = std::move(samples);
  next_sample_ = 0;
}

bool FileSequence::Next(const LoadFn& load, const StereoCalibration* calibration,
                        SourceFrame* out) {
  while (next_frame_ < frames_.size()) {
    const size_t index = next_frame_++;
    const Frame& f = frames_[index];
    cv::Mat left, right;
    std::string reason;
    bool ok = false;
    try {
      ok = load(index, &left, &right, &reason);
    } catch (const std::exception& e) {
      ok = false;
      reason = f.left_path + ": " + e.what();
    }
    if (!ok) {
      Problem(reason);
      continue;
    }
    out->frame.index = delivered_++;
    out->frame.t_ns = f.t_ns;
    out->frame.left = left;
    out->frame.right = right;
    out->frame.calibration = calibration;
    out->world_from_robot_gt = f.world_from_robot_gt;
    // Samples up to this frame's time: those of frames skipped on the way belong here too.
    out->odometry.clear();
    while (next_sample_ < odometry_.size() && odometry_[next_sample_].t_ns <= f.t_ns) {
      out->odometry.push_back(odometry_[next_sample_++]);
    }
    return true;
  }
  return false;
}

bool LoadPairInParallel(
    const std::function<bool(int camera, cv::Mat* image, std::string* reason)>& load, cv::Mat* left,
    cv::Mat* right, std::string* reason) {
  std::string right_reason;
  std::future<bool> right_ok =
      std::async(std::launch::async, [&] { return load(1, right, &right_reason); });
  bool left_ok = false;
  std::exception_ptr left_error;
  try {
    left_ok = load(0, left, reason);
  } catch (...) {
    left_error = std::current_exception();
  }
  if (left_error) {
    right_ok.wait();  // the right image's thread writes into *right and right_reason
    std::rethrow_exception(left_error);
  }
  const bool right_done = right_ok.get();  // rethrows the right image's exception
  if (left_ok && !right_done) *reason = right_reason;
  return left_ok && right_done;
}

}  // namespace datasets
}  // namespace stereobench
