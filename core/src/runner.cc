#include "stereobench/host/runner.h"

#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"
#include "stereobench/host/fault_injection.h"
#include "stereobench/host/key_set.h"
#include "stereobench/host/run_outputs.h"
#include "stereobench/kinematics.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <deque>
#include <exception>
#include <fstream>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <unistd.h>
#include <unordered_map>
#include <utility>
#include <vector>

namespace stereobench {
namespace {

double MsSince(int64_t start_ns) { return (SteadyNowNs() - start_ns) * 1e-6; }

// " at frame N", or " before the first frame" for calls made while the run starts (the source's
// Open, frame -1).
std::string AtFrame(int64_t frame) {
  return frame < 0 ? std::string(" before the first frame") : " at frame " + std::to_string(frame);
}

// Runs one plugin call. A stereobench::Error of code kInput (the plugin reports bad data) or
// kConfig (a bad parameter or location) keeps its code, with the stage, plugin and frame put
// before its message, so that the command exits 3 or 2 as for the host's own checks. Any other
// exception becomes Error(kPlugin) naming the stage, plugin and frame, so a failing plugin stops
// the run with a clear message instead of taking the host down.
template <class F>
auto Guarded(const char* stage, const std::string& plugin, int64_t frame, F&& call)
    -> decltype(call()) {
  const auto failed = [&](const std::string& what) {
    return Error(ErrorCode::kPlugin, std::string(stage) + " plugin '" + plugin + "' failed" +
                                         AtFrame(frame) + ": " + what);
  };
  try {
    return call();
  } catch (const Error& e) {
    if (e.code() != ErrorCode::kInput && e.code() != ErrorCode::kConfig) throw failed(e.what());
    throw Error(e.code(),
                std::string(stage) + " plugin '" + plugin + "'" + AtFrame(frame) + ": " + e.what());
  } catch (const std::exception& e) {
    throw failed(e.what());
  } catch (...) {
    throw failed("non-standard exception");
  }
}

}  // namespace

void RunHeartbeat::StartFrame(int64_t frame, int64_t now_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  state_.frame = frame;
  state_.frame_start_ns = now_ns;
  state_.stage = "source";
  state_.plugin.clear();
}

void RunHeartbeat::Enter(const char* stage, const std::string& plugin) {
  std::lock_guard<std::mutex> lock(mutex_);
  state_.stage = stage;
  state_.plugin = plugin;
}

void RunHeartbeat::Idle() {
  std::lock_guard<std::mutex> lock(mutex_);
  state_ = State();
}

RunHeartbeat::State RunHeartbeat::Read() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return state_;
}

