// `stereobench live PIPELINE --camera SPEC ...`: a pipeline on a live stereo camera and wheel
// encoders, through the `live` source plugin and the ordinary runner. Ctrl-C ends the sequence
// cleanly: the handler writes to a pipe whose read end the source polls (stop_fd), so the runner
// sees the end of the sequence and writes the run folder; a second Ctrl-C kills at once.
#include "cli.h"
#include "commands.h"
#include "git_revision.h"
#include "stereobench/error.h"
#include "stereobench/host/dataset_spec.h"
#include "stereobench/host/loader.h"
#include "stereobench/host/pipeline_config.h"
#include "stereobench/host/runner.h"

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fcntl.h>
#include <filesystem>
#include <optional>
#include <string>
#include <unistd.h>
#include <utility>
#include <vector>

namespace stereobench {
namespace {

constexpr const char* kUsage =
    "usage: stereobench live PIPELINE --camera SPEC [--odometry SPEC] [--calib FILE]\n"
    "                        [--robot FILE] [--record DIR] [--duration S] [--out DIR]\n"
    "                        [--fps HZ] [--realtime on|off] [--set KEY=VALUE]...\n"
    "                        [--max-frames N] [--plugin-path DIR]... [--quiet]\n"
    "                        [--detect-threads 1|2]\n"
    "  --camera    left=/dev/video0,right=/dev/video1 | sbs=/dev/video0 (or files, image\n"
    "              patterns like frames/left_%06d.png, stream URLs)\n"
    "  --odometry  serial:/dev/ttyUSB0?baud=115200&protocol=line | "
    "udp:0.0.0.0:5600?protocol=binary\n"
    "  --set       any parameter of the live source (stereobench plugins): width, height,\n"
    "              exposure, max_skew_ms, frame_timeout_s, ...\n"
    "  --detect-threads  2 (default): the right image's detection, for matchers that need\n"
    "              right features, on a thread of its own; 1: none\n"
    "  --record    a new or empty folder, outside --out\n"
    "  --out       a new or empty folder or a run folder (default runs/live-DATE-TIME),\n"
    "              outside --record and the camera's image folders\n"
    "  Ctrl-C ends the run cleanly (outputs and recording are written); twice kills it.\n";

int g_stop_write_fd = -1;

extern "C" void OnStopSignal(int) {
  if (g_stop_write_fd >= 0) {
    const char byte = 1;
    // Async-signal-safe; the pipe is non-blocking, so a full pipe just means "already stopping".
    [[maybe_unused]] const ssize_t n = ::write(g_stop_write_fd, &byte, 1);
  }
}

// Installs the stop handler for SIGINT and SIGTERM; restores the previous ones on destruction.
class StopSignal {
 public:
  StopSignal() {
    if (::pipe2(fds_, O_CLOEXEC | O_NONBLOCK) != 0) {
      throw Error(ErrorCode::kIo, "stereobench live: cannot create the stop pipe");
    }
    g_stop_write_fd = fds_[1];
    struct sigaction sa = {};
    sa.sa_handler = &OnStopSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;  // the second signal takes the default action: terminate
    ::sigaction(SIGINT, &sa, &old_int_);
    ::sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignal() {
    ::sigaction(SIGINT, &old_int_, nullptr);
    ::sigaction(SIGTERM, &old_term_, nullptr);
    g_stop_write_fd = -1;
    ::close(fds_[0]);
    ::close(fds_[1]);
  }
  int read_fd() const { return fds_[0]; }

 private:
  int fds_[2] = {-1, -1};
  struct sigaction old_int_ = {};
  struct sigaction old_term_ = {};
};

// The folders of image files named in a --camera spec ("left=DIR/left_%06d.png,right=..."): the
// existing parent folder of each value.
std::vector<InputLocation> CameraFolders(const std::string& camera) {
  std::vector<InputLocation> folders;
  size_t begin = 0;
  while (begin <= camera.size()) {
    size_t end = camera.find(',', begin);
    if (end == std::string::npos) end = camera.size();
    const std::string item = camera.substr(begin, end - begin);
    const size_t eq = item.find('=');
    const std::filesystem::path value = item.substr(eq == std::string::npos ? 0 : eq + 1);
    std::error_code ec;
    if (value.has_parent_path() && std::filesystem::is_directory(value.parent_path(), ec)) {
      folders.push_back({"--camera " + item, value.parent_path().string()});
    }
    begin = end + 1;
  }
  return folders;
}

std::string DefaultOutDir() {
  const std::time_t now = std::time(nullptr);
  std::tm tm = {};
  ::localtime_r(&now, &tm);
  char buf[64];
  std::strftime(buf, sizeof(buf), "runs/live-%Y%m%d-%H%M%S", &tm);
  return buf;
}

}  // namespace

// The live status line: the source's text (fps in and out, dropped frames, encoder pose; read
// from a pipe) followed by the pipeline's features and fused pose. On a terminal it is redrawn
// in place; otherwise a line is printed whenever the source prints one (its own period).
class LiveStatus {
 public:
  ~LiveStatus() {
    if (Drain()) Print();  // the source's final line, written when it closed
    if (tty_ && printed_) std::fputc('\n', stderr);
    for (int fd : fds_) {
      if (fd >= 0) ::close(fd);
    }
  }
  void Open() {
    if (::pipe2(fds_, O_NONBLOCK | O_CLOEXEC) != 0) fds_[0] = fds_[1] = -1;
    tty_ = ::isatty(2) == 1;
  }
  int write_fd() const { return fds_[1]; }
  void Frame(const FrameRecord& r) {
    last_ = r;
    const bool new_line = Drain();
    const int64_t now = SteadyNowNs();
    if (tty_ ? now - last_ns_ >= 100'000'000 : new_line) {
      last_ns_ = now;
      Print();
    }
  }

