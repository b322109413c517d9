// What the sources that replay a list of stereo image files (kitti, euroc) share: the frame list,
// on_error (fail | skip) handling, frame numbering, and handing each frame the wheel odometry
// samples up to its time. The source reads its own index files and says how one frame's images
// are loaded (decoded, checked, rectified); FileSequence does the rest of Source::Next.
//
// No prefetch here: the host runs Source::Next on a prefetch thread of its own (run/bench
// --prefetch N), so a source decoding ahead as well would only add a thread whose waits the host
// would time as decoding. The two images of one frame are decoded on two threads
// (LoadPairInParallel), which shortens a frame's decode and so the host's prefetch too.
#ifndef STEREOBENCH_DATASETS_FILE_SEQUENCE_H_
#define STEREOBENCH_DATASETS_FILE_SEQUENCE_H_

#include "stereobench/host_services.h"
#include "stereobench/interfaces.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace stereobench {
namespace datasets {

class FileSequence {
 public:
  struct Frame {
    int64_t t_ns = 0;
    std::string left_path;  // for messages: a frame whose loading throws is named by it
    std::string right_path;
    std::optional<Eigen::Isometry3d> world_from_robot_gt;
  };
  // Loads the images of frames()[index] into left and right; returns false with `reason` (a
  // message naming the file) when the frame cannot be used. May throw: the exception's text, after
  // the left image's path, becomes the reason.
  using LoadFn =
      std::function<bool(size_t index, cv::Mat* left, cv::Mat* right, std::string* reason)>;

  // `source` names the source in warnings ("kitti: skipping frame: ..."); `skip_errors` is
  // on_error: skip.
  FileSequence(std::string source, bool skip_errors, HostServices host)
      : source_(std::move(source)), skip_errors_(skip_errors), host_(std::move(host)) {}

  // Forgets every frame, sample and skipped frame (the start of Source::Open).
  void Clear();
  // A frame that cannot be used: throws Error(kInput, message), or with on_error: skip warns and
  // records it in skipped().
  void Problem(const std::string& message);
  // The frames, in delivery order, and the odometry samples (t_ns increasing) to hand out.
  void SetFrames(std::vector<Frame> frames);
  void SetOdometry(std::vector<WheelOdometrySample> samples);

  const std::vector<Frame>& frames() const { return frames_; }
  std::vector<Frame>* mutable_frames() { return &frames_; }
  const std::vector<std::string>& skipped() const { return skipped_; }
  bool skip_errors() const { return skip_errors_; }

  // Source::Next: loads the next frame with `load`; a frame it refuses goes to Problem (thrown or
  // skipped). Fills `out` (index counts the delivered frames from 0, calibration points at
  // `calibration`, odometry holds the samples with t_ns in (previous delivered frame's t_ns, this
  // frame's t_ns], the first frame every sample up to its time). False at the end.
  bool Next(const LoadFn& load, const StereoCalibration* calibration, SourceFrame* out);

 private:
  std::string source_;
  bool skip_errors_;
  HostServices host_;
  std::vector<Frame> frames_;
  size_t next_frame_ = 0;
  int64_t delivered_ = 0;
  std::vector<WheelOdometrySample> odometry_;
  size_t next_sample_ = 0;
  std::vector<std::string> skipped_;
};

// Runs load(1, right, ...) on another thread and load(0, left, ...) on this one; true when both
// succeed, else false with the left image's reason first. An exception of either is rethrown
// (the left one's first) once both have finished.
bool LoadPairInParallel(
    const std::function<bool(int camera, cv::Mat* image, std::string* reason)>& load, cv::Mat* left,
    cv::Mat* right, std::string* reason);

}  // namespace datasets
}  // namespace stereobench

#endif  // STEREOBENCH_DATASETS_FILE_SEQUENCE_H_
