#include "generic_tables.h"

#include "stereobench/error.h"
#include "stereobench/host/metrics.h"

#include <map>
#include <optional>

namespace stereobench::report_internal {
namespace {

// Where ATE, RPE and drift are computed, for the tables' captions.
constexpr const char* kFileFrameText =
    "; on each run's trajectory.tum against its groundtruth.tum, in the dataset's ground-truth "
    "frame (KITTI: camera 0, as poses/NN.txt; EuRoC: the body), as evo gives on the same files";

}  // namespace

Table RunsTable(const ReportContext& c) {
  const ExperimentConfig& ex = c.experiment();
  Table t;
  t.title = "Runs";
  t.units = "s (wall time of each run's process)";
  t.averaging = "one row per run";
  t.run_count = static_cast<int>(c.result().runs.size());
  t.note = "skipped: complete from an earlier invocation with the same run key";
  t.AddColumn("Variant", ColumnAlign::kLeft);
  t.AddColumn("Sequence", ColumnAlign::kLeft);
  if (c.repeats() > 1) t.AddColumn("Repeat");
  t.AddColumn("Status", ColumnAlign::kLeft);
  t.AddColumn("Time [s]");
  t.AddColumn("Reason", ColumnAlign::kLeft);
  for (size_t i = 0; i < c.result().runs.size(); ++i) {
    const CompareRun& run = c.result().runs[i];
    std::vector<Cell> row = {Cell::Text(ex.variants[run.variant].label),
                             Cell::Text(ex.sequences[run.sequence].label)};
    if (c.repeats() > 1) row.push_back(Cell::Integer(run.repeat + 1));
    const bool unreadable = run.has_results() && !c.run(i).ok;
    row.push_back(Cell::Text(unreadable ? "failed" : ToString(run.state)));
    row.push_back(run.state == RunState::kSkipped ? Cell::Text("-") : Cell::Number(run.seconds, 1));
    row.push_back(Cell::Text(unreadable ? "unreadable results: " + c.run(i).error : run.reason));
    t.AddRow(std::move(row));
  }
  return t;
}

Table AteTableOf(const ReportContext& c, bool unaligned) {
  Table t;
  t.title = unaligned ? "Absolute trajectory error, unaligned" : "Absolute trajectory error";
  t.units = "m (translation), deg (rotation)";
  t.alignment = unaligned ? "none: estimate and ground truth from the common start (both start at "
                            "the first frame's pose), so the error grows with the drift"
                          : "SE(3) Umeyama (rotation and translation, no scale), per run";
  t.averaging = "statistics over all matched poses of a run" + c.MeanOverSequencesText() +
                RepeatAveraging(c.repeats());
  t.averaging += kFileFrameText;
  t.run_count = c.repeats();
  if (!unaligned) {
    t.note =
        "On a straight path the rotation about the path is not observable by the SE(3) fit, so "
        "the rotation RMSE can be arbitrary there";
  }
  t.AddColumn("Variant", ColumnAlign::kLeft);
  t.AddColumnGroup("Translation", {"RMSE", "Mean", "Median", "Max"});
  t.AddColumnGroup("Rotation", {"RMSE"});
  t.AddColumn("Poses");
  c.AddMetricRows<AteResult>(
      &t, unaligned ? &RunData::ate_unaligned : &RunData::ate,
      {{4, [](const AteResult& a) { return a.translation_m.rmse; }},
       {4, [](const AteResult& a) { return a.translation_m.mean; }},
       {4, [](const AteResult& a) { return a.translation_m.median; }},
       {4, [](const AteResult& a) { return a.translation_m.max; }},
       {3, [](const AteResult& a) { return a.rotation_deg.rmse; }},
       {0, [](const AteResult& a) { return static_cast<double>(a.matched); }}});
  return t;
}

Table RpeTableOf(const ReportContext& c) {
  Table t;
  t.title = "Relative pose error over 1 frame";
  t.units = "m (translation), deg (rotation)";
  t.alignment = "none (relative motions)";
  t.averaging = "statistics over all pose pairs 1 frame apart" + c.MeanOverSequencesText() +
                RepeatAveraging(c.repeats());
  t.averaging += kFileFrameText;
  t.run_count = c.repeats();
  t.AddColumn("Variant", ColumnAlign::kLeft);
  t.AddColumnGroup("Translation", {"RMSE", "Mean", "Max"});
  t.AddColumnGroup("Rotation", {"RMSE", "Mean", "Max"});
  t.AddColumn("Pairs");
  c.AddMetricRows<RpeResult>(
      &t, &RunData::rpe,
      {{4, [](const RpeResult& a) { return a.translation_m.rmse; }},
       {4, [](const RpeResult& a) { return a.translation_m.mean; }},
       {4, [](const RpeResult& a) { return a.translation_m.max; }},
       {3, [](const RpeResult& a) { return a.rotation_deg.rmse; }},
       {3, [](const RpeResult& a) { return a.rotation_deg.mean; }},
       {3, [](const RpeResult& a) { return a.rotation_deg.max; }},
       {0, [](const RpeResult& a) { return static_cast<double>(a.pairs); }}});
  return t;
}

Table KittiDriftTableOf(const ReportContext& c) {
  const ExperimentConfig& ex = c.experiment();
  Table t;
  t.title = "KITTI odometry drift";
  t.units = "t_err in %, r_err in deg/100 m";
  t.alignment = "none (segment-relative, KITTI devkit protocol)";
  t.averaging = "mean over all segments of a run (first frames every 10 frames)" +
                RepeatAveraging(c.repeats());
  t.run_count = c.repeats();
  t.AddColumn("Variant", ColumnAlign::kLeft);
  t.AddColumn("Segments");
  t.AddColumn("t_err [%]");
  t.AddColumn("r_err [deg/100 m]");
  std::string lengths_note;
  const std::vector<double> devkit = KittiDriftOptions{}.lengths_m;
  for (size_t s = 0; s < ex.sequences.size(); ++s) {
    // Segment lengths suited to the sequence: the devkit's when the longest of them fits in the
    // path, else 10 %, 20 %, ..., 80 % of the path. Double arithmetic: the runs' TUM files hold
    // exact rotations, on which the devkit's float rounding is noise (`stereobench eval` on a
    // KITTI file gives the devkit's own figures).
    KittiDriftOptions options;
    options.devkit_float = false;
    const RunData* with_gt = c.AnyWithGroundTruth(s);
    double path_m = kNaN;
    if (with_gt != nullptr) {
      std::vector<Eigen::Isometry3d> poses;
      for (const TimedPose& p : with_gt->gt) poses.push_back(p.pose);
      path_m = PathDistances(poses).back();
      if (path_m < devkit.back()) {
        options.lengths_m.clear();
        for (int k = 1; k <= 8; ++k) options.lengths_m.push_back(path_m * k / 10.0);
      }
    }
    lengths_note += std::string(lengths_note.empty() ? "" : "; ") + ex.sequences[s].label + ": ";
    if (with_gt == nullptr) {
      lengths_note += "no ground truth";
    } else if (options.lengths_m == devkit) {
      lengths_note += "devkit lengths 100, 200, ..., 800 m (path " + Short(path_m) + " m)";
    } else {
      lengths_note += "10 %, 20 %, ..., 80 % of the " + Short(path_m) + " m path (" +
                      Short(options.lengths_m.front()) + " to " + Short(options.lengths_m.back()) +
                      " m), the path being shorter than 800 m";
    }
    t.AddRowGroup(ex.sequences[s].label);
    for (size_t v = 0; v < ex.variants.size(); ++v) {
      const auto drift = [&](const RunData& d) -> std::optional<KittiDriftResult> {
        if (d.gt.empty()) return std::nullopt;
        try {
          return ComputeKittiDrift(d.gt_file, d.est_file, options);
        } catch (const Error&) {
          return std::nullopt;
        }
      };
      // Each run's drift is computed once for its three cells.
      std::map<const RunData*, std::optional<KittiDriftResult>> cache;
      const auto get = [&](const RunData& d) -> const std::optional<KittiDriftResult>& {
        auto it = cache.find(&d);
        if (it == cache.end()) it = cache.emplace(&d, drift(d)).first;
        return it->second;
      };
      t.AddRow({Cell::Text(ex.variants[v].label),
                c.Aggregate(v, s, 0,
                            [&](const RunData& d) {
                              const auto& k = get(d);
                              return k ? double(k->segments) : kNaN;
                            }),
                c.Aggregate(v, s, 3,
                            [&](const RunData& d) {
                              const auto& k = get(d);
                              return k && k->has_segments() ? k->t_err_percent : kNaN;
                            }),
                c.Aggregate(v, s, 3, [&](const RunData& d) {
                  const auto& k = get(d);
                  return k && k->has_segments() ? k->r_err_deg_per_100m : kNaN;
                })});
    }
  }
  t.note = "Segment lengths: " + lengths_note +
           ". Arithmetic in double (the devkit's float rounds segment rotations under 3.5e-4 rad "
           "to 0; `stereobench eval` on trajectory.kitti reproduces the devkit's own figures). "
           "n/a: no segment fits";
  return t;
}

Table RuntimeTable(const ReportContext& c) {
  const ExperimentConfig& ex = c.experiment();
  Table t;
  t.title = "Runtime per frame";
  t.units = "ms per frame (stages), frames/s (fps)";
  t.alignment = "not applicable";
  t.averaging =
      "median and p90 (linear interpolation) over the frames of all sequences of a variant, "
      "pooled; fps = 1000 / mean total ms (frames.csv: decode through fusion, whole frame)" +
      RepeatAveraging(c.repeats());
  t.run_count = c.repeats();
  t.AddColumn("Variant", ColumnAlign::kLeft);
  for (const char* stage : kStageNames) t.AddColumnGroup(stage, {"median", "p90"});
  t.AddColumn("fps");
  for (size_t v = 0; v < ex.variants.size(); ++v) {
    std::vector<Cell> cells = {Cell::Text(ex.variants[v].label)};
    // Per repeat: the frames of every sequence pooled.
    std::vector<std::vector<std::vector<double>>> pooled;  // [repeat][stage][frame]
    for (int rep = 0; rep < c.repeats(); ++rep) {
      std::vector<std::vector<double>> stages(std::size(kStageColumns));
      bool any = false;
      for (size_t s = 0; s < ex.sequences.size(); ++s) {
        const RunData* d = c.Data(v, s, rep);
        if (d == nullptr) continue;
        any = true;
        for (size_t k = 0; k < std::size(kStageColumns); ++k) {
          if (const std::vector<double>* c = d->frames.Find(kStageColumns[k])) {
            stages[k].insert(stages[k].end(), c->begin(), c->end());
          }
        }
      }
      if (any) pooled.push_back(std::move(stages));
    }
    for (size_t k = 0; k < std::size(kStageColumns); ++k) {
      for (double p : {50.0, 90.0}) {
        std::vector<double> values;
        for (const auto& stages : pooled) values.push_back(Percentile(stages[k], p));
        cells.push_back(AggregateCell(values, c.repeats(), 2));
      }
    }
    std::vector<double> fps;
    for (const auto& stages : pooled) {
      const double mean_ms = Mean(stages.back());
      fps.push_back(mean_ms > 0 ? 1000.0 / mean_ms : kNaN);
    }
    cells.push_back(AggregateCell(fps, c.repeats(), 1));
    t.AddRow(std::move(cells));
  }
  return t;
}

}  // namespace stereobench::report_internal