 private:
  // Reads what the source wrote; true when a complete new line arrived.
  bool Drain() {
    bool complete = false;
    char buf[4096];
    ssize_t n;
    while (fds_[0] >= 0 && (n = ::read(fds_[0], buf, sizeof(buf))) > 0) {
      for (ssize_t i = 0; i < n; ++i) {
        const char c = buf[i];
        if (c == '\r' || c == '\n') {
          if (!pending_.empty()) {
            source_line_ = pending_;
            complete = true;
          }
          pending_.clear();
        } else if (c == '\033') {
          escape_ = true;
        } else if (escape_) {
          escape_ = (c == '[' || (c >= '0' && c <= '9'));  // drop "\033[K"
        } else {
          pending_ += c;
        }
      }
    }
    return complete;
  }
  void Print() {
    std::fprintf(stderr, "%s%s  features %d (matched %d)  pose x %.2f m y %.2f m yaw %.1f deg%s",
                 tty_ ? "\r" : "", source_line_.c_str(), last_.points, last_.matched, last_.x_m,
                 last_.y_m, last_.yaw_rad * 180.0 / M_PI, tty_ ? "\033[K" : "\n");
    printed_ = true;
  }

  int fds_[2] = {-1, -1};
  bool tty_ = false, printed_ = false, escape_ = false;
  std::string pending_, source_line_;
  FrameRecord last_;
  int64_t last_ns_ = 0;
};

int CmdLive(const Args& args) {
  std::string pipeline_file, camera, out_dir;
  std::vector<std::string> plugin_dirs, sets;
  std::optional<std::string> max_frames, detect_threads;
  std::string odometry, calib, robot, record, duration, fps, realtime;
  bool quiet = false;
  CommandLine cli("stereobench live", kUsage);
  cli.Positional("PIPELINE", &pipeline_file);
  cli.Value("--camera", &camera);
  // The options that become parameters of the live source, with the parameter's name.
  const std::vector<std::pair<const CLI::Option*, std::string>> source_options = {
      {cli.Value("--odometry", &odometry), "odometry"},
      {cli.Value("--calib", &calib), "calib"},
      {cli.Value("--robot", &robot), "robot"},
      {cli.Value("--record", &record), "record"},
      {cli.Value("--duration", &duration), "duration_s"},
      {cli.Value("--fps", &fps), "fps"},
      {cli.Value("--realtime", &realtime), "realtime"},
      {cli.Repeated("--set", &sets), ""},  // KEY=VALUE
  };
  cli.Value("--out", &out_dir);
  cli.Repeated("--plugin-path", &plugin_dirs);
  cli.Value("--max-frames", &max_frames);
  cli.Value("--detect-threads", &detect_threads);
  cli.Flag("--quiet,-q", &quiet);
  if (const int rc = cli.Parse(args); rc >= 0) return rc;

  RunOptions options;
  if (max_frames &&
      !ParseIntegerFlag("live", "--max-frames", *max_frames, 1, &options.max_frames)) {
    return 2;
  }
  if (detect_threads && !ParseDetectThreadsFlag("live", "--detect-threads", *detect_threads,
                                                &options.right_detection_thread)) {
    return 2;
  }
  // Live source parameters, as text, in the order given (the dataset text lists them so).
  std::vector<std::pair<std::string, std::string>> settings;
  size_t set_index = 0;
  for (const CLI::Option* given : cli.parse_order()) {
    for (const auto& [option, key] : source_options) {
      if (option != given) continue;
      if (!key.empty()) {
        const std::string value = cli.Results(option).back();
        if (key == "realtime") {
          if (value != "on" && value != "off") {
            return cli.UsageError("--realtime: expected on or off, got '" + value + "'");
          }
          settings.emplace_back(key, value == "on" ? "true" : "false");
        } else {
          settings.emplace_back(key, value);
        }
        continue;
      }
      const std::string kv = sets.at(set_index++);
      const size_t eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) {
        std::fprintf(stderr, "stereobench live: --set: expected KEY=VALUE, got '%s'\n", kv.c_str());
        return 2;
      }
      settings.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    }
  }
  if (pipeline_file.empty() || camera.empty()) {
    return cli.UsageError("PIPELINE and --camera are required");
  }
  if (out_dir.empty()) out_dir = DefaultOutDir();

