#include "camera_capture.h"

#include "stereobench/error.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>

namespace stereobench {
namespace live {
namespace {

bool AllDigits(const std::string& s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// Sleeps until `target_ns` of `now_ns`, waking every 50 ms to see a stop request.
void SleepUntil(int64_t target_ns, int64_t (*now_ns)(), const std::atomic<bool>& stop) {
  while (!stop.load()) {
    const int64_t left_ns = target_ns - now_ns();
    if (left_ns <= 0) return;
    std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<int64_t>(left_ns, 50'000'000)));
  }
}

}  // namespace

CameraSpec ParseCameraSpec(const std::string& text) {
  const std::string expected =
      "camera '" + text +
      "': expected left=STREAM,right=STREAM or sbs=STREAM (STREAM: /dev/videoN, a device "
      "index, a video file, an image pattern like frames/left_%06d.png, a URL)";
  CameraSpec spec;
  bool have_left = false, have_right = false, have_sbs = false;
  size_t begin = 0;
  while (begin <= text.size()) {
    size_t end = text.find(',', begin);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(begin, end - begin);
    begin = end + 1;
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    const std::string key = eq == std::string::npos ? "" : item.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : item.substr(eq + 1);
    if (value.empty()) throw Error(ErrorCode::kConfig, expected + "; got item '" + item + "'");
    if (key == "left" && !have_left) {
      spec.left = value;
      have_left = true;
    } else if (key == "right" && !have_right) {
      spec.right = value;
      have_right = true;
    } else if (key == "sbs" && !have_sbs) {
      spec.left = value;
      have_sbs = true;
    } else {
      throw Error(ErrorCode::kConfig, expected + "; got item '" + item + "'");
    }
  }
  if (have_sbs && !have_left && !have_right) {
    spec.side_by_side = true;
  } else if (!(have_left && have_right && !have_sbs)) {
    throw Error(ErrorCode::kConfig, expected);
  }
  return spec;
}

bool IsLiveStream(const std::string& name) {
  if (name.rfind("/dev/", 0) == 0 || AllDigits(name)) return true;
  return name.find("://") != std::string::npos && name.rfind("file://", 0) != 0;
}

bool StereoPairer::Push(int side, int64_t t_ns, cv::Mat image, RawPair* out) {
  std::deque<Stamped>& mine = side_[side];
  mine.push_back(Stamped{t_ns, std::move(image)});
  if (mine.size() > max_buffered_) {
    mine.pop_front();
    ++unpaired_;
  }
  // The newest image of this side against every image of the other one: the closest in time wins.
  const std::deque<Stamped>& other = side_[1 - side];
  int best = -1;
  int64_t best_skew = max_skew_ns_ + 1;
  for (size_t i = 0; i < other.size(); ++i) {
    const int64_t skew = std::llabs(other[i].t_ns - t_ns);
    if (skew < best_skew) {
      best_skew = skew;
      best = static_cast<int>(i);
    }
  }
  if (best < 0 || best_skew > max_skew_ns_) return false;
  Stamped& partner = side_[1 - side][best];
  Stamped& self = mine.back();
  Stamped& left = side == 0 ? self : partner;
  Stamped& right = side == 0 ? partner : self;
  out->t_ns = left.t_ns;
  out->left = std::move(left.image);
  out->right = std::move(right.image);
  // Everything older than the pair can no longer pair with anything newer.
  unpaired_ += static_cast<int64_t>(mine.size() - 1) + best;
  mine.clear();
  side_[1 - side].erase(side_[1 - side].begin(), side_[1 - side].begin() + best + 1);
  return true;
}

StereoCapture::StereoCapture(const CaptureOptions& options)
    : options_(options), pairer_(options.max_skew_ns) {
  if (options_.now_ns == nullptr) {
    throw Error(ErrorCode::kInternal, "StereoCapture: no clock given");
  }
  std::vector<std::string> names = {options_.camera.left};
  if (!options_.camera.side_by_side) names.push_back(options_.camera.right);
  live_ = std::any_of(names.begin(), names.end(), IsLiveStream);
  for (const std::string& name : names) {
    cv::VideoCapture cap;
    const bool opened = AllDigits(name) ? cap.open(std::atoi(name.c_str()), cv::CAP_ANY)
                                        : cap.open(name, cv::CAP_ANY);
    if (!opened || !cap.isOpened()) {
      throw Error(ErrorCode::kInput,
                  "camera '" + name +
                      "': cv::VideoCapture cannot open it (missing file or device, no permission, "
                      "or an image pattern that matches no file)");
    }
    if (live_) {
      // Settings a device may refuse; what it took is in the manifest (width/height read back).
      if (options_.width_px > 0) cap.set(cv::CAP_PROP_FRAME_WIDTH, options_.width_px);
      if (options_.height_px > 0) cap.set(cv::CAP_PROP_FRAME_HEIGHT, options_.height_px);
      if (options_.fps > 0) cap.set(cv::CAP_PROP_FPS, options_.fps);
      if (options_.exposure >= 0) {
        cap.set(cv::CAP_PROP_AUTO_EXPOSURE, 1);  // V4L2: 1 = manual
        cap.set(cv::CAP_PROP_EXPOSURE, options_.exposure);
      }
      // The driver's queue would hand out old frames stamped as new ones.
      cap.set(cv::CAP_PROP_BUFFERSIZE, 1);
    } else if (pacing_fps_ <= 0) {
      const double file_fps = cap.get(cv::CAP_PROP_FPS);
      pacing_fps_ =
          options_.fps > 0 ? options_.fps : (file_fps > 0 && file_fps < 1000 ? file_fps : 30);
    }
    captures_.push_back(std::move(cap));
  }
  if (!live_) {
    threads_.emplace_back(&StereoCapture::FileLoop, this);
  } else {
    for (size_t side = 0; side < captures_.size(); ++side) {
      threads_.emplace_back(&StereoCapture::DeviceLoop, this, static_cast<int>(side));
    }
  }
}

StereoCapture::~StereoCapture() { Stop(); }

void StereoCapture::Stop() {
  stop_ = true;
  cv_.notify_all();
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
  threads_.clear();
}

void StereoCapture::Publish(RawPair pair, bool wait_for_consumer) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (wait_for_consumer) {
    cv_.wait(lock, [this] { return !slot_full_ || stop_.load(); });
    if (stop_) return;
  }
  // Strictly increasing stamps: two pairs stamped in the same nanosecond stay ordered.
  pair.t_ns = std::max(pair.t_ns, last_t_ns_ + 1);
  last_t_ns_ = pair.t_ns;
  if (first_t_ns_ < 0) first_t_ns_ = pair.t_ns;
  pair.sequence = stats_.captured++;
  if (stats_.captured > 1 && pair.t_ns > first_t_ns_) {
    stats_.capture_fps = (stats_.captured - 1) * 1e9 / static_cast<double>(pair.t_ns - first_t_ns_);
  }
  if (slot_full_) ++stats_.dropped;  // newest wins
  slot_ = std::move(pair);
  slot_full_ = true;
  lock.unlock();
  cv_.notify_all();
}

