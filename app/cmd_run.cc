// `stereobench run PIPELINE --dataset SPEC --out DIR`: one pipeline over one dataset.
#include "cli.h"
#include "commands.h"
#include "git_revision.h"
#include "stereobench/error.h"
#include "stereobench/host/dataset_spec.h"
#include "stereobench/host/loader.h"
#include "stereobench/host/metrics.h"
#include "stereobench/host/pipeline_config.h"
#include "stereobench/host/runner.h"
#include "stereobench/host_services.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace stereobench {
namespace {

constexpr const char* kUsage =
    "usage: stereobench run PIPELINE --dataset SPEC --out DIR [--max-frames N]\n"
    "                       [--plugin-path DIR]... [--quiet] [--progress bar|lines]\n"
    "                       [--frame-timeout S] [--detect-threads 1|2] [--force]\n"
    "  SPEC: synthetic:NAME?seed=N&key=value, native:DIR, kitti:DIR, euroc:DIR\n"
    "  --out DIR          new, empty, or a run folder (one with manifest.yaml, or only\n"
    "                     a run's files); never the dataset's folder, inside it or\n"
    "                     around it. A previous run's files there are removed first\n"
    "                     (manifest.yaml first); other files are left alone\n"
    "  --force            write into a DIR that holds other files too (not a run\n"
    "                     folder); a run's own files there are replaced\n"
    "  --frame-timeout S  stop with exit code 7 when one frame takes longer than S s\n"
    "                     (a hung plugin); the message names the frame and plugin\n"
    "  --detect-threads 2 the right image's detection on a thread of its own (the\n"
    "                     default; for matchers that need right features), 1: none\n"
    "exit status: 0 done, 2 bad pipeline, option, spec or --out folder, 3 bad input\n"
    "             data, 4 plugin failure, 5 an output that cannot be written (the\n"
    "             message names it; no manifest.yaml then), 7 --frame-timeout\n";

// Watches a run's heartbeat on its own thread: when one frame has been in progress for longer
// than the limit, it says which frame and plugin call, and ends the process with exit code 7
// (ErrorCode::kTimeout). A hung plugin call cannot be interrupted from outside, so ending the
// process is the only way out; the run folder then has no manifest (it is written last), and
// every file already written is complete (each is written under a temporary name and renamed).
class FrameWatchdog {
 public:
  FrameWatchdog(const RunHeartbeat& heartbeat, double limit_s)
      : heartbeat_(heartbeat), limit_ns_(static_cast<int64_t>(limit_s * 1e9)), limit_s_(limit_s) {
    thread_ = std::thread([this] { Watch(); });
  }
  ~FrameWatchdog() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }

 private:
  void Watch() {
    std::unique_lock<std::mutex> lock(mutex_);
    const auto period =
        std::chrono::milliseconds(std::clamp<int64_t>(limit_ns_ / 20000000, 5, 100));
    while (!cv_.wait_for(lock, period, [this] { return stop_; })) {
      const RunHeartbeat::State s = heartbeat_.Read();
      if (s.frame_start_ns == 0 || SteadyNowNs() - s.frame_start_ns <= limit_ns_) continue;
      std::fprintf(stderr,
                   "stereobench run: frame %lld ran past the %g s frame limit (--frame-timeout) "
                   "in %s plugin '%s'; stopping\n",
                   static_cast<long long>(s.frame), limit_s_, s.stage.c_str(), s.plugin.c_str());
      std::fflush(stderr);
      std::_Exit(static_cast<int>(ErrorCode::kTimeout));
    }
  }

  const RunHeartbeat& heartbeat_;
  const int64_t limit_ns_;
  const double limit_s_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

// The folders a dataset spec reads: the location of a file-based source.
std::vector<InputLocation> DatasetInputs(const DatasetSpec& dataset) {
  std::vector<InputLocation> inputs;
  const std::string& source = dataset.source_plugin;
  if ((source == "native" || source == "kitti" || source == "euroc") && !dataset.location.empty()) {
    inputs.push_back({"--dataset " + dataset.text, dataset.location});
  }
  return inputs;
}

}  // namespace