  options.out_dir = out_dir;
  options.git_revision = STEREOBENCH_GIT_REVISION;
  options.command_line = "stereobench live";
  for (const std::string& a : args) options.command_line += " " + a;
  options.progress = ProgressMode::kNone;  // the live status line replaces the progress bar
  // No read-ahead: a prefetched frame would be stale by the time it is processed, and the
  // source's own newest-wins policy decides which frames the pipeline sees.
  options.prefetch_frames = 0;

  PluginRegistry registry;
  registry.Scan(PluginRegistry::DefaultSearchPath(plugin_dirs));
  for (const std::string& r : registry.refusals()) {
    std::fprintf(stderr, "warning: plugin refused: %s\n", r.c_str());
  }
  const StereobenchPluginInfo* live = registry.Find(SB_KIND_SOURCE, "live");
  if (live == nullptr) {
    throw Error(ErrorCode::kConfig, "the 'live' source plugin is not installed (sources found: " +
                                        ListNames(registry, SB_KIND_SOURCE) +
                                        "); build target sb_source_live");
  }
  const PipelineConfig pipeline = LoadPipeline(pipeline_file, registry);

  // Before anything is opened or written: the run folder must not hold the recording or the
  // camera's image files, nor files that are not a run's; a recording starts in an empty folder.
  std::vector<InputLocation> inputs = CameraFolders(camera);
  std::string record_dir;
  for (const auto& [key, value] : settings) {
    if (key == "record") record_dir = value;
  }
  if (!record_dir.empty()) inputs.push_back({"--record " + record_dir, record_dir});
  RefuseOutputOverlappingInputs("--out", out_dir, inputs);
  if (!record_dir.empty()) {
    RefuseNonEmptyFolder("--record", record_dir, "record into a new or empty folder");
  }
  RefuseForeignOutputFolder("--out", out_dir, pipeline_file, "choose a new or empty folder");

  // The dataset spec is built directly rather than parsed: odometry specs carry '?' and '&' of
  // their own. Every value is still checked against the plugin's declared parameters.
  StopSignal stop;
  settings.emplace_back("stop_fd", std::to_string(stop.read_fd()));
  // The source writes its part of the status line (fps in and out, dropped frames, encoder
  // pose) into a pipe; after each frame the status line adds the pipeline's features and fused
  // pose to the source's latest text.
  LiveStatus status;
  if (!quiet) {
    status.Open();
    options.on_frame = [&status](const FrameRecord& r) { status.Frame(r); };
  }
  settings.emplace_back("status_fd", quiet ? "-1" : std::to_string(status.write_fd()));
  DatasetSpec dataset;
  dataset.source_plugin = "live";
  dataset.location = camera;
  std::string problems;
  for (const auto& [key, text] : settings) {
    const StereobenchParamSpec* spec = nullptr;
    for (uint32_t k = 0; k < live->num_params; ++k) {
      if (key == live->params[k].name) spec = &live->params[k];
    }
    if (spec == nullptr) {
      problems += "\n  " + key + ": unknown parameter of the live source (see stereobench plugins)";
      continue;
    }
    ParamValue value;
    std::string expected;
    if (!ParseParamValue(*spec, text, &value, &expected)) {
      problems += "\n  " + key + ": expected " + expected + ", got '" + text + "'";
      continue;
    }
    dataset.params.Set(key, std::move(value));
  }
  if (!problems.empty()) throw Error(ErrorCode::kConfig, "stereobench live:" + problems);
  dataset.text = "live:" + camera;
  char separator = '?';
  for (const auto& [key, text] : settings) {
    if (key == "stop_fd" || key == "status_fd") continue;  // per-process, not the data's identity
    dataset.text += separator + key + "=" + text;
    separator = '&';
  }

  const RunSummary summary = RunPipeline(pipeline, dataset, registry, options);
  std::printf("pipeline   %s (%s)\n", pipeline.name.c_str(), pipeline_file.c_str());
  std::printf("camera     %s\n", camera.c_str());
  std::printf("frames     %lld processed in %.2f s: %.1f frames/s, peak RSS %.0f MB\n",
              static_cast<long long>(summary.frames), summary.wall_s, summary.fps,
              summary.peak_rss_kb / 1024.0);
  std::printf("results    %s/ (manifest.yaml: dropped frames and packets under skipped_frames)\n",
              out_dir.c_str());
  return 0;
}

}  // namespace stereobench
