// Stereo capture for the `live` source: two cv::VideoCapture streams (or one side-by-side stream)
// read on their own threads, left and right paired by arrival time, and a one-pair slot where the
// newest pair wins when the pipeline is slower than the camera.
#ifndef STEREOBENCH_PLUGINS_SOURCES_LIVE_CAMERA_CAPTURE_H_
#define STEREOBENCH_PLUGINS_SOURCES_LIVE_CAMERA_CAPTURE_H_

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace stereobench {
namespace live {

// The camera part of a live spec (the location of `live:LOCATION`):
//   left=/dev/video0,right=/dev/video1     two devices (or files, patterns, URLs)
//   sbs=/dev/video0                        one stream, left half | right half
// Each name is anything cv::VideoCapture opens: a V4L2 device path or index ("0"), a video file,
// an image sequence pattern (frames/left_%06d.png), a stream URL (rtsp://...).
struct CameraSpec {
  bool side_by_side = false;
  std::string left;   // the side-by-side stream when side_by_side
  std::string right;  // empty when side_by_side
};

// Throws Error(kConfig) naming the spec and the expected forms.
CameraSpec ParseCameraSpec(const std::string& text);

// True for what delivers frames at its own pace (devices, network streams); false for files and
// image sequences, which the capture paces itself (or not, in replay mode).
bool IsLiveStream(const std::string& name);

// One captured stereo pair (raw: before gray conversion and rectification).
struct RawPair {
  int64_t t_ns = 0;      // host monotonic clock at arrival of the left image
  int64_t sequence = 0;  // 0-based number of the pair among all captured pairs
  cv::Mat left;          // the whole frame when side by side
  cv::Mat right;         // empty when side by side
};

// Pairs left and right images of two free-running cameras by time stamp: a pair is the newest
// (left, right) whose stamps differ by at most max_skew_ns; images older than an emitted pair, and
// images pushed out of the small per-side buffers, are discarded unpaired.
class StereoPairer {
 public:
  explicit StereoPairer(int64_t max_skew_ns, size_t max_buffered = 4)
      : max_skew_ns_(max_skew_ns), max_buffered_(max_buffered) {}

  // Adds an image of side 0 (left) or 1 (right); returns true and fills `out` (t_ns = the left
  // stamp) when it completes a pair.
  bool Push(int side, int64_t t_ns, cv::Mat image, RawPair* out);
  int64_t unpaired() const { return unpaired_; }

 private:
  struct Stamped {
    int64_t t_ns;
    cv::Mat image;
  };
  int64_t max_skew_ns_;
  size_t max_buffered_;
  std::deque<Stamped> side_[2];
  int64_t unpaired_ = 0;
};

struct CaptureOptions {
  CameraSpec camera;
  int width_px = 0;        // requested from devices; 0 = the device's default
  int height_px = 0;       // requested from devices; 0 = the device's default
  double fps = 0.0;        // Hz: requested from devices, pacing rate of files; 0 = own rate
  double exposure = -1.0;  // CAP_PROP_EXPOSURE (driver units); < 0 = leave as is
  int64_t max_skew_ns = 10'000'000;  // two devices: largest left/right stamp difference of a pair
  // Files: true paces them at their frame rate (newest wins, pairs may be dropped); false
  // delivers every pair, the capture thread waiting for the consumer (replay).
  bool realtime = true;
  int64_t (*now_ns)() = nullptr;  // the clock that stamps frames (host monotonic)
};

struct CaptureStats {
  int64_t captured = 0;      // pairs formed
  int64_t dropped = 0;       // pairs overwritten in the slot before the consumer took them
  int64_t unpaired = 0;      // images discarded without a partner (two devices)
  int64_t delivered = 0;     // pairs handed to the consumer
  double capture_fps = 0.0;  // pairs formed per second since the first one
};

// Opens the streams and runs the capture threads. Construct, then Take() pairs until it returns
// kEnd; Stop() (or the destructor) joins the threads.
class StereoCapture {
 public:
  enum class Result { kPair, kEnd, kTimeout };

  // Opens every stream and applies the settings; throws Error(kInput) naming a stream that does
  // not open. Threads start at once.
  explicit StereoCapture(const CaptureOptions& options);
  ~StereoCapture();
  StereoCapture(const StereoCapture&) = delete;
  StereoCapture& operator=(const StereoCapture&) = delete;

  // Waits up to timeout_ms for a pair and moves the newest one into `out`. kEnd once the streams
  // have ended and the last pair was taken.
  Result Take(int timeout_ms, RawPair* out);
  void Stop();
  CaptureStats stats() const;

  // The frame rate the pacing of files uses (0 for live streams).
  double pacing_fps() const { return pacing_fps_; }
  bool live() const { return live_; }
  // Error text of a stream that failed while running (empty when none).
  std::string failure() const;

 private:
  void FileLoop();
  void DeviceLoop(int side);
  // Hands a pair to the slot: newest wins (live) or wait for the consumer (replay).
  void Publish(RawPair pair, bool wait_for_consumer);
  void MarkEnded(const std::string& failure);

  CaptureOptions options_;
  bool live_ = false;
  double pacing_fps_ = 0.0;
  std::vector<cv::VideoCapture> captures_;
  std::vector<std::thread> threads_;

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool slot_full_ = false;
  RawPair slot_;
  bool ended_ = false;
  int ended_threads_ = 0;
  std::string failure_;
  std::atomic<bool> stop_{false};
  StereoPairer pairer_;
  int64_t last_t_ns_ = 0;
  int64_t first_t_ns_ = -1;
  CaptureStats stats_;
};

}  // namespace live
}  // namespace stereobench

#endif  // STEREOBENCH_PLUGINS_SOURCES_LIVE_CAMERA_CAPTURE_H_
