// Internal to the core library: the runner's two helper threads. Which plugin method runs on
// which thread is part of the plugin contract (interfaces.h, "Threads").
#ifndef STEREOBENCH_CORE_SRC_FRAME_THREADS_H_
#define STEREOBENCH_CORE_SRC_FRAME_THREADS_H_

#include "stereobench/interfaces.h"

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <mutex>
#include <string>
#include <thread>

namespace stereobench {
namespace internal {

// Reads frames from the source on a thread of its own, at most `depth` frames ahead, so that
// image decoding overlaps processing: a run's time per frame approaches the larger of decode and
// process rather than their sum. With depth 0 frames are read on the caller's thread. Every
// Source::Next call is made from one thread (the prefetch thread, or the caller's with depth 0),
// never concurrently with another Next.
class FramePrefetcher {
 public:
  FramePrefetcher(Source* source, std::string plugin, int depth);
  ~FramePrefetcher();
  // The next frame; false at the end. `source_ms` is the time the source took to produce it
  // (decode). Rethrows the source's error (Guarded) of that frame.
  bool Next(int64_t frame, SourceFrame* out, double* source_ms);

 private:
  struct Item {
    bool more = false;
    SourceFrame frame;
    double source_ms = 0;
    std::exception_ptr error;
  };
  void Loop();

  Source* source_;
  std::string plugin_;
  int depth_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Item> queue_;
  bool stop_ = false;
  std::thread thread_;
};

// The right image's detection, for stereo matchers that need right features. With a thread, it
// runs with a detector instance of its own while the processing thread detects and tracks in the
// left image: the two detections are independent, and for ORB on KITTI 06 each is half of
// kim-proposed's 16 ms detect stage. Without, Finish() detects on the calling thread. One frame at
// a time: Start(), then Finish() before the next Start().
class RightDetection {
 public:
  RightDetection(Detector* detector, std::string plugin, bool threaded);
  ~RightDetection();
  void Start(const cv::Mat& image, int64_t frame);
  // The detections of the image given to Start(); rethrows the detector's error.
  void Finish(FeatureSet* out);

 private:
  void Run();
  void Loop();

  Detector* detector_;
  std::string plugin_;
  std::mutex mutex_;
  std::condition_variable cv_;
  cv::Mat image_;
  int64_t frame_ = 0;
  bool pending_ = false, done_ = false, stop_ = false;
  FeatureSet result_;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace internal
}  // namespace stereobench

#endif  // STEREOBENCH_CORE_SRC_FRAME_THREADS_H_
