// The frame loop: a PipelineRun owns the plugins of one run and calls them stage by stage (one
// method per stage). The host's own steps between plugin calls live in files of their names
// (pipeline_stages.h: disparity prediction, replenishment, triangulation), the prefetch and
// right-detection threads in frame_threads.cc.
#include "stereobench/host/runner.h"

#include "frame_threads.h"
#include "pipeline_stages.h"
#include "plugin_call.h"
#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"
#include "stereobench/host/fault_injection.h"
#include "stereobench/host/key_set.h"
#include "stereobench/host/run_outputs.h"
#include "stereobench/kinematics.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <unistd.h>
#include <utility>
#include <vector>

namespace stereobench {

using internal::Guarded;
using internal::MsSince;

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
    if ((p.flags & SB_FLAG_NEEDS_ODOMETRY) && !info.robot && !info.has_pose_odometry) {
      out.push_back(who + " needs wheel odometry; " + dataset_text +
                    " has none (a source that simulates encoders takes simulate_encoders=true; a "
                    "bag's nav_msgs/Odometry is odometry when named with odometry=TOPIC)");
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

namespace {

// One run of a pipeline over a dataset. The constructor opens the source, creates every plugin
// and refuses what the sequence cannot feed; Run() processes the frames, one method per stage,
// and writes the run folder.
class PipelineRun {
 public:
  PipelineRun(const PipelineConfig& pipeline, const DatasetSpec& dataset,
              const PluginRegistry& registry, const RunOptions& options);
  RunSummary Run();

 private:
  // What one frame carries from stage to stage.
  struct FrameState {
    int64_t n = 0;  // position in the run (0: first frame)
    bool first = false;
    SourceFrame item;
    std::optional<Eigen::Isometry3d> cam_prior;  // cam_prev_from_cam_cur
    // The odometry's motion since the previous frame (either kind), when there is one.
    OdometryIncrement odometry;
    bool have_odometry = false;
    FeatureSet features;
    RobotMotionEstimate vision;
    bool have_vision = false;
    Eigen::Isometry3d world_from_robot = Eigen::Isometry3d::Identity();
    FrameRecord rec;
  };

  void CreatePlugins(const PluginRegistry& registry);
  void RefuseUnmetNeeds() const;
  void Beat(const char* stage, const std::string& plugin) const {
    if (options_.heartbeat) options_.heartbeat->Enter(stage, plugin);
  }
  // Stages, in the order they run on a frame.
  bool ReadFrame(int64_t frame_start_ns, internal::FramePrefetcher* prefetcher, FrameState* s);
  void MeasureOdometry(FrameState* s) const;
  void PredictMotion(FrameState* s) const;
  void DetectAndTrack(FrameState* s);
  void MatchStereo(const FeatureSet& right_features, FrameState* s);
  void Estimate(FrameState* s);
  void Fuse(FrameState* s);
  void Record(FrameState* s);
  void WriteOutputs();

  const PipelineConfig& pipeline_;
  const DatasetSpec& dataset_;
  const RunOptions& options_;

  PluginInstance<Source> source_;
  SequenceInfo info_;
  std::optional<FaultInjector> faults_;
  // What the pipeline sees: the source's calibration, perturbed when faults are injected.
  const StereoCalibration* calib_ = nullptr;
  PluginInstance<Detector> detector_;
  std::vector<PluginInstance<StereoMatcher>> stereo_;
  bool needs_right_features_ = false;
  // The right image's detector: an instance of its own when it runs on its own thread.
  PluginInstance<Detector> right_detector_;
  std::optional<internal::RightDetection> right_detection_;
  PluginInstance<Tracker> tracker_;
  PluginInstance<Estimator> estimator_;
  PluginInstance<Fusion> fusion_;
  // Minimum spacing of replacement detections (the detector's MinDistancePx()).
  float replace_min_distance_px_ = 0.0f;

  RunSummary summary_;
  MapAccumulator map_;
  // State carried from one frame to the next.
  FeatureSet prev_features_;
  cv::Mat prev_left_;
  std::optional<WheelOdometrySample> last_odometry_;
  std::optional<PoseOdometrySample> last_pose_odometry_;
  std::optional<Eigen::Isometry3d> gt_origin_inv_;
  Eigen::Isometry3d last_pose_ = Eigen::Isometry3d::Identity();
  // The robot's motion over the previous frame, for the constant-velocity prior of sequences
  // without wheel odometry.
  std::optional<Eigen::Isometry3d> last_motion_;
  int64_t next_id_ = 0;
};

PipelineRun::PipelineRun(const PipelineConfig& pipeline, const DatasetSpec& dataset,
                         const PluginRegistry& registry, const RunOptions& options)
    : pipeline_(pipeline), dataset_(dataset), options_(options), map_(options.map_voxel_m) {
  // Fail on an unusable output folder before any work is done.
  EnsureWritableDir(options.out_dir);
  source_ = registry.Create<Source>(dataset.source_plugin, dataset.params, DefaultHostServices());
  Guarded("source", dataset.source_plugin, -1, [&] { source_->Open(dataset.location); });
  info_ = source_->Info();
  faults_.emplace(dataset.faults, info_);
  calib_ = &faults_->calibration();
  CreatePlugins(registry);
  RefuseUnmetNeeds();
  if (detector_) replace_min_distance_px_ = static_cast<float>(detector_->MinDistancePx());

  summary_.out_dir = options.out_dir;
  summary_.sequence_name = info_.name;
  summary_.has_groundtruth = info_.has_groundtruth;
  summary_.odometry_note = info_.odometry_simulated ? info_.odometry_note : "";
  summary_.convention = info_.trajectory;
  summary_.motion_prior = info_.robot               ? "wheel odometry"
                          : info_.has_pose_odometry ? "odometry poses (their increments)"
                                                    : "constant velocity (no wheel odometry: the "
                                                      "previous frame's motion)";
  for (const StageConfig& s : pipeline.stereo) summary_.stage_names.push_back(s.plugin);
}

void PipelineRun::CreatePlugins(const PluginRegistry& registry) {
  const HostServices& host = DefaultHostServices();
  if (pipeline_.detector) {
    detector_ =
        registry.Create<Detector>(pipeline_.detector->plugin, pipeline_.detector->params, host);
  }
  for (const StageConfig& s : pipeline_.stereo) {
    stereo_.push_back(registry.Create<StereoMatcher>(s.plugin, s.params, host));
    needs_right_features_ |=
        (stereo_.back().library().info().flags & SB_FLAG_NEEDS_RIGHT_FEATURES) != 0;
  }
  if (detector_ && needs_right_features_) {
    const bool threaded = options_.right_detection_thread;
    if (threaded) {
      right_detector_ =
          registry.Create<Detector>(pipeline_.detector->plugin, pipeline_.detector->params, host);
    }
    right_detection_.emplace(threaded ? right_detector_.get() : detector_.get(), detector_.name(),
                             threaded);
  }
  if (pipeline_.tracker) {
    tracker_ = registry.Create<Tracker>(pipeline_.tracker->plugin, pipeline_.tracker->params, host);
  }
  if (pipeline_.estimator) {
    estimator_ =
        registry.Create<Estimator>(pipeline_.estimator->plugin, pipeline_.estimator->params, host);
  }
  fusion_ = registry.Create<Fusion>(pipeline_.fusion.plugin, pipeline_.fusion.params, host);
}

// Refuses before the first frame what the sequence cannot feed.
void PipelineRun::RefuseUnmetNeeds() const {
  const std::vector<PluginNeeds> needs =
      CollectNeeds(detector_, stereo_, tracker_, estimator_, fusion_);
  const std::vector<std::string> unmet = UnmetNeeds(needs, pipeline_, info_, dataset_.text);
  if (unmet.empty()) return;
  std::string message;
  for (const std::string& u : unmet) {
    message += (message.empty() ? "" : "\n") +
               (pipeline_.file.empty() ? pipeline_.name : pipeline_.file) + ": " + u;
  }
  throw Error(ErrorCode::kConfig, message);
}

// The next frame the fault injector lets through; false at the end.
bool PipelineRun::ReadFrame(int64_t frame_start_ns, internal::FramePrefetcher* prefetcher,
                            FrameState* s) {
  Beat("source", dataset_.source_plugin);
  bool more = prefetcher->Next(s->n, &s->item, &s->rec.decode_ms);
  while (more && !faults_->Apply(&s->item))
    more = prefetcher->Next(s->n, &s->item, &s->rec.decode_ms);
  s->rec.wait_ms = MsSince(frame_start_ns);
  if (!more) return false;
  s->rec.index = s->item.frame.index;
  s->rec.t_ns = s->item.frame.t_ns;
  return true;
}

// The odometry's increment since the previous frame, whichever kind the sequence has: from the
// previous frame's last sample through this frame's. None on the first frame and until a first
// sample has been seen; the identity (samples = 0) for a frame that brought none.
void PipelineRun::MeasureOdometry(FrameState* s) const {
  if (s->first) return;
  if (info_.robot) {
    if (!last_odometry_) return;
    s->have_odometry = true;
    s->odometry.kind = OdometryIncrement::Kind::kTicks;
    s->odometry.samples = static_cast<int>(s->item.odometry.size());
    if (!s->item.odometry.empty()) {
      s->odometry.robot_prev_from_robot_cur =
          IntegrateOdometry(*info_.robot, *last_odometry_, s->item.odometry);
    }
  } else if (info_.has_pose_odometry && last_pose_odometry_) {
    s->have_odometry = true;
    s->odometry = PoseOdometryIncrement(*last_pose_odometry_, s->item.pose_odometry);
  }
}

// Prior of the camera motion since the previous frame: the odometry's (a frame that brought no
// odometry sample gets none), or without odometry the previous frame's motion (constant
// velocity; none on the first two frames).
void PipelineRun::PredictMotion(FrameState* s) const {
  if (info_.robot || info_.has_pose_odometry) {
    if (s->have_odometry && s->odometry.samples > 0) {
      s->cam_prior =
          CamMotionFromRobotMotion(calib_->robot_from_cam, s->odometry.robot_prev_from_robot_cur);
    }
  } else if (!s->first && last_motion_) {
    s->cam_prior = CamMotionFromRobotMotion(calib_->robot_from_cam, *last_motion_);
  }
}

// Detection in the left image (and, on its thread, the right), tracking, disparity prediction,
// replenishment, then the stereo chain with the right detections.
void PipelineRun::DetectAndTrack(FrameState* s) {
  const StereoFrame& frame = s->item.frame;
  FrameRecord& rec = s->rec;
  FeatureSet detections;
  int64_t t0 = SteadyNowNs();
  Beat("detector", detector_.name());
  if (right_detection_) right_detection_->Start(frame.right, s->n);
  Guarded("detector", detector_.name(), s->n,
          [&] { detector_->Detect(frame.left, cv::Mat(), detector_->TargetCount(), &detections); });
  rec.detected = static_cast<int>(detections.size());
  rec.detect_ms = MsSince(t0);

  t0 = SteadyNowNs();
  if (tracker_ && !s->first && !prev_features_.features.empty()) {
    TrackInput in;
    in.prev_image = &prev_left_;
    in.image = &frame.left;
    in.prev = &prev_features_;
    in.detections = &detections;
    in.calibration = calib_;
    in.cam_prev_from_cam_cur_prior = s->cam_prior;
    Beat("tracker", tracker_.name());
    Guarded("tracker", tracker_.name(), s->n, [&] { tracker_->Track(in, &s->features); });
    internal::PredictDisparities(prev_features_, s->cam_prior, calib_->rectified, &s->features);
    rec.tracked = static_cast<int>(s->features.size());
  }
  rec.track_ms = MsSince(t0);
  rec.replaced =
      internal::Replenish(detections, detector_->TargetCount(),
                          tracker_ ? replace_min_distance_px_ : 0.0f, &next_id_, &s->features);

  // The right detections (ready, or still running on their thread): the wait counts as
  // detection time.
  FeatureSet right_features;
  if (right_detection_) {
    t0 = SteadyNowNs();
    Beat("detector", detector_.name());
    right_detection_->Finish(&right_features);
    rec.detected_right = static_cast<int>(right_features.size());
    rec.detect_ms += MsSince(t0);
  }
  MatchStereo(right_features, s);
}

// The stereo chain (each plugin on what the earlier ones left unmatched), then triangulation.
void PipelineRun::MatchStereo(const FeatureSet& right_features, FrameState* s) {
  FrameRecord& rec = s->rec;
  const int64_t t0 = SteadyNowNs();
  StereoInput stereo_in;
  stereo_in.frame = &s->item.frame;
  stereo_in.right_features = needs_right_features_ ? &right_features : nullptr;
  stereo_in.cam_prev_from_cam_cur_prior = s->cam_prior;
  rec.matched_by_stage.assign(stereo_.size(), 0);
  for (size_t k = 0; k < stereo_.size(); ++k) {
    Beat("stereo", stereo_[k].name());
    Guarded("stereo", stereo_[k].name(), s->n, [&] { stereo_[k]->Match(stereo_in, &s->features); });
    for (Feature& f : s->features.features) {
      if (f.has_right && f.matched_by < 0) {
        f.matched_by = static_cast<int>(k);
        ++rec.matched_by_stage[k];
      }
    }
  }
  rec.matched += internal::Triangulate(calib_->rectified, &s->features);
  for (const Feature& f : s->features.features) rec.points += f.has_point ? 1 : 0;
  rec.stereo_ms = MsSince(t0);
  // The true position of what each triangulated feature's left pixel sees, when the source
  // knows the depth.
  internal::CollectFeatureTruth(s->features, s->item.left_depth_gt, s->item.frame.index, *calib_,
                                &summary_.feature_truth);
}

void PipelineRun::Estimate(FrameState* s) {
  FrameRecord& rec = s->rec;
  const int64_t t0 = SteadyNowNs();
  EstimatorInput in;
  in.frame = &s->item.frame;
  in.prev = &prev_features_;
  in.cur = &s->features;
  in.cam_prev_from_cam_cur_prior = s->cam_prior;
  if (!s->first) {
    in.cam_first_from_cam_prev_fused =
        calib_->robot_from_cam.inverse() * last_pose_ * calib_->robot_from_cam;
  }
  Beat("estimator", estimator_.name());
  const MotionEstimate est =
      Guarded("estimator", estimator_.name(), s->n, [&] { return estimator_->Estimate(in); });
  rec.estimate_ms = MsSince(t0);
  rec.estimate_valid = est.valid && !s->first;
  rec.estimate_used = est.used;
  rec.estimate_inliers = est.inliers;
  rec.estimate_fitness = est.fitness;
  if (!est.valid) rec.estimate_reason = est.reason;
  // A numerically broken estimate (non-finite pose, non-finite or singular covariance) is
  // refused here and counted, so no fusion plugin ever sees it.
  const bool finite = est.cam_prev_from_cam_cur.matrix().allFinite();
  const bool covariance_ok = !est.has_covariance || (est.covariance.allFinite() &&
                                                     est.covariance.llt().info() == Eigen::Success);
  rec.estimate_rejected = est.valid && !s->first && !(finite && covariance_ok);
  if (rec.estimate_rejected) {
    rec.estimate_valid = false;
    rec.estimate_reason = !finite ? "host: non-finite pose" : "host: singular covariance";
  }
  if (s->first) return;
  RobotMotionEstimate& vision = s->vision;
  s->have_vision = true;
  vision.valid = est.valid && finite && covariance_ok;
  vision.used = est.used;
  vision.robot_prev_from_robot_cur =
      RobotMotionFromCamMotion(calib_->robot_from_cam, est.cam_prev_from_cam_cur);
  vision.has_covariance = est.has_covariance;
  if (est.has_covariance) {
    vision.covariance = RobotMotionCovarianceFromCam(
        calib_->robot_from_cam, vision.robot_prev_from_robot_cur, est.covariance);
  }
}

void PipelineRun::Fuse(FrameState* s) {
  FrameRecord& rec = s->rec;
  const SourceFrame& item = s->item;
  const int64_t t0 = SteadyNowNs();
  FusionInput fin;
  fin.t_ns = item.frame.t_ns;
  fin.first_frame = s->first;
  fin.odometry = &item.odometry;
  fin.robot = info_.robot ? &*info_.robot : nullptr;
  fin.vision = s->have_vision ? &s->vision : nullptr;
  fin.odometry_increment = s->have_odometry ? &s->odometry : nullptr;
  std::vector<WheelOdometrySample> with_last;
  if (last_odometry_ && !item.odometry.empty()) {
    // Fusion integrates from the previous frame's last sample: hand it the full chain.
    with_last.reserve(item.odometry.size() + 1);
    with_last.push_back(*last_odometry_);
    with_last.insert(with_last.end(), item.odometry.begin(), item.odometry.end());
    fin.odometry = &with_last;
  }
  Beat("fusion", fusion_.name());
  const FusionOutput out =
      Guarded("fusion", fusion_.name(), s->n, [&] { return fusion_->Update(fin); });
  rec.fusion_ms = MsSince(t0);
  rec.vision_used = out.vision_used;
  rec.vision_rejected = out.vision_rejected;
  rec.covariance_xy_theta = out.covariance_xy_theta;
  s->world_from_robot = out.world_from_robot;
  if (!s->world_from_robot.matrix().allFinite()) {
    // Never a non-finite pose in the trajectory: fall back to the odometry prediction from
    // the last good pose (or hold it without odometry), and count the frame.
    rec.fusion_fallback = true;
    const Eigen::Isometry3d increment =
        s->have_odometry ? s->odometry.robot_prev_from_robot_cur : Eigen::Isometry3d::Identity();
    s->world_from_robot = last_pose_ * increment;
  }
}

// The frame's pose, ground truth and map points into the summary, and what the next frame needs
// of this one.
void PipelineRun::Record(FrameState* s) {
  const Eigen::Isometry3d& world_from_robot = s->world_from_robot;
  const SourceFrame& item = s->item;
  FrameRecord& rec = s->rec;
  if (!s->first) last_motion_ = last_pose_.inverse() * world_from_robot;
  last_pose_ = world_from_robot;
  PoseToXyzRpy(world_from_robot, &rec.x_m, &rec.y_m, &rec.z_m, &rec.roll_rad, &rec.pitch_rad,
               &rec.yaw_rad);
  summary_.estimate.push_back(TimedPose{item.frame.t_ns, world_from_robot});
  if (item.world_from_robot_gt) {
    if (!gt_origin_inv_) {
      gt_origin_inv_ = item.world_from_robot_gt->inverse();
      summary_.groundtruth_anchor = *item.world_from_robot_gt;
      summary_.groundtruth_anchor_index = summary_.estimate.size() - 1;
    }
    summary_.groundtruth.push_back(
        TimedPose{item.frame.t_ns, *gt_origin_inv_ * *item.world_from_robot_gt});
  }

  // Feature map in the world frame of the estimate.
  const Eigen::Isometry3d world_from_cam = world_from_robot * calib_->robot_from_cam;
  for (const Feature& f : s->features.features) {
    if (!f.has_point) continue;
    const char* origin = f.tracked ? "tracked" : ToString(f.origin);
    map_.Add(world_from_cam * f.cam_point, origin, item.frame.index);
  }

  if (!item.odometry.empty()) last_odometry_ = item.odometry.back();
  if (!item.pose_odometry.empty()) last_pose_odometry_ = item.pose_odometry.back();
  prev_features_ = std::move(s->features);
  prev_left_ = item.frame.left;
}

RunSummary PipelineRun::Run() {
  Progress progress(options_.progress, options_.max_frames > 0 && info_.num_frames > 0
                                           ? std::min(options_.max_frames, info_.num_frames)
                                           : std::max(options_.max_frames, info_.num_frames));
  const int64_t run_start_ns = SteadyNowNs();
  // One SourceFrame for the whole run: its images' buffers are reused from frame to frame.
  FrameState s;
  internal::FramePrefetcher prefetcher(source_.get(), dataset_.source_plugin,
                                       options_.prefetch_frames);
  for (int64_t n = 0; options_.max_frames < 0 || n < options_.max_frames; ++n) {
    const int64_t frame_start_ns = SteadyNowNs();
    if (options_.heartbeat) options_.heartbeat->StartFrame(n, frame_start_ns);
    s.n = n;
    s.first = (n == 0);
    s.rec = FrameRecord();
    s.cam_prior.reset();
    s.odometry = OdometryIncrement();
    s.have_odometry = false;
    s.features = FeatureSet();
    s.vision = RobotMotionEstimate();
    s.have_vision = false;
    if (!ReadFrame(frame_start_ns, &prefetcher, &s)) break;
    MeasureOdometry(&s);
    PredictMotion(&s);
    if (detector_) DetectAndTrack(&s);
    if (estimator_) Estimate(&s);
    Fuse(&s);
    Record(&s);
    s.rec.total_ms = MsSince(frame_start_ns);
    if (options_.on_frame) options_.on_frame(s.rec);
    summary_.records.push_back(std::move(s.rec));
    ++summary_.frames;
    progress.Update(summary_.frames);
  }
  if (options_.heartbeat) options_.heartbeat->Idle();
  progress.Finish();
  summary_.wall_s = (SteadyNowNs() - run_start_ns) * 1e-9;
  summary_.fps = summary_.wall_s > 0 ? summary_.frames / summary_.wall_s : 0.0;
  summary_.peak_rss_kb = PeakRssKb();
  if (summary_.frames == 0) {
    throw Error(ErrorCode::kInput, "dataset '" + dataset_.text + "' delivered no frames");
  }
  if (estimator_) {
    // The estimator's map is in the first camera's frame; the world is the first robot frame.
    const std::vector<Eigen::Vector3d> points =
        Guarded("estimator", estimator_.name(), summary_.frames - 1,
                [&] { return estimator_->MapPoints(); });
    summary_.estimator_map.reserve(points.size());
    for (const Eigen::Vector3d& p : points) {
      summary_.estimator_map.push_back(calib_->robot_from_cam * p);
    }
  }
  WriteOutputs();
  return std::move(summary_);
}

void PipelineRun::WriteOutputs() {
  RunManifestInputs manifest;
  manifest.pipeline = &pipeline_;
  manifest.dataset = &dataset_;
  manifest.info = &info_;
  manifest.command_line = options_.command_line;
  manifest.git_revision = options_.git_revision;
  manifest.before_manifest = options_.before_manifest;
  manifest.skipped = source_->Skipped();
  manifest.faults = faults_->Describe();
  if (faults_->active()) {
    manifest.faults += "; dropped frames " + std::to_string(faults_->dropped_frames()) +
                       ", slip events " + std::to_string(faults_->slip_events()) +
                       ", lost encoder increments " + std::to_string(faults_->dropped_increments());
  }
  auto add_plugin = [&](const char* stage, const PluginLibrary& lib) {
    manifest.plugins.push_back(
        {stage, lib.info().name, lib.info().version, lib.path(), lib.info().build_fingerprint});
  };
  add_plugin("source", source_.library());
  if (detector_) add_plugin("detector", detector_.library());
  for (const auto& s : stereo_) add_plugin("stereo", s.library());
  if (tracker_) add_plugin("tracker", tracker_.library());
  if (estimator_) add_plugin("estimator", estimator_.library());
  add_plugin("fusion", fusion_.library());
  WriteRunFolder(summary_, map_.points(), manifest);
}

}  // namespace

RunSummary RunPipeline(const PipelineConfig& pipeline, const DatasetSpec& dataset,
                       const PluginRegistry& registry, const RunOptions& options) {
  PipelineRun run(pipeline, dataset, registry, options);
  return run.Run();
}

}  // namespace stereobench
