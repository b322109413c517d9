// Private to the experiment report: its plots (trajectories, errors over time, matched features,
// box plots of ATE and RPE, time per stage), in the options' format and as PNG for report.html.
#ifndef STEREOBENCH_REPORTS_SRC_REPORT_PLOTS_H_
#define STEREOBENCH_REPORTS_SRC_REPORT_PLOTS_H_

#include "report_context.h"
#include "stereobench/reports/experiment_report.h"

namespace stereobench::report_internal {

// Appends the plots to report->plots.
void AddPlots(const ReportContext& c, ExperimentReport* report);

}  // namespace stereobench::report_internal

#endif  // STEREOBENCH_REPORTS_SRC_REPORT_PLOTS_H_
