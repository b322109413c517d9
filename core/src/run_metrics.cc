#include "stereobench/host/run_metrics.h"

#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"
#include "stereobench/host/metrics.h"
#include "stereobench/host/run_record.h"
#include "stereobench/host/trajectory_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

namespace stereobench {
namespace {

using nlohmann::ordered_json;

// JSON has no NaN or infinity: null, as `eval --json` writes them.
ordered_json Num(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

ordered_json Stats(const ErrorStats& s) {
  return {{"rmse", Num(s.rmse)}, {"mean", Num(s.mean)}, {"median", Num(s.median)},
          {"std", Num(s.std)},   {"min", Num(s.min)},   {"max", Num(s.max)},
          {"count", s.count}};
}

ordered_json Axis(const AxisErrorStats& a) {
  return {{"average_mm", Num(a.average_mm)},
          {"max_abs_mm", Num(a.max_abs_mm)},
          {"rmse_mm", Num(a.rmse_mm)},
          {"std_mm", Num(a.std_mm)},
          {"min_signed_mm", Num(a.min_signed_mm)},
          {"max_signed_mm", Num(a.max_signed_mm)},
          {"count", a.count}};
}

// Runs `f`; an Error becomes {"error": message} (a run too short for the metric).
template <class F>
ordered_json Guarded(F f) {
  try {
    return f();
  } catch (const Error& e) {
    return {{"error", e.what()}};
  }
}

// Linear interpolation between closest ranks (numpy's default), NaN for no values.
double Percentile(std::vector<double> v, double p) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double rank = p / 100.0 * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(rank));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (rank - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// What metrics.json does with a frames.csv column: its counts, its timings, or nothing.
FrameColumnKind SummaryOf(const std::string& name) {
  const FrameColumn* c = FindFrameColumn(name);
  if (c == nullptr || !c->summarised) return FrameColumnKind::kValue;
  return c->kind == FrameColumnKind::kMatchedByStage ? FrameColumnKind::kCount : c->kind;
}

}  // namespace

std::string ComputeRunMetricsJson(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto exists = [&](const std::string& name) {
    return fs::is_regular_file(dir + "/" + name, ec);
  };
  ordered_json j;
  j["schema"] = "stereobench-metrics/1";
  j["description"] =
      "figures of this run folder: evaluation = stereobench eval on its files (the commands "
      "below, eval's defaults), counts and timings_ms = statistics over the rows of frames.csv";

  // A run without a single pose ("no poses") has metrics of its frames, not of a trajectory.
  std::vector<TimedPose> gt, est;
  if (exists("groundtruth.tum") && exists("trajectory.tum")) {
    try {
      gt = ReadTrajectory(dir + "/groundtruth.tum");
      est = ReadTrajectory(dir + "/trajectory.tum");
    } catch (const Error& e) {
      j["evaluation"] = {{"error", e.what()}};
    }
  }
  if (!j.contains("evaluation") && !gt.empty() && !est.empty()) {
    ordered_json e;
    e["command"] = "stereobench eval --gt groundtruth.tum --est trajectory.tum";
    e["gt"] = {{"path", "groundtruth.tum"}, {"format", "tum"}, {"poses", gt.size()}};
    e["est"] = {{"path", "trajectory.tum"}, {"format", "tum"}, {"poses", est.size()}};
    double scale = 1.0;
    const ordered_json ate = Guarded([&]() -> ordered_json {
      const AteResult a = ComputeAte(gt, est, AteOptions{});
      scale = a.transform.scale;
      return {{"alignment", ToString(a.alignment)},
              {"scale", Num(a.transform.scale)},
              {"matched", a.matched},
              {"unmatched_gt", a.unmatched_gt},
              {"unmatched_est", a.unmatched_est},
              {"translation_m", Stats(a.translation_m)},
              {"rotation_deg", Stats(a.rotation_deg)}};
    });
    e["ate"] = ate;
    e["rpe"] = Guarded([&]() -> ordered_json {
      RpeOptions o;
      o.est_scale = scale;
      const RpeResult r = ComputeRpe(gt, est, o);
      return {{"delta_frames", 1},
              {"pairs", r.pairs},
              {"translation_m", Stats(r.translation_m)},
              {"rotation_deg", Stats(r.rotation_deg)}};
    });
    e["kitti"] = Guarded([&]() -> ordered_json {
      const KittiDriftOptions o;
      const KittiDriftResult k = ComputeKittiDrift(gt, est, o);
      return {{"lengths_m", o.lengths_m},
              {"step_frames", o.step_frames},
              {"arithmetic", o.devkit_float ? "devkit float" : "double"},
              {"segments", k.segments},
              {"path_length_m", Num(k.path_length_m)},
              {"t_err_percent", Num(k.t_err_percent)},
              {"r_err_deg_per_100m", Num(k.r_err_deg_per_100m)}};
    });
    // The robot-frame files (x forward, y left): the per-axis table's own axes.
    const bool robot = exists("groundtruth_robot.tum") && exists("trajectory_robot.tum");
    const std::string gt_axis = robot ? "groundtruth_robot.tum" : "groundtruth.tum";
    const std::string est_axis = robot ? "trajectory_robot.tum" : "trajectory.tum";
    e["paper_axis"] = Guarded([&]() -> ordered_json {
      const PaperAxisErrors p =
          ComputePaperAxisErrors(ReadTrajectory(dir + "/" + gt_axis),
                                 ReadTrajectory(dir + "/" + est_axis), kDefaultMaxDtNs);
      return {{"command",
               "stereobench eval --gt " + gt_axis + " --est " + est_axis + " --body-frame robot"},
              {"frame", "relative to the common start"},
              {"axes", "robot ground plane: x forward, y left"},
              {"x", Axis(p.x)},
              {"y", Axis(p.y)}};
    });
    j["evaluation"] = std::move(e);
  } else if (!j.contains("evaluation")) {
    j["evaluation"] = nullptr;
  }

  const RunCsvColumns frames = ReadRunCsvColumns(dir + "/" + kFramesCsvFile);
  j["frames"] = frames.rows();
  ordered_json counts = ordered_json::object();
  ordered_json timings = ordered_json::object();
  for (size_t k = 0; k < frames.names.size(); ++k) {
    const std::string& name = frames.names[k];
    const std::vector<double>& v = frames.values[k];
    const FrameColumnKind kind = SummaryOf(name);
    if (kind == FrameColumnKind::kCount) {
      const CountStats s = ComputeCountStats(v);
      counts[name] = {{"mean", Num(s.mean)},
                      {"total", Num(s.sum)},
                      {"min", Num(s.min)},
                      {"max", Num(s.max)},
                      {"frames", s.count}};
    } else if (kind == FrameColumnKind::kTiming) {
      const CountStats s = ComputeCountStats(v);
      timings[name.substr(0, name.size() - 3)] = {{"mean", Num(s.mean)},
                                                  {"median", Num(Percentile(v, 50))},
                                                  {"p90", Num(Percentile(v, 90))},
                                                  {"max", Num(s.max)},
                                                  {"frames", s.count}};
    }
  }
  j["counts"] = std::move(counts);
  j["timings_ms"] = std::move(timings);
  return j.dump(2) + "\n";
}

}  // namespace stereobench
