// Running one pipeline over one dataset: the frame loop, per-stage timing and counts, and the
// run folder (manifest.yaml, trajectory.tum, trajectory.kitti, groundtruth.tum, frames.csv,
// map_points.csv).
#ifndef STEREOBENCH_HOST_RUNNER_H_
#define STEREOBENCH_HOST_RUNNER_H_

#include "stereobench/host/dataset_spec.h"
#include "stereobench/host/loader.h"
#include "stereobench/host/pipeline_config.h"
#include "stereobench/host/run_outputs.h"
#include "stereobench/host/run_record.h"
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
  std::function<void(const FrameRecord&)> on_frame;
  // Updated as the run goes, when non-null (see RunHeartbeat).
  RunHeartbeat* heartbeat = nullptr;
  // Passed to WriteRunFolder (RunManifestInputs::before_manifest): files the caller writes into
  // the run folder before the manifest (`stereobench run`'s map export). May be empty.
  std::function<std::vector<ExtraRunFile>(const std::string& dir, size_t map_points)>
      before_manifest;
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
