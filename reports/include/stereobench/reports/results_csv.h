// results.csv of an experiment report: every figure of every run as one tidy row
// (variant, sequence, repeat, metric, value, unit), for pandas or R:
//   pd.read_csv("results.csv").pivot_table(index=["variant", "sequence"], columns="metric")
// The figures are the run folders' metrics.json (host/run_metrics.h; computed from the run's files
// when an older run folder has none), flattened: "ate.translation_m.rmse", "counts.matched.mean",
// "timings_ms.detect.median", ..., plus "run.wall_s" of each run that ran in this sweep.
#ifndef STEREOBENCH_REPORTS_RESULTS_CSV_H_
#define STEREOBENCH_REPORTS_RESULTS_CSV_H_

#include "stereobench/host/compare.h"
#include "stereobench/host/experiment_config.h"

#include <string>
#include <vector>

namespace stereobench {

struct ResultRow {
  std::string variant;   // label
  std::string sequence;  // label
  int repeat = 1;        // 1-based
  std::string metric;    // dotted path in metrics.json, without "evaluation."
  double value = 0.0;    // NaN: not computable (written as an empty cell)
  std::string unit;      // m, deg, mm, %, deg/100m, ms, count, count/frame, s, 1
};

// The unit of a flattened metrics.json path ("ate.translation_m.rmse" -> "m").
std::string MetricUnit(const std::string& metric);

// The rows of every run with results, in (sequence, variant, repeat) order; a run folder whose
// metrics cannot be read adds a row-less entry to `problems` ("variant on sequence: why").
std::vector<ResultRow> CollectResults(const ExperimentConfig& experiment,
                                      const CompareResult& result,
                                      std::vector<std::string>* problems);

// The CSV text: a header "variant,sequence,repeat,metric,value,unit", then one line per row
// (values with 9 significant digits; fields with a comma or quote are quoted, RFC 4180).
std::string FormatResultsCsv(const std::vector<ResultRow>& rows);

}  // namespace stereobench

#endif  // STEREOBENCH_REPORTS_RESULTS_CSV_H_
