// `stereobench bench PIPELINE --dataset SPEC [--repeat N] [--json]`: time per frame of every
// stage (median, p90, max), frames per second, decode time separately, and peak memory.
#include "cli.h"
#include "commands.h"
#include "git_revision.h"
#include "stereobench/error.h"
#include "stereobench/host/dataset_spec.h"
#include "stereobench/host/loader.h"
#include "stereobench/host/metrics.h"
#include "stereobench/host/pipeline_config.h"
#include "stereobench/host/run_outputs.h"
#include "stereobench/host/run_record.h"
#include "stereobench/host/runner.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <unistd.h>
#include <vector>

namespace stereobench {
namespace {

constexpr const char* kUsage =
    "usage: stereobench bench PIPELINE --dataset SPEC [--repeat N] [--json]\n"
    "                         [--max-frames N] [--threads N] [--prefetch N]\n"
    "                         [--detect-threads 1|2] [--out DIR]\n"
    "                         [--plugin-path DIR]...\n"
    "  --threads N   OpenCV threads for the processing (default 1)\n"
    "  --prefetch N  frames decoded ahead on a second thread (default 2, 0 = none)\n"
    "  --detect-threads N  2 (default): the right image's detection, for matchers\n"
    "                that need right features, on a thread of its own; 1: none\n";

struct Percentiles {
  double median = 0, p90 = 0, max = 0, mean = 0;
};

Percentiles Summarise(std::vector<double> v) {
  Percentiles p;
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto at = [&v](double q) {
    const double pos = q * (v.size() - 1);
    const size_t lo = static_cast<size_t>(pos);
    const size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - lo) * (v[hi] - v[lo]);
  };
  p.median = at(0.5);
  p.p90 = at(0.9);
  p.max = v.back();
  double sum = 0;
  for (double x : v) sum += x;
  p.mean = sum / v.size();
  return p;
}

}  // namespace

