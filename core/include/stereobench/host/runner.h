// Running one pipeline over one dataset: the frame loop, per-stage timing and counts, and the
// run folder (manifest.yaml, trajectory.tum, trajectory.kitti, groundtruth.tum, frames.csv,
// map_points.csv).
#ifndef STEREOBENCH_HOST_RUNNER_H_
#define STEREOBENCH_HOST_RUNNER_H_

#include "stereobench/host/dataset_spec.h"
#include "stereobench/host/loader.h"
#include "stereobench/host/pipeline_config.h"
#include "stereobench/host/run_outputs.h"
#include "stereobench/types.h"

#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace stereobench {

enum class ProgressMode {
  kAuto,   // a bar when stderr is a terminal, periodic lines otherwise
  kBar,    // a one-line bar redrawn in place
  kLines,  // a plain line every few seconds
  kNone,   // --quiet
};

// Where a run is, for a watchdog on another thread (`stereobench run --frame-timeout`): the frame
// being processed, when it started, and the plugin call in progress. The runner updates it before
// every plugin call; Read() may be called from any thread.
class RunHeartbeat {
 public:
  struct State {
    int64_t frame = -1;          // -1 before the first frame and after the last
    int64_t frame_start_ns = 0;  // steady clock (SteadyNowNs); 0 when no frame is in progress
    std::string stage;           // "source", "detector", "tracker", "stereo", ...
    std::string plugin;          // the plugin's name
  };
  void StartFrame(int64_t frame, int64_t now_ns);
  void Enter(const char* stage, const std::string& plugin);
  void Idle();
  State Read() const;

 private:
  mutable std::mutex mutex_;
  State state_;
};

struct RunOptions {
  std::string out_dir;      // created if missing; must be writable
  int64_t max_frames = -1;  // stop after this many frames; -1 = all
  ProgressMode progress = ProgressMode::kAuto;
  std::string command_line;              // echoed into the manifest
  std::string git_revision = "unknown";  // of the build, echoed into the manifest
  // Voxel size of the exported feature map (map_points.csv): one point per voxel keeps the file
  // bounded on long runs.
  double map_voxel_m = 0.05;
  // Frames read ahead by a decoding thread (0: decode on the processing thread).
  int prefetch_frames = 2;
  // For stereo matchers that need right-image features: detect them on a thread of their own,
  // with a second detector instance, while the processing thread detects and tracks in the left
  // image (false: both on the processing thread). The results are the same either way.
  bool right_detection_thread = true;
  // Called on the processing thread after each frame (live status lines); may be empty.
  std::function<void(const struct FrameRecord&)> on_frame;
  // Updated as the run goes, when non-null (see RunHeartbeat).
  RunHeartbeat* heartbeat = nullptr;
  // Passed to WriteRunFolder (RunManifestInputs::before_manifest): files the caller writes into
  // the run folder before the manifest (`stereobench run`'s map export). May be empty.
  std::function<std::vector<ExtraRunFile>(const std::string& dir, size_t map_points)>
      before_manifest;
};

// Per-frame record; one row of frames.csv.
struct FrameRecord {
  int64_t index = 0;
  int64_t t_ns = 0;
  int detected = 0;        // detections in the left image
  int detected_right = 0;  // detections in the right image (stereo stages that need them)
  int tracked = 0;         // features carried over by the tracker
  int replaced = 0;        // new detections added to keep the target count (frame 0: all kept ones)
  std::vector<int> matched_by_stage;  // per stereo-chain plugin
  int matched = 0;                    // total with a right correspondence
  int points = 0;                     // triangulated 3D points
  bool estimate_valid = false;
  bool estimate_rejected = false;  // valid but non-finite or with a singular covariance: refused
  bool fusion_fallback = false;    // fusion gave a non-finite pose: odometry prediction used
  int estimate_used = 0;
  int estimate_inliers = 0;
  double estimate_fitness = 0.0;
  // Why the estimate is invalid (MotionEstimate::reason, or the host's refusal); empty when valid.
  std::string estimate_reason;
  bool vision_used = false;
  bool vision_rejected = false;
  // The fusion's covariance of (x, y, yaw) of world_from_robot (FusionOutput::covariance_xy_theta;
  // m^2, m rad, rad^2), zero when the fusion gives none.
  Eigen::Matrix3d covariance_xy_theta = Eigen::Matrix3d::Zero();
  // world_from_robot: position (m) and orientation as yaw, pitch, roll (rad; R = Rz Ry Rx).
  double x_m = 0, y_m = 0, z_m = 0, roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
  // Milliseconds: source (decode; on the prefetch thread when there is one), the wait for the
  // frame on the processing thread, detect (the left image's, plus the right image's or, when it
  // has its own thread, the wait for it after tracking), track, stereo, estimate, fusion, and the
  // whole frame on the processing thread (wait included).
  double decode_ms = 0, wait_ms = 0, detect_ms = 0, track_ms = 0, stereo_ms = 0, estimate_ms = 0,
         fusion_ms = 0, total_ms = 0;
};