int CmdRun(const Args& args) {
  std::string pipeline_file, dataset_text, out_dir;
  std::vector<std::string> plugin_dirs;
  std::optional<std::string> max_frames, frame_timeout, detect_threads, progress;
  bool force = false, quiet = false;
  CommandLine cli("stereobench run", kUsage);
  cli.Positional("PIPELINE", &pipeline_file);
  cli.Value("--dataset", &dataset_text);
  cli.Value("--out", &out_dir);
  cli.Repeated("--plugin-path", &plugin_dirs);
  cli.Value("--max-frames", &max_frames);
  cli.Value("--frame-timeout", &frame_timeout);
  cli.Value("--detect-threads", &detect_threads);
  const CLI::Option* progress_option = cli.Value("--progress", &progress);
  cli.Flag("--force", &force);
  const CLI::Option* quiet_option = cli.Flag("--quiet,-q", &quiet);
  if (const int rc = cli.Parse(args); rc >= 0) return rc;

  RunOptions options;
  double frame_timeout_s = 0;
  if (max_frames && !ParseIntegerFlag("run", "--max-frames", *max_frames, 1, &options.max_frames)) {
    return 2;
  }
  if (frame_timeout &&
      !ParseNumberFlag("run", "--frame-timeout", *frame_timeout, 0.001, &frame_timeout_s)) {
    return 2;
  }
  if (detect_threads && !ParseDetectThreadsFlag("run", "--detect-threads", *detect_threads,
                                                &options.right_detection_thread)) {
    return 2;
  }
  // Of --quiet and --progress, the last one given decides.
  const CLI::Option* progress_last = nullptr;
  for (const CLI::Option* o : cli.parse_order()) {
    if (o == progress_option || o == quiet_option) progress_last = o;
  }
  if (progress) {
    if (*progress == "bar") {
      options.progress = ProgressMode::kBar;
    } else if (*progress == "lines") {
      options.progress = ProgressMode::kLines;
    } else {
      return cli.UsageError("--progress: expected bar or lines, got '" + *progress + "'");
    }
  }
  if (progress_last == quiet_option) options.progress = ProgressMode::kNone;
  if (pipeline_file.empty() || dataset_text.empty() || out_dir.empty()) {
    return cli.UsageError("PIPELINE, --dataset and --out are required");
  }

  options.out_dir = out_dir;
  options.git_revision = STEREOBENCH_GIT_REVISION;
  options.command_line = "stereobench run";
  for (const std::string& a : args) options.command_line += " " + a;

  PluginRegistry registry;
  registry.Scan(PluginRegistry::DefaultSearchPath(plugin_dirs));
  for (const std::string& r : registry.refusals()) {
    std::fprintf(stderr, "warning: plugin refused: %s\n", r.c_str());
  }
  const PipelineConfig pipeline = LoadPipeline(pipeline_file, registry);
  const DatasetSpec dataset = ParseDatasetSpec(dataset_text, registry);
  // Before anything is written: the output folder must not hold the input, nor files that are
  // not a run's (the pipeline file itself may sit there).
  RefuseOutputOverlappingInputs("--out", out_dir, DatasetInputs(dataset));
  if (!force) {
    RefuseForeignOutputFolder("--out", out_dir, pipeline_file,
                              "choose a new or empty folder, or pass --force to write the run's "
                              "files into it");
  }
  // The map goes into the folder before the manifest, so that a folder with a manifest is
  // complete, map included; a map that cannot be written fails the run (exit 5).
  bool exported = false;
  options.before_manifest = [&exported](const std::string& dir, size_t map_points) {
    std::vector<ExtraRunFile> files;
    if (map_points > 0 && ExportRunMap(dir)) {
      exported = true;
      const char* frame = "robot world (as map_points.csv)";
      files = {{"map.ply", frame}, {"map.pcd", frame}};
    }
    return files;
  };
  RunHeartbeat heartbeat;
  RunSummary summary;
  {
    std::unique_ptr<FrameWatchdog> watchdog;
    if (frame_timeout_s > 0) {
      options.heartbeat = &heartbeat;
      watchdog = std::make_unique<FrameWatchdog>(heartbeat, frame_timeout_s);
    }
    summary = RunPipeline(pipeline, dataset, registry, options);
  }

  std::printf("pipeline   %s (%s)\n", pipeline.name.c_str(), pipeline_file.c_str());
  std::printf("dataset    %s (%s)\n", summary.sequence_name.c_str(), dataset_text.c_str());
  if (!summary.odometry_note.empty()) {
    std::printf("odometry   %s\n", summary.odometry_note.c_str());
  } else if (summary.motion_prior != "wheel odometry") {
    std::printf("odometry   none: vision only, prior %s\n", summary.motion_prior.c_str());
  }
  std::printf("frames     %lld in %.2f s: %.1f frames/s, peak RSS %.0f MB\n",
              static_cast<long long>(summary.frames), summary.wall_s, summary.fps,
              summary.peak_rss_kb / 1024.0);
  if (summary.has_groundtruth && !summary.groundtruth.empty()) {
    const AteResult ate = ComputeAte(summary.groundtruth, summary.estimate, AteOptions{});
    std::printf(
        "ATE        RMSE %.4f m, mean %.4f m, median %.4f m, max %.4f m "
        "(SE(3) Umeyama, %zu poses)\n",
        ate.translation_m.rmse, ate.translation_m.mean, ate.translation_m.median,
        ate.translation_m.max, ate.matched);
  } else {
    std::printf("ATE        no ground truth in this dataset\n");
  }
  std::printf(
      "results    %s/ (manifest.yaml, trajectory.tum, trajectory.kitti, trajectory_robot.tum, "
      "frames.csv, map_points.csv%s)\n",
      out_dir.c_str(), exported ? ", map.ply, map.pcd" : "");
  std::printf("frame      trajectory.tum, trajectory.kitti%s: %s\n",
              summary.has_groundtruth ? ", groundtruth.tum, groundtruth.kitti" : "",
              summary.convention.description.c_str());
  return 0;
}

}  // namespace stereobench