int CmdBench(const Args& args) {
  std::string pipeline_file, dataset_text, out_root;
  std::vector<std::string> plugin_dirs;
  std::optional<std::string> repeat_text, threads_text, prefetch_text, max_frames_text,
      detect_threads_text;
  bool json = false;
  CommandLine cli("stereobench bench", kUsage);
  cli.Positional("PIPELINE", &pipeline_file);
  cli.Value("--dataset", &dataset_text);
  cli.Value("--out", &out_root);
  cli.Repeated("--plugin-path", &plugin_dirs);
  cli.Value("--repeat", &repeat_text);
  cli.Value("--threads", &threads_text);
  cli.Value("--prefetch", &prefetch_text);
  cli.Value("--max-frames", &max_frames_text);
  cli.Value("--detect-threads", &detect_threads_text);
  cli.Flag("--json", &json);
  if (const int rc = cli.Parse(args); rc >= 0) return rc;

  int64_t repeat = 1, threads = 1, prefetch = 2, max_frames = -1;
  bool right_detection_thread = true;
  if ((repeat_text && !ParseIntegerFlag("bench", "--repeat", *repeat_text, 1, &repeat)) ||
      (threads_text && !ParseIntegerFlag("bench", "--threads", *threads_text, 1, &threads)) ||
      (prefetch_text && !ParseIntegerFlag("bench", "--prefetch", *prefetch_text, 0, &prefetch)) ||
      (max_frames_text &&
       !ParseIntegerFlag("bench", "--max-frames", *max_frames_text, 1, &max_frames)) ||
      (detect_threads_text &&
       !ParseDetectThreadsFlag("bench", "--detect-threads", *detect_threads_text,
                               &right_detection_thread))) {
    return 2;
  }
  if (pipeline_file.empty() || dataset_text.empty()) {
    return cli.UsageError("PIPELINE and --dataset are required");
  }
  if (out_root.empty()) {
    out_root = (std::filesystem::temp_directory_path() /
                ("stereobench-bench-" + std::to_string(::getpid())))
                   .string();
  }

  cv::setNumThreads(static_cast<int>(threads));
  PluginRegistry registry;
  registry.Scan(PluginRegistry::DefaultSearchPath(plugin_dirs));
  const PipelineConfig pipeline = LoadPipeline(pipeline_file, registry);
  const DatasetSpec dataset = ParseDatasetSpec(dataset_text, registry);

  std::vector<FrameRecord> records;
  double wall_s = 0;
  int64_t frames = 0;
  std::optional<AteResult> ate;
  for (int64_t r = 0; r < repeat; ++r) {
    RunOptions options;
    options.out_dir = out_root + "/rep-" + std::to_string(r);
    options.max_frames = max_frames;
    options.progress = ProgressMode::kNone;
    options.prefetch_frames = static_cast<int>(prefetch);
    options.right_detection_thread = right_detection_thread;
    options.git_revision = STEREOBENCH_GIT_REVISION;
    options.command_line = "stereobench bench";
    for (const std::string& a : args) options.command_line += " " + a;
    const RunSummary s = RunPipeline(pipeline, dataset, registry, options);
    records.insert(records.end(), s.records.begin(), s.records.end());
    wall_s += s.wall_s;
    frames += s.frames;
    if (!ate && s.has_groundtruth && !s.groundtruth.empty()) {
      ate = ComputeAte(s.groundtruth, s.estimate, AteOptions{});
    }
  }

  struct Stage {
    std::string name;
    std::function<double(const FrameRecord&)> ms;
  };
  // frames.csv's timing columns (host/run_record.h) but total_ms, "decode_ms" as "decode", then
  // the processing thread's time without waiting for frames (decode excluded) and the frame's.
  std::vector<Stage> stages;
  for (const FrameColumn& c : FrameColumns()) {
    const std::string name = c.name;
    if (c.kind == FrameColumnKind::kTiming && name != frames_csv::kTotalMs) {
      stages.push_back({name.substr(0, name.size() - 3), c.value});
    }
  }
  const size_t process = stages.size();
  stages.push_back({"process", [](const FrameRecord& r) { return r.total_ms - r.wait_ms; }});
  stages.push_back({"frame", [](const FrameRecord& r) { return r.total_ms; }});
  std::vector<Percentiles> stats;
  for (const Stage& st : stages) {
    std::vector<double> v;
    v.reserve(records.size());
    for (const FrameRecord& rec : records) v.push_back(st.ms(rec));
    stats.push_back(Summarise(std::move(v)));
  }
  const double fps = wall_s > 0 ? frames / wall_s : 0;
  const double process_fps = stats[process].mean > 0 ? 1000.0 / stats[process].mean : 0;
  const double rss_mb = PeakRssKb() / 1024.0;

  if (json) {
    // nlohmann/json escapes what the names and the CPU string hold (quotes, backslashes,
    // control characters).
    // Figures to 4 decimals, as printed before (nlohmann writes the shortest exact form).
    auto r4 = [](double v) { return std::round(v * 1e4) / 1e4; };
    nlohmann::ordered_json j;
    j["pipeline"] = pipeline.name;
    j["dataset"] = CanonicalDatasetSpec(dataset);
    j["repeat"] = repeat;
    j["frames"] = frames;
    j["threads"] = threads;
    j["prefetch"] = prefetch;
    nlohmann::ordered_json stage_ms = nlohmann::ordered_json::object();
    for (size_t i = 0; i < stages.size(); ++i) {
      stage_ms[stages[i].name] = {{"median", r4(stats[i].median)},
                                  {"p90", r4(stats[i].p90)},
                                  {"max", r4(stats[i].max)},
                                  {"mean", r4(stats[i].mean)}};
    }
    j["stages_ms"] = std::move(stage_ms);
    j["wall_s"] = r4(wall_s);
    j["fps"] = std::round(fps * 1e3) / 1e3;
    j["process_fps"] = std::round(process_fps * 1e3) / 1e3;
    j["peak_rss_mb"] = std::round(rss_mb * 10) / 10;
    j["ate_rmse_m"] = ate ? nlohmann::ordered_json(ate->translation_m.rmse) : nullptr;
    j["cpu"] = CpuDescription();
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf(
      "pipeline %s on %s: %lld frames x %lld run(s), %lld OpenCV thread(s), prefetch %lld\n",
      pipeline.name.c_str(), CanonicalDatasetSpec(dataset).c_str(),
      static_cast<long long>(frames / repeat), static_cast<long long>(repeat),
      static_cast<long long>(threads), static_cast<long long>(prefetch));
  std::printf("%-10s %10s %10s %10s %10s\n", "stage [ms]", "median", "p90", "max", "mean");
  for (size_t i = 0; i < stages.size(); ++i) {
    std::printf("%-10s %10.3f %10.3f %10.3f %10.3f\n", stages[i].name.c_str(), stats[i].median,
                stats[i].p90, stats[i].max, stats[i].mean);
  }
  std::printf("whole run  %.1f frames/s (wall %.2f s); processing alone %.1f frames/s\n", fps,
              wall_s, process_fps);
  std::printf("peak RSS   %.0f MB\n", rss_mb);
  if (ate) std::printf("ATE        RMSE %.4f m (SE(3) Umeyama)\n", ate->translation_m.rmse);
  std::printf("runs in    %s\n", out_root.c_str());
  return 0;
}

}  // namespace stereobench