namespace {

// Adds detections farther than `min_distance_px` from every kept feature until `target` features
// are kept, strongest first (detections arrive strongest first). Uses a grid of cell size
// min_distance_px so the cost is linear in the number of features.
int Replenish(const FeatureSet& detections, int target, float min_distance_px, int64_t* next_id,
              FeatureSet* features) {
  if (static_cast<int>(features->size()) >= target) return 0;
  const float cell = std::max(min_distance_px, 1.0f);
  const float min_d2 = min_distance_px * min_distance_px;
  std::unordered_map<int64_t, std::vector<cv::Point2f>> grid;
  auto key = [cell](const cv::Point2f& p) {
    const int64_t cx = static_cast<int64_t>(std::floor(p.x / cell));
    const int64_t cy = static_cast<int64_t>(std::floor(p.y / cell));
    // Shifted as unsigned: a negative cell index shifted left is undefined in C++17.
    return static_cast<int64_t>((static_cast<uint64_t>(cx) << 32) ^
                                (static_cast<uint64_t>(cy) & 0xffffffffu));
  };
  auto near = [&](const cv::Point2f& p) {
    const int64_t cx = static_cast<int64_t>(std::floor(p.x / cell));
    const int64_t cy = static_cast<int64_t>(std::floor(p.y / cell));
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        auto it = grid.find(static_cast<int64_t>((static_cast<uint64_t>(cx + dx) << 32) ^
                                                 (static_cast<uint64_t>(cy + dy) & 0xffffffffu)));
        if (it == grid.end()) continue;
        for (const cv::Point2f& q : it->second) {
          const cv::Point2f d = p - q;
          if (d.x * d.x + d.y * d.y < min_d2) return true;
        }
      }
    }
    return false;
  };
  // Without a spacing there is nothing to look up: no grid (1,500 hashed cells a frame).
  if (min_distance_px > 0) {
    for (const Feature& f : features->features) grid[key(f.left)].push_back(f.left);
  }

  const bool with_descriptors = !detections.descriptors.empty();
  std::vector<int> chosen;
  for (size_t i = 0; i < detections.size(); ++i) {
    if (static_cast<int>(features->size() + chosen.size()) >= target) break;
    const Feature& d = detections.features[i];
    if (min_distance_px > 0) {
      if (near(d.left)) continue;
      grid[key(d.left)].push_back(d.left);
    }
    chosen.push_back(static_cast<int>(i));
  }
  if (chosen.empty()) return 0;
  cv::Mat new_rows;
  if (with_descriptors) {
    new_rows.create(static_cast<int>(chosen.size()), detections.descriptors.cols,
                    detections.descriptors.type());
  }
  const size_t row_bytes =
      with_descriptors ? detections.descriptors.cols * detections.descriptors.elemSize() : 0;
  features->features.reserve(features->size() + chosen.size());
  int base_row = features->descriptors.rows;
  for (size_t k = 0; k < chosen.size(); ++k) {
    Feature f = detections.features[chosen[k]];
    f.id = (*next_id)++;
    f.tracked = false;
    f.track_length = 0;
    f.has_right = false;
    f.has_point = false;
    f.matched_by = -1;
    f.origin = FeatureOrigin::kDetected;
    if (with_descriptors && f.descriptor_row >= 0) {
      std::memcpy(new_rows.ptr(static_cast<int>(k)), detections.descriptors.ptr(f.descriptor_row),
                  row_bytes);
      f.descriptor_row = base_row + static_cast<int>(k);
    } else {
      f.descriptor_row = -1;
    }
    features->features.push_back(f);
  }
  if (with_descriptors) {
    if (features->descriptors.empty()) {
      features->descriptors = new_rows;
    } else if (features->descriptors.type() == new_rows.type() &&
               features->descriptors.cols == new_rows.cols) {
      cv::vconcat(features->descriptors, new_rows, features->descriptors);
    }
  }
  return static_cast<int>(chosen.size());
}

