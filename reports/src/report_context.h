// Private to the experiment report: what every table builder reads. The run folders of a sweep,
// loaded once (report_runs.h), looked up by (variant, sequence, repeat), and the cell rules the
// report's header states (experiment_report.h: "mean (std)" over repeats, "failed", "n/a").
#ifndef STEREOBENCH_REPORTS_SRC_REPORT_CONTEXT_H_
#define STEREOBENCH_REPORTS_SRC_REPORT_CONTEXT_H_

#include "report_runs.h"
#include "stereobench/host/compare.h"
#include "stereobench/host/experiment_config.h"
#include "stereobench/host/run_record.h"
#include "stereobench/reports/experiment_report.h"
#include "stereobench/reports/table.h"

#include <cmath>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace stereobench::report_internal {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The frames.csv timing columns of the runtime table and the stage plot, and their short names.
inline constexpr const char* kStageColumns[] = {
    frames_csv::kDecodeMs,   frames_csv::kDetectMs, frames_csv::kTrackMs, frames_csv::kStereoMs,
    frames_csv::kEstimateMs, frames_csv::kFusionMs, frames_csv::kTotalMs};
inline constexpr const char* kStageNames[] = {"decode",   "detect", "track", "stereo",
                                              "estimate", "fusion", "total"};
static_assert(std::size(kStageColumns) == std::size(kStageNames));

// Mean and population standard deviation of the finite values; NaN for none.
double Mean(const std::vector<double>& v);
double PopulationStd(const std::vector<double>& v);
// One cell from the values of the repeats that have results (NaN: not computable).
Cell AggregateCell(const std::vector<double>& values, int expected, int precision);
// The captions' "; with N repeats each cell is mean (std) over the repeats" ("" for one).
std::string RepeatAveraging(int repeats);
// "12.3" for captions (%.3g).
std::string Short(double v);

class ReportContext {
 public:
  // Loads every run of `result` that has results (LoadRun).
  ReportContext(const ExperimentConfig& experiment, const CompareResult& result,
                const ExperimentReportOptions& options);

  const ExperimentConfig& experiment() const { return e_; }
  const CompareResult& result() const { return r_; }
  const ExperimentReportOptions& options() const { return o_; }
  int repeats() const { return repeats_; }
  // The loaded data of result().runs[i] (ok is false when it has none or could not be read).
  const RunData& run(size_t i) const { return data_[i]; }

  // The run (v, s, rep) when it has readable results, else null.
  const RunData* Data(size_t v, size_t s, int rep) const;
  // The first repeat of (v, s) with results.
  const RunData* FirstData(size_t v, size_t s) const;
  // Ground truth of a sequence: the same in every run of it.
  const RunData* AnyWithGroundTruth(size_t s) const;

  // The cell of (v, s): f over the repeats with results, aggregated (AggregateCell).
  template <class F>
  Cell Aggregate(size_t v, size_t s, int precision, F f) const {
    std::vector<double> values;
    for (int rep = 0; rep < repeats_; ++rep) {
      if (const RunData* d = Data(v, s, rep)) values.push_back(f(*d));
    }
    return AggregateCell(values, repeats_, precision);
  }
  // Mean over sequences of the per-sequence mean over repeats.
  template <class F>
  Cell MeanOverSequences(size_t v, int precision, F f) const {
    std::vector<double> per_sequence;
    for (size_t s = 0; s < e_.sequences.size(); ++s) {
      std::vector<double> values;
      for (int rep = 0; rep < repeats_; ++rep) {
        if (const RunData* d = Data(v, s, rep)) values.push_back(f(*d));
      }
      const double m = Mean(values);
      if (std::isfinite(m)) per_sequence.push_back(m);
    }
    if (per_sequence.empty()) return Cell::Text("n/a");
    Cell c = Cell::Number(Mean(per_sequence), precision);
    if (per_sequence.size() < e_.sequences.size()) {
      return Cell::Text(c.text() + " (" + std::to_string(per_sequence.size()) + " of " +
                        std::to_string(e_.sequences.size()) + ")");
    }
    return c;
  }
  // A column of a per-run metric table: its precision and how to read it from the run's result.
  template <class R>
  struct MetricColumn {
    int precision;
    double (*get)(const R&);
  };
  // One row group per sequence (and "Mean over sequences" with two or more), one row per variant,
  // one cell per column read from the run's `result` (NaN where the run has none).
  template <class R>
  void AddMetricRows(Table* t, std::optional<R> RunData::*result,
                     const std::vector<MetricColumn<R>>& columns) const {
    for (size_t group = 0; group <= e_.sequences.size(); ++group) {
      const bool mean_row = group == e_.sequences.size();
      if (mean_row && e_.sequences.size() < 2) break;
      t->AddRowGroup(mean_row ? "Mean over sequences" : e_.sequences[group].label);
      for (size_t v = 0; v < e_.variants.size(); ++v) {
        std::vector<Cell> cells = {Cell::Text(e_.variants[v].label)};
        for (const MetricColumn<R>& c : columns) {
          const auto f = [&](const RunData& d) { return d.*result ? c.get(*(d.*result)) : kNaN; };
          cells.push_back(mean_row ? MeanOverSequences(v, c.precision, f)
                                   : Aggregate(v, group, c.precision, f));
        }
        t->AddRow(std::move(cells));
      }
    }
  }
  std::string MeanOverSequencesText() const {
    return e_.sequences.size() > 1 ? "; Mean over sequences is the mean of the per-sequence values"
                                   : "";
  }
  bool HasStereo(size_t v) const { return !e_.variants[v].pipeline.stereo.empty(); }
  bool HasDetector(size_t v) const { return e_.variants[v].pipeline.detector.has_value(); }
  // The paper's own values of `table` (the experiment's paper_values), or null.
  const PaperValues* Paper(ExperimentTable table) const {
    const auto it = e_.paper_values.find(table);
    return it == e_.paper_values.end() ? nullptr : &it->second;
  }

 private:
  const ExperimentConfig& e_;
  const CompareResult& r_;
  const ExperimentReportOptions& o_;
  int repeats_;
  std::vector<RunData> data_;  // per r_.runs entry
};

}  // namespace stereobench::report_internal

#endif  // STEREOBENCH_REPORTS_SRC_REPORT_CONTEXT_H_