void StereoCapture::MarkEnded(const std::string& failure) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ended_ = true;
    if (failure_.empty()) failure_ = failure;
  }
  // One side ending ends the pairs: the other side's thread stops too.
  stop_ = true;
  cv_.notify_all();
}

void StereoCapture::FileLoop() {
  const int64_t period_ns = static_cast<int64_t>(1e9 / pacing_fps_);
  int64_t start_ns = -1;
  for (int64_t i = 0; !stop_; ++i) {
    RawPair pair;
    if (!captures_[0].read(pair.left) || pair.left.empty()) break;
    if (captures_.size() > 1 && (!captures_[1].read(pair.right) || pair.right.empty())) break;
    if (options_.realtime) {
      if (start_ns < 0) start_ns = options_.now_ns();
      SleepUntil(start_ns + i * period_ns, options_.now_ns, stop_);
      if (stop_) break;
    }
    pair.t_ns = options_.now_ns();
    Publish(std::move(pair), /*wait_for_consumer=*/!options_.realtime);
  }
  MarkEnded("");
}

void StereoCapture::DeviceLoop(int side) {
  cv::VideoCapture& cap = captures_[side];
  const std::string& name = side == 0 ? options_.camera.left : options_.camera.right;
  while (!stop_) {
    if (!cap.grab()) {
      MarkEnded(stop_ ? "" : "camera '" + name + "': the stream ended or failed (grab)");
      return;
    }
    const int64_t t_ns = options_.now_ns();
    cv::Mat image;
    if (!cap.retrieve(image) || image.empty()) {
      MarkEnded("camera '" + name + "': cannot decode a frame (retrieve)");
      return;
    }
    if (captures_.size() == 1) {
      RawPair pair;
      pair.t_ns = t_ns;
      pair.left = std::move(image);
      Publish(std::move(pair), false);
      continue;
    }
    RawPair pair;
    bool complete;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      complete = pairer_.Push(side, t_ns, std::move(image), &pair);
      stats_.unpaired = pairer_.unpaired();
    }
    if (complete) Publish(std::move(pair), false);
  }
}

StereoCapture::Result StereoCapture::Take(int timeout_ms, RawPair* out) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms),
               [this] { return slot_full_ || ended_; });
  if (slot_full_) {
    *out = std::move(slot_);
    slot_ = RawPair();
    slot_full_ = false;
    ++stats_.delivered;
    lock.unlock();
    cv_.notify_all();  // a replay-mode capture waits for the empty slot
    return Result::kPair;
  }
  return ended_ ? Result::kEnd : Result::kTimeout;
}

CaptureStats StereoCapture::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

std::string StereoCapture::failure() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return failure_;
}

}  // namespace live
}  // namespace stereobench