// Reads frames from the source on a thread of its own, at most `depth` frames ahead, so that
// image decoding overlaps processing: a run's time per frame approaches the larger of decode and
// process rather than their sum. With depth 0 frames are read on the caller's thread.
class FramePrefetcher {
 public:
  FramePrefetcher(Source* source, std::string plugin, int depth)
      : source_(source), plugin_(std::move(plugin)), depth_(depth) {
    if (depth_ > 0) thread_ = std::thread([this] { Loop(); });
  }
  ~FramePrefetcher() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  // The next frame; false at the end. `source_ms` is the time the source took to produce it
  // (decode), `wait_ms` the time the caller waited for it.
  bool Next(int64_t frame, SourceFrame* out, double* source_ms) {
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

 private:
  struct Item {
    bool more = false;
    SourceFrame frame;
    double source_ms = 0;
    std::exception_ptr error;
  };
  void Loop() {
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
  RightDetection(Detector* detector, std::string plugin, bool threaded)
      : detector_(detector), plugin_(std::move(plugin)) {
    if (threaded) thread_ = std::thread([this] { Loop(); });
  }
  ~RightDetection() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();  // after the job in flight, if any
  }
  void Start(const cv::Mat& image, int64_t frame) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      image_ = image;
      frame_ = frame;
      pending_ = true;
      done_ = false;
    }
    if (thread_.joinable()) cv_.notify_all();
  }
  // The detections of the image given to Start(); rethrows the detector's error.
  void Finish(FeatureSet* out) {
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

 private:
  void Run() {
    try {
      Guarded("detector", plugin_, frame_,
              [&] { detector_->Detect(image_, cv::Mat(), detector_->TargetCount(), &result_); });
    } catch (...) {
      error_ = std::current_exception();
    }
  }
  void Loop() {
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

class Progress {
 public:
  Progress(ProgressMode mode, int64_t total) : total_(total), start_ns_(SteadyNowNs()) {
    if (mode == ProgressMode::kAuto) mode = ::isatty(2) ? ProgressMode::kBar : ProgressMode::kLines;
    mode_ = mode;
  }
  void Update(int64_t done) {
    if (mode_ == ProgressMode::kNone) return;
    const int64_t now = SteadyNowNs();
    const double elapsed_s = (now - start_ns_) * 1e-9;
    const double fps = elapsed_s > 0 ? done / elapsed_s : 0.0;
    if (mode_ == ProgressMode::kBar) {
      if (now - last_ns_ < 100'000'000 && done != total_) return;
      last_ns_ = now;
      const int width = 30;
      const double frac = total_ > 0 ? std::min(1.0, double(done) / total_) : 0.0;
      const int filled = static_cast<int>(frac * width);
      const double eta = (fps > 0 && total_ > 0) ? (total_ - done) / fps : 0.0;
      std::fprintf(stderr, "\r[%.*s%*s] %lld/%s frames  %.1f fps  ETA %.0f s ", filled,
                   "##############################", width - filled, "",
                   static_cast<long long>(done), total_ > 0 ? std::to_string(total_).c_str() : "?",
                   fps, eta);
    } else if (now - last_ns_ > 5'000'000'000LL || done == total_) {
      last_ns_ = now;
      std::fprintf(stderr, "progress: %lld/%s frames, %.1f fps\n", static_cast<long long>(done),
                   total_ > 0 ? std::to_string(total_).c_str() : "?", fps);
    }
  }
  void Finish() {
    if (mode_ == ProgressMode::kBar) std::fprintf(stderr, "\n");
  }

 private:
  ProgressMode mode_;
  int64_t total_;
  int64_t start_ns_;
  int64_t last_ns_ = 0;
};

// One point per voxel, first come first kept: bounded by the size of the scene, not the length of
// the run.
class MapAccumulator {
 public:
  explicit MapAccumulator(double voxel_m) : voxel_m_(voxel_m > 0 ? voxel_m : 0.05) {}
  void Add(const Eigen::Vector3d& world_point, const char* origin, int64_t frame) {
    const auto q = [this](double v) { return static_cast<int64_t>(std::floor(v / voxel_m_)); };
    const int64_t key = (q(world_point.x()) * 73856093) ^ (q(world_point.y()) * 19349663) ^
                        (q(world_point.z()) * 83492791);
    if (!seen_.Insert(key)) return;
    points_.push_back(MapPoint{world_point, origin, frame});
  }
  const std::vector<MapPoint>& points() const { return points_; }

 private:
  double voxel_m_;
  KeySet seen_;
  std::vector<MapPoint> points_;
};

}  // namespace

namespace {

// What each created plugin of a pipeline needs: its library's flags and its instance's Needs().
std::vector<PluginNeeds> CollectNeeds(const PluginInstance<Detector>& detector,
                                      const std::vector<PluginInstance<StereoMatcher>>& stereo,
                                      const PluginInstance<Tracker>& tracker,
                                      const PluginInstance<Estimator>& estimator,
                                      const PluginInstance<Fusion>& fusion) {
  std::vector<PluginNeeds> needs;
  auto add = [&needs](const char* stage, const auto& instance) {
    needs.push_back({stage, instance.name(), instance.library().info().flags | instance->Needs()});
  };
  if (detector) add("detector", detector);
  for (const auto& s : stereo) add("stereo", s);
  if (tracker) add("tracker", tracker);
  if (estimator) add("estimator", estimator);
  add("fusion", fusion);
  return needs;
}

}  // namespace

std::vector<std::string> UnmetNeeds(const std::vector<PluginNeeds>& plugins,
                                    const PipelineConfig& pipeline, const SequenceInfo& info,
                                    const std::string& dataset_text) {
  std::vector<std::string> out;
  for (const PluginNeeds& p : plugins) {
    const std::string who = p.stage + " " + p.plugin;
    if ((p.flags & SB_FLAG_NEEDS_ODOMETRY) && !info.robot) {
      out.push_back(who + " needs wheel odometry; " + dataset_text +
                    " has none (a source that simulates encoders takes simulate_encoders=true)");
    }
    if ((p.flags & SB_FLAG_NEEDS_PRIOR_DEPTH) && !pipeline.tracker) {
      out.push_back(who +
                    " needs a depth prior per feature (the previous 3D points of tracked "
                    "features); the pipeline has no tracker stage");
    }
  }
  return out;
}

std::vector<std::string> CheckNeeds(const PipelineConfig& pipeline, const DatasetSpec& dataset,
                                    const PluginRegistry& registry) {
  const HostServices& host = DefaultHostServices();
  PluginInstance<Source> source =
      registry.Create<Source>(dataset.source_plugin, dataset.params, host);
  Guarded("source", dataset.source_plugin, -1, [&] { source->Open(dataset.location); });
  PluginInstance<Detector> detector;
  if (pipeline.detector) {
    detector =
        registry.Create<Detector>(pipeline.detector->plugin, pipeline.detector->params, host);
  }
  std::vector<PluginInstance<StereoMatcher>> stereo;
  for (const StageConfig& s : pipeline.stereo) {
    stereo.push_back(registry.Create<StereoMatcher>(s.plugin, s.params, host));
  }
  PluginInstance<Tracker> tracker;
  if (pipeline.tracker) {
    tracker = registry.Create<Tracker>(pipeline.tracker->plugin, pipeline.tracker->params, host);
  }
  PluginInstance<Estimator> estimator;
  if (pipeline.estimator) {
    estimator =
        registry.Create<Estimator>(pipeline.estimator->plugin, pipeline.estimator->params, host);
  }
  const PluginInstance<Fusion> fusion =
      registry.Create<Fusion>(pipeline.fusion.plugin, pipeline.fusion.params, host);
  const std::vector<PluginNeeds> needs = CollectNeeds(detector, stereo, tracker, estimator, fusion);
  return UnmetNeeds(needs, pipeline, source->Info(), dataset.text);
}

int64_t PeakRssKb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::atoll(line.c_str() + 6);
  }
  return 0;
}

