#include "stereobench/reports/experiment_report.h"

#include "generic_tables.h"
#include "report_context.h"
#include "report_plots.h"
#include "stereobench/error.h"
#include "stereobench/reports/webgl_viewer.h"
#include "table_registry.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <tuple>

namespace stereobench {

namespace fs = std::filesystem;
using report_internal::AddPlots;
using report_internal::FindReportTable;
using report_internal::ReportTableEntry;
using report_internal::RunData;
using report_internal::RunsTable;

double Percentile(std::vector<double> values, double p) {
  values.erase(
      std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
      values.end());
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double rank = std::clamp(p, 0.0, 100.0) / 100.0 * (values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(rank));
  const size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (rank - lo) * (values[hi] - values[lo]);
}

namespace {

// The notes a report starts with: each distinct odometry note with its sequences, the variants
// that assume planar motion, and the failed or unreadable runs.
std::vector<std::string> RunNotes(const report_internal::ReportContext& c) {
  const ExperimentConfig& ex = c.experiment();
  const CompareResult& r = c.result();
  std::vector<std::string> notes;
  // Odometry notes, once per distinct note, in the order of their first sequence.
  std::vector<std::pair<std::string, std::vector<std::string>>> odometry;
  for (size_t s = 0; s < ex.sequences.size(); ++s) {
    for (size_t v = 0; v < ex.variants.size(); ++v) {
      const RunData* d = c.FirstData(v, s);
      if (d == nullptr || d->odometry_note.empty()) continue;
      auto it = std::find_if(odometry.begin(), odometry.end(),
                             [&](const auto& n) { return n.first == d->odometry_note; });
      if (it == odometry.end()) it = odometry.insert(odometry.end(), {d->odometry_note, {}});
      auto& labels = it->second;
      if (std::find(labels.begin(), labels.end(), ex.sequences[s].label) == labels.end()) {
        labels.push_back(ex.sequences[s].label);
      }
    }
  }
  for (const auto& [note, labels] : odometry) {
    std::string list;
    for (const std::string& l : labels) list += (list.empty() ? "" : ", ") + l;
    notes.push_back("Odometry of " + list + ": " + note);
  }
  // Variants whose fusion assumes planar motion (the papers' ground robots) say so.
  for (const ExperimentVariant& v : ex.variants) {
    const ParamValues& fusion = v.pipeline.fusion.params;
    if (fusion.Has("planar") && fusion.GetBool("planar")) {
      notes.push_back("Planar model: " + v.label + " (fusion " + v.pipeline.fusion.plugin +
                      " with planar: true estimates x, y and heading only, z = 0, no roll or "
                      "pitch: a ground robot on a flat floor)");
    }
  }
  // In (sequence, variant, repeat) order, not the order the runs finished in.
  std::vector<size_t> order(r.runs.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const CompareRun &x = r.runs[a], &y = r.runs[b];
    return std::tie(x.sequence, x.variant, x.repeat) < std::tie(y.sequence, y.variant, y.repeat);
  });
  for (size_t i : order) {
    const CompareRun& run = r.runs[i];
    std::string where = ex.variants[run.variant].label + " on " + ex.sequences[run.sequence].label;
    if (c.repeats() > 1) where += " (repeat " + std::to_string(run.repeat + 1) + ")";
    const std::string log = fs::path(run.dir).lexically_relative(r.out_dir).string() + "/log.txt";
    if (run.state == RunState::kFailed) {
      notes.push_back("Failed run: " + where + ": " + run.reason + " (log: " + log + ")");
    } else if (!c.run(i).ok) {
      notes.push_back("Failed run: " + where + ": unreadable results: " + c.run(i).error);
    }
  }
  return notes;
}

}  // namespace

ExperimentReport BuildExperimentReport(const ExperimentConfig& experiment,
                                       const CompareResult& result,
                                       const ExperimentReportOptions& options) {
  const report_internal::ReportContext c(experiment, result, options);
  ExperimentReport report;
  report.title = "Experiment " + experiment.name;
  std::vector<std::string> notes = RunNotes(c);

  report.tables.push_back(RunsTable(c));
  for (ExperimentTable table : experiment.tables) {
    const ReportTableEntry* entry = FindReportTable(ToString(table));
    if (entry == nullptr) {
      throw Error(ErrorCode::kInternal,
                  std::string("experiment report: no builder for table '") + ToString(table) + "'");
    }
    entry->build(c, &report.tables, &notes);
  }
  if (options.plots) AddPlots(c, &report);
  report.renders = options.renders;
  report.results = CollectResults(experiment, result, &notes);
  if (options.point_clouds) report.point_cloud_html = PointCloudViews(experiment, result);
  notes.insert(notes.end(), options.notes.begin(), options.notes.end());
  report.notes = std::move(notes);
  return report;
}

}  // namespace stereobench
