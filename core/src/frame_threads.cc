#include "frame_threads.h"

#include "plugin_call.h"

#include <utility>

namespace stereobench {
namespace internal {

FramePrefetcher::FramePrefetcher(Source* source, std::string plugin, int depth)
    : source_(source), plugin_(std::move(plugin)), depth_(depth) {
  if (depth_ > 0) thread_ = std::thread([this] { Loop(); });
}

FramePrefetcher::~FramePrefetcher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

bool FramePrefetcher::Next(int64_t frame, SourceFrame* out, double* source_ms) {
  if (depth_ == 0) {
    const int64_t t0 = SteadyNowNs();
    const bool more = Guarded("source", plugin_, frame, [&] { return source_->Next(out); });
    *source_ms = MsSince(t0);
    return more;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return !queue_.empty(); });
  Item item = std::move(queue_.front());
  queue_.pop_front();
  lock.unlock();
  cv_.notify_all();
  if (item.error) std::rethrow_exception(item.error);
  *source_ms = item.source_ms;
  if (!item.more) return false;
  *out = std::move(item.frame);
  return true;
}

void FramePrefetcher::Loop() {
  for (int64_t n = 0;; ++n) {
    Item item;
    const int64_t t0 = SteadyNowNs();
    try {
      item.more = Guarded("source", plugin_, n, [&] { return source_->Next(&item.frame); });
    } catch (...) {
      item.error = std::current_exception();
    }
    item.source_ms = MsSince(t0);
    const bool last = !item.more || item.error;
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return stop_ || static_cast<int>(queue_.size()) < depth_; });
    if (stop_) return;
    queue_.push_back(std::move(item));
    lock.unlock();
    cv_.notify_all();
    if (last) return;
  }
}

RightDetection::RightDetection(Detector* detector, std::string plugin, bool threaded)
    : detector_(detector), plugin_(std::move(plugin)) {
  if (threaded) thread_ = std::thread([this] { Loop(); });
}

RightDetection::~RightDetection() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();  // after the job in flight, if any
}

void RightDetection::Start(const cv::Mat& image, int64_t frame) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    image_ = image;
    frame_ = frame;
    pending_ = true;
    done_ = false;
  }
  if (thread_.joinable()) cv_.notify_all();
}

void RightDetection::Finish(FeatureSet* out) {
  if (thread_.joinable()) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return done_; });
  } else {
    Run();
  }
  image_.release();
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  *out = std::move(result_);
  result_.clear();
}

void RightDetection::Run() {
  try {
    Guarded("detector", plugin_, frame_,
            [&] { detector_->Detect(image_, cv::Mat(), detector_->TargetCount(), &result_); });
  } catch (...) {
    error_ = std::current_exception();
  }
}

void RightDetection::Loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || pending_; });
    if (stop_) return;
    pending_ = false;
    // The processing thread leaves the job's fields alone until done_ is set.
    lock.unlock();
    Run();
    lock.lock();
    done_ = true;
    cv_.notify_all();
  }
}

}  // namespace internal
}  // namespace stereobench