RunSummary RunPipeline(const PipelineConfig& pipeline, const DatasetSpec& dataset,
                       const PluginRegistry& registry, const RunOptions& options) {
  // Fail on an unusable output folder before any work is done.
  EnsureWritableDir(options.out_dir);
  const HostServices& host = DefaultHostServices();

  PluginInstance<Source> source =
      registry.Create<Source>(dataset.source_plugin, dataset.params, host);
  Guarded("source", dataset.source_plugin, -1, [&] { source->Open(dataset.location); });
  const SequenceInfo info = source->Info();
  FaultInjector faults(dataset.faults, info);
  // What the pipeline sees: the source's calibration, perturbed when faults are injected.
  const StereoCalibration& calib = faults.calibration();

  PluginInstance<Detector> detector;
  if (pipeline.detector) {
    detector =
        registry.Create<Detector>(pipeline.detector->plugin, pipeline.detector->params, host);
  }
  std::vector<PluginInstance<StereoMatcher>> stereo;
  bool needs_right_features = false;
  for (const StageConfig& s : pipeline.stereo) {
    stereo.push_back(registry.Create<StereoMatcher>(s.plugin, s.params, host));
    needs_right_features |= (stereo.back().library().info().flags & SB_FLAG_NEEDS_RIGHT_FEATURES);
  }
  // The right image's detector: an instance of its own when it runs on its own thread.
  PluginInstance<Detector> right_detector;
  std::optional<RightDetection> right_detection;
  if (detector && needs_right_features) {
    const bool threaded = options.right_detection_thread;
    if (threaded) {
      right_detector =
          registry.Create<Detector>(pipeline.detector->plugin, pipeline.detector->params, host);
    }
    right_detection.emplace(threaded ? right_detector.get() : detector.get(), detector.name(),
                            threaded);
  }
  PluginInstance<Tracker> tracker;
  if (pipeline.tracker) {
    tracker = registry.Create<Tracker>(pipeline.tracker->plugin, pipeline.tracker->params, host);
  }
  PluginInstance<Estimator> estimator;
  if (pipeline.estimator) {
    estimator =
        registry.Create<Estimator>(pipeline.estimator->plugin, pipeline.estimator->params, host);
  }
  PluginInstance<Fusion> fusion =
      registry.Create<Fusion>(pipeline.fusion.plugin, pipeline.fusion.params, host);
  {
    // Refuse before the first frame what the sequence cannot feed.
    const std::vector<PluginNeeds> needs =
        CollectNeeds(detector, stereo, tracker, estimator, fusion);
    const std::vector<std::string> unmet = UnmetNeeds(needs, pipeline, info, dataset.text);
    if (!unmet.empty()) {
      std::string message;
      for (const std::string& u : unmet) {
        message += (message.empty() ? "" : "\n") +
                   (pipeline.file.empty() ? pipeline.name : pipeline.file) + ": " + u;
      }
      throw Error(ErrorCode::kConfig, message);
    }
  }

  // Minimum spacing of replacement detections: the detector's own spacing when it declares one.
  float replace_min_distance_px = 8.0f;
  if (pipeline.detector && pipeline.detector->params.Has("min_distance_px")) {
    replace_min_distance_px =
        static_cast<float>(pipeline.detector->params.GetDouble("min_distance_px"));
  }

  RunSummary summary;
  summary.out_dir = options.out_dir;
  summary.sequence_name = info.name;
  summary.has_groundtruth = info.has_groundtruth;
  summary.odometry_note = info.odometry_simulated ? info.odometry_note : "";
  summary.convention = info.trajectory;
  summary.motion_prior = info.robot ? "wheel odometry"
                                    : "constant velocity (no wheel odometry: the previous frame's "
                                      "motion)";
  for (const StageConfig& s : pipeline.stereo) summary.stage_names.push_back(s.plugin);

  Progress progress(options.progress, options.max_frames > 0 && info.num_frames > 0
                                          ? std::min(options.max_frames, info.num_frames)
                                          : std::max(options.max_frames, info.num_frames));
  MapAccumulator map(options.map_voxel_m);
  FeatureSet prev_features;
  cv::Mat prev_left;
  std::optional<WheelOdometrySample> last_odometry;
  std::optional<Eigen::Isometry3d> gt_origin_inv;
  Eigen::Isometry3d last_pose = Eigen::Isometry3d::Identity();
  // The robot's motion over the previous frame, for the constant-velocity prior of sequences
  // without wheel odometry.
  std::optional<Eigen::Isometry3d> last_motion;
  int64_t next_id = 0;
  const int64_t run_start_ns = SteadyNowNs();

  SourceFrame item;
  FramePrefetcher prefetcher(source.get(), dataset.source_plugin, options.prefetch_frames);
  for (int64_t n = 0; options.max_frames < 0 || n < options.max_frames; ++n) {
    FrameRecord rec;
    const int64_t frame_start_ns = SteadyNowNs();
    if (options.heartbeat) options.heartbeat->StartFrame(n, frame_start_ns);
    auto beat = [&options](const char* stage, const std::string& plugin) {
      if (options.heartbeat) options.heartbeat->Enter(stage, plugin);
    };
    beat("source", dataset.source_plugin);
    bool more = prefetcher.Next(n, &item, &rec.decode_ms);
    while (more && !faults.Apply(&item)) more = prefetcher.Next(n, &item, &rec.decode_ms);
    rec.wait_ms = MsSince(frame_start_ns);
    if (!more) break;
    const StereoFrame& frame = item.frame;
    rec.index = frame.index;
    rec.t_ns = frame.t_ns;
    const bool first = (n == 0);

    // Prior of the camera motion since the previous frame: the wheel odometry's, or without
    // wheel odometry the previous frame's motion (constant velocity; none on the first two
    // frames).
    std::optional<Eigen::Isometry3d> cam_prior;
    if (info.robot && !item.odometry.empty()) {
      if (last_odometry && !first) {
        cam_prior = CamMotionFromRobotMotion(
            calib.robot_from_cam, IntegrateOdometry(*info.robot, *last_odometry, item.odometry));
      }
    } else if (!info.robot && !first && last_motion) {
      cam_prior = CamMotionFromRobotMotion(calib.robot_from_cam, *last_motion);
    }

    FeatureSet features;
    if (detector) {
      FeatureSet detections;
      int64_t t0 = SteadyNowNs();
      beat("detector", detector.name());
      if (right_detection) right_detection->Start(frame.right, n);
      Guarded("detector", detector.name(), n, [&] {
        detector->Detect(frame.left, cv::Mat(), detector->TargetCount(), &detections);
      });
      rec.detected = static_cast<int>(detections.size());
      rec.detect_ms = MsSince(t0);

      t0 = SteadyNowNs();
      if (tracker && !first && !prev_features.features.empty()) {
        TrackInput in;
        in.prev_image = &prev_left;
        in.image = &frame.left;
        in.prev = &prev_features;
        in.detections = &detections;
        in.calibration = &calib;
        in.cam_prev_from_cam_cur_prior = cam_prior;
        beat("tracker", tracker.name());
        Guarded("tracker", tracker.name(), n, [&] { tracker->Track(in, &features); });
        // Predict each tracked feature's disparity from its previous 3D point and the odometry
        // prior; the stereo stage re-matches every feature.
        std::unordered_map<int64_t, const Feature*> prev_by_id;
        for (const Feature& f : prev_features.features) prev_by_id[f.id] = &f;
        for (Feature& f : features.features) {
          f.has_right = false;
          f.has_point = false;
          f.matched_by = -1;
          f.predicted_disparity_px = 0;
          auto it = prev_by_id.find(f.id);
          if (it == prev_by_id.end() || !it->second->has_point) continue;
          const Eigen::Vector3d p =
              cam_prior ? Eigen::Vector3d(cam_prior->inverse() * it->second->cam_point)
                        : it->second->cam_point;
          if (p.z() > 1e-3) {
            f.predicted_disparity_px =
                static_cast<float>(calib.rectified.fx * calib.rectified.baseline_m / p.z());
          }
        }
        rec.tracked = static_cast<int>(features.size());
      }
      rec.track_ms = MsSince(t0);
      rec.replaced = Replenish(detections, detector->TargetCount(),
                               tracker ? replace_min_distance_px : 0.0f, &next_id, &features);

      // The right detections (ready, or still running on their thread): the wait counts as
      // detection time.
      FeatureSet right_features;
      if (right_detection) {
        t0 = SteadyNowNs();
        beat("detector", detector.name());
        right_detection->Finish(&right_features);
        rec.detected_right = static_cast<int>(right_features.size());
        rec.detect_ms += MsSince(t0);
      }

      t0 = SteadyNowNs();
      StereoInput stereo_in;
      stereo_in.frame = &frame;
      stereo_in.right_features = needs_right_features ? &right_features : nullptr;
      stereo_in.cam_prev_from_cam_cur_prior = cam_prior;
      rec.matched_by_stage.assign(stereo.size(), 0);
      for (size_t s = 0; s < stereo.size(); ++s) {
        beat("stereo", stereo[s].name());
        Guarded("stereo", stereo[s].name(), n, [&] { stereo[s]->Match(stereo_in, &features); });
        for (Feature& f : features.features) {
          if (f.has_right && f.matched_by < 0) {
            f.matched_by = static_cast<int>(s);
            ++rec.matched_by_stage[s];
          }
        }
      }
      const PinholeStereo& r = calib.rectified;
      for (Feature& f : features.features) {
        if (!f.has_right) continue;
        ++rec.matched;
        if (f.has_point || f.disparity_px <= 0) continue;
        const double z = r.fx * r.baseline_m / f.disparity_px;
        f.cam_point =
            Eigen::Vector3d((f.left.x - r.cx) * z / r.fx, (f.left.y - r.cy) * z / r.fy, z);
        f.has_point = true;
      }
      for (const Feature& f : features.features) rec.points += f.has_point ? 1 : 0;
      rec.stereo_ms = MsSince(t0);
      // The true position of what each triangulated feature's left pixel sees, when the source
      // knows the depth (nearest pixel of the ground-truth depth image).
      const cv::Mat& depth = item.left_depth_gt;
      if (!depth.empty() && depth.type() == CV_32FC1) {
        for (const Feature& f : features.features) {
          if (!f.has_point) continue;
          const int u = static_cast<int>(std::lround(f.left.x));
          const int v = static_cast<int>(std::lround(f.left.y));
          if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) continue;
          const double z = depth.at<float>(v, u);
          if (!(z > 0)) continue;
          FeatureTruth t;
          t.frame = frame.index;
          t.id = f.id;
          t.u_px = f.left.x;
          t.v_px = f.left.y;
          t.measured = calib.robot_from_cam * f.cam_point;
          t.truth = calib.robot_from_cam *
                    Eigen::Vector3d((f.left.x - r.cx) * z / r.fx, (f.left.y - r.cy) * z / r.fy, z);
          summary.feature_truth.push_back(t);
        }
      }
    }

    RobotMotionEstimate vision;
    bool have_vision = false;
    if (estimator) {
      const int64_t t0 = SteadyNowNs();
      EstimatorInput in;
      in.frame = &frame;
      in.prev = &prev_features;
      in.cur = &features;
      in.cam_prev_from_cam_cur_prior = cam_prior;
      if (!first) {
        in.cam_first_from_cam_prev_fused =
            calib.robot_from_cam.inverse() * last_pose * calib.robot_from_cam;
      }
      beat("estimator", estimator.name());
      const MotionEstimate est =
          Guarded("estimator", estimator.name(), n, [&] { return estimator->Estimate(in); });
      rec.estimate_ms = MsSince(t0);
      rec.estimate_valid = est.valid && !first;
      rec.estimate_used = est.used;
      rec.estimate_inliers = est.inliers;
      rec.estimate_fitness = est.fitness;
      // A numerically broken estimate (non-finite pose, non-finite or singular covariance) is
      // refused here and counted, so no fusion plugin ever sees it.
      const bool finite = est.cam_prev_from_cam_cur.matrix().allFinite();
      const bool covariance_ok =
          !est.has_covariance ||
          (est.covariance.allFinite() && est.covariance.llt().info() == Eigen::Success);
      rec.estimate_rejected = est.valid && !first && !(finite && covariance_ok);
      if (rec.estimate_rejected) rec.estimate_valid = false;
      if (!first) {
        have_vision = true;
        vision.valid = est.valid && finite && covariance_ok;
        vision.used = est.used;
        vision.robot_prev_from_robot_cur =
            RobotMotionFromCamMotion(calib.robot_from_cam, est.cam_prev_from_cam_cur);
        vision.has_covariance = est.has_covariance;
        if (est.has_covariance) {
          vision.covariance = RobotMotionCovarianceFromCam(
              calib.robot_from_cam, vision.robot_prev_from_robot_cur, est.covariance);
        }
      }
    }

    const int64_t t0 = SteadyNowNs();
    FusionInput fin;
    fin.t_ns = frame.t_ns;
    fin.first_frame = first;
    fin.odometry = &item.odometry;
    fin.robot = info.robot ? &*info.robot : nullptr;
    fin.vision = have_vision ? &vision : nullptr;
    std::vector<WheelOdometrySample> with_last;
    if (last_odometry && !item.odometry.empty()) {
      // Fusion integrates from the previous frame's last sample: hand it the full chain.
      with_last.reserve(item.odometry.size() + 1);
      with_last.push_back(*last_odometry);
      with_last.insert(with_last.end(), item.odometry.begin(), item.odometry.end());
      fin.odometry = &with_last;
    }
    beat("fusion", fusion.name());
    const FusionOutput out =
        Guarded("fusion", fusion.name(), n, [&] { return fusion->Update(fin); });
    rec.fusion_ms = MsSince(t0);
    rec.vision_used = out.vision_used;
    rec.vision_rejected = out.vision_rejected;
    Eigen::Isometry3d world_from_robot = out.world_from_robot;
    if (!world_from_robot.matrix().allFinite()) {
      // Never a non-finite pose in the trajectory: fall back to the odometry prediction from
      // the last good pose (or hold it without odometry), and count the frame.
      rec.fusion_fallback = true;
      Eigen::Isometry3d increment = Eigen::Isometry3d::Identity();
      if (info.robot && last_odometry && !item.odometry.empty()) {
        increment = IntegrateOdometry(*info.robot, *last_odometry, item.odometry);
      }
      world_from_robot = last_pose * increment;
    }
    if (!first) last_motion = last_pose.inverse() * world_from_robot;
    last_pose = world_from_robot;
    PoseToXyzRpy(world_from_robot, &rec.x_m, &rec.y_m, &rec.z_m, &rec.roll_rad, &rec.pitch_rad,
                 &rec.yaw_rad);
    summary.estimate.push_back(TimedPose{frame.t_ns, world_from_robot});
    if (item.world_from_robot_gt) {
      if (!gt_origin_inv) {
        gt_origin_inv = item.world_from_robot_gt->inverse();
        summary.groundtruth_anchor = *item.world_from_robot_gt;
        summary.groundtruth_anchor_index = summary.estimate.size() - 1;
      }
      summary.groundtruth.push_back(
          TimedPose{frame.t_ns, *gt_origin_inv * *item.world_from_robot_gt});
    }

    // Feature map in the world frame of the estimate.
    const Eigen::Isometry3d world_from_cam = world_from_robot * calib.robot_from_cam;
    for (const Feature& f : features.features) {
      if (!f.has_point) continue;
      const char* origin = f.tracked ? "tracked" : ToString(f.origin);
      map.Add(world_from_cam * f.cam_point, origin, frame.index);
    }

    if (!item.odometry.empty()) last_odometry = item.odometry.back();
    prev_features = std::move(features);
    prev_left = frame.left;
    rec.total_ms = MsSince(frame_start_ns);
    if (options.on_frame) options.on_frame(rec);
    summary.records.push_back(std::move(rec));
    ++summary.frames;
    progress.Update(summary.frames);
  }
  if (options.heartbeat) options.heartbeat->Idle();
  progress.Finish();
  summary.wall_s = (SteadyNowNs() - run_start_ns) * 1e-9;
  summary.fps = summary.wall_s > 0 ? summary.frames / summary.wall_s : 0.0;
  summary.peak_rss_kb = PeakRssKb();
  if (summary.frames == 0) {
    throw Error(ErrorCode::kInput, "dataset '" + dataset.text + "' delivered no frames");
  }

  RunManifestInputs manifest;
  manifest.pipeline = &pipeline;
  manifest.dataset = &dataset;
  manifest.info = &info;
  manifest.command_line = options.command_line;
  manifest.git_revision = options.git_revision;
  manifest.before_manifest = options.before_manifest;
  manifest.skipped = source->Skipped();
  manifest.faults = faults.Describe();
  if (faults.active()) {
    manifest.faults += "; dropped frames " + std::to_string(faults.dropped_frames()) +
                       ", slip events " + std::to_string(faults.slip_events()) +
                       ", lost encoder increments " + std::to_string(faults.dropped_increments());
  }
  auto add_plugin = [&](const char* stage, const PluginLibrary& lib) {
    manifest.plugins.push_back(
        {stage, lib.info().name, lib.info().version, lib.path(), lib.info().build_fingerprint});
  };
  add_plugin("source", source.library());
  if (detector) add_plugin("detector", detector.library());
  for (const auto& s : stereo) add_plugin("stereo", s.library());
  if (tracker) add_plugin("tracker", tracker.library());
  if (estimator) add_plugin("estimator", estimator.library());
  add_plugin("fusion", fusion.library());
  WriteRunFolder(summary, map.points(), manifest);
  return summary;
}

}  // namespace stereobench