// A triangulated feature of a frame whose source knows the true depth (SourceFrame::
// left_depth_gt): its measured position and the true position of the surface its left pixel sees,
// both in that frame's robot frame (x forward, y left, z up; origin on the ground).
struct FeatureTruth {
  int64_t frame = 0;
  int64_t id = -1;
  float u_px = 0, v_px = 0;  // left image
  Eigen::Vector3d measured = Eigen::Vector3d::Zero();
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
};

struct RunSummary {
  std::string out_dir;
  std::string sequence_name;
  int64_t frames = 0;
  double wall_s = 0.0;
  double fps = 0.0;  // frames per second of processing, decode included
  bool has_groundtruth = false;
  std::vector<TimedPose> estimate;     // world_from_robot
  std::vector<TimedPose> groundtruth;  // world_from_robot, re-based to start at the identity
  // The frame of the trajectory files (the dataset's ground truth's), and the source's ground
  // truth (SourceFrame::world_from_robot_gt, not re-based) at the first frame that has it, with
  // that frame's index in `estimate`: what EstimateInFileFrame anchors the estimate with.
  TrajectoryConvention convention;
  std::optional<Eigen::Isometry3d> groundtruth_anchor;
  size_t groundtruth_anchor_index = 0;
  // How the estimator's and tracker's motion prior was made: "wheel odometry", "constant
  // velocity (no wheel odometry)".
  std::string motion_prior;
  std::vector<FrameRecord> records;
  std::vector<std::string> stage_names;  // stereo-chain plugin names, for the matched columns
  std::string odometry_note;             // non-empty when encoders were simulated
  int64_t peak_rss_kb = 0;
  // Per frame with a ground-truth depth image: its triangulated features, measured and true.
  std::vector<FeatureTruth> feature_truth;
  // The estimator's own map at the end of the run (Estimator::MapPoints), in the robot world
  // (as `estimate`); empty when the estimator keeps none. Written as estimator_map.csv.
  std::vector<Eigen::Vector3d> estimator_map;
};

// What one plugin of a pipeline needs: its library's SB_FLAG_NEEDS_* flags and its instance's
// Plugin::Needs().
struct PluginNeeds {
  std::string stage;  // "detector", "stereo", ...
  std::string plugin;
  uint32_t flags = 0;
};

// One message per need that the sequence (or the pipeline) cannot meet, e.g. "estimator icp_map
// needs wheel odometry; kitti:...?simulate_encoders=false has none". Empty when all are met.
// `run` refuses such a pipeline before its first frame (exit 2); `validate --dataset` reports it.
std::vector<std::string> UnmetNeeds(const std::vector<PluginNeeds>& plugins,
                                    const PipelineConfig& pipeline, const SequenceInfo& info,
                                    const std::string& dataset_text);

// UnmetNeeds of `pipeline` on `dataset`: opens the source and creates every plugin (nothing is
// run). Throws what opening or creating throws.
std::vector<std::string> CheckNeeds(const PipelineConfig& pipeline, const DatasetSpec& dataset,
                                    const PluginRegistry& registry);

// Runs `pipeline` on `dataset` with plugins from `registry` and writes the run folder. Throws
// Error naming the stage, plugin and frame when a plugin fails; files already written stay
// complete (every file is written under a temporary name and renamed).
RunSummary RunPipeline(const PipelineConfig& pipeline, const DatasetSpec& dataset,
                       const PluginRegistry& registry, const RunOptions& options);

// Peak resident set size of this process in kB (VmHWM), 0 when unknown.
int64_t PeakRssKb();

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_RUNNER_H_
