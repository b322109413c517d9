// Standard tables built from the core metrics (host/metrics.h), with captions that state units,
// alignment, averaging and run count.
#ifndef STEREOBENCH_REPORTS_METRIC_TABLES_H_
#define STEREOBENCH_REPORTS_METRIC_TABLES_H_

#include "stereobench/host/metrics.h"
#include "stereobench/reports/table.h"

#include <string>
#include <vector>

namespace stereobench {

// The feature-map paper's Table 1 layout: one column group per variant ("Encoder | Feature
// Matching | Proposed") with x and y columns, one row group per experiment, rows Average, Max
// (largest |error|), RMSE (true) and Std, in mm with `precision` decimals.
// `results[e][v]` is experiment e, variant v; every experiment needs one result per variant
// (else Error(kInternal)). `experiment_names` may be empty ("Experiment 1", ... are used).
Table PaperAxisTable(const std::vector<std::string>& variant_names,
                     const std::vector<std::vector<PaperAxisErrors>>& results,
                     const std::vector<std::string>& experiment_names = {}, int run_count = 1,
                     int precision = 0);

// One row per result: name, translation RMSE, mean, median, std, min, max (m, `precision`
// decimals), rotation RMSE (deg) and matched poses. The first result's alignment goes into the
// caption (all results should share it).
Table AteTable(const std::vector<std::string>& names, const std::vector<AteResult>& results,
               int run_count = 1, int precision = 4);

// One row per result: name, translation RMSE / mean / max (m), rotation RMSE / mean / max (deg),
// pair count. `delta` describes the delta for the caption (e.g. "1 frame", "2 m").
Table RpeTable(const std::vector<std::string>& names, const std::vector<RpeResult>& results,
               const std::string& delta, int run_count = 1, int precision = 4);

// One row per result: name, segments, t_err (%), r_err (deg/100 m); "n/a" where no segment fits.
Table KittiDriftTable(const std::vector<std::string>& names,
                      const std::vector<KittiDriftResult>& results,
                      const std::vector<double>& lengths_m, int run_count = 1);

}  // namespace stereobench

#endif  // STEREOBENCH_REPORTS_METRIC_TABLES_H_
