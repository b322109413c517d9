// The report of an experiment sweep (host/compare.h): the tables the experiment asks for, built
// once as reports::Table models from the run folders, and written as report.md, report.html
// (self-contained, plots and renders embedded), tables.csv and tables.tex, so that every number
// reads the same in every file. PNG plots go to DIR/plots/.
//
// Cells: a number per (variant, sequence) when the experiment runs once; with repeats, the text
// "mean (std)" over the repeats that succeeded (std: population), followed by "n=K" when only K
// of them did. A run without results reads "failed"; a value that cannot be computed (no ground
// truth, no segment fits) reads "n/a".
#ifndef STEREOBENCH_REPORTS_EXPERIMENT_REPORT_H_
#define STEREOBENCH_REPORTS_EXPERIMENT_REPORT_H_

#include "stereobench/host/compare.h"
#include "stereobench/host/experiment_config.h"
#include "stereobench/reports/table.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace stereobench {

struct ExperimentReportOptions {
  // Per variant (ExperimentConfig::variants order): a render of its run on the first sequence,
  // as a path relative to the output folder ("renders/x.png"); "" where there is none.
  std::vector<std::string> renders;
  // Notes added to the report's notes (e.g. why renders were skipped).
  std::vector<std::string> notes;
  std::string command_line;  // echoed at the top of the report
  bool plots = true;         // draw the PNG plots
};

struct ReportPlot {
  std::string title;
  std::string file;  // relative to the output folder: "plots/trajectories-1.png"
  cv::Mat image;     // CV_8UC3
};

struct ExperimentReport {
  std::string title;
  // The run overview first, then the experiment's tables in the order it lists them.
  std::vector<Table> tables;
  std::vector<std::string> notes;  // odometry notes, failed runs and their reasons, and others
  std::vector<ReportPlot> plots;
  std::vector<std::pair<std::string, std::string>> renders;  // (caption, relative PNG path)
};

// Reads every run folder that has results (trajectory.tum, groundtruth.tum, frames.csv,
// manifest.yaml) and builds the tables and plots. A run folder that cannot be read counts as
// failed, with the reason in the notes. Throws Error only for internal problems.
ExperimentReport BuildExperimentReport(const ExperimentConfig& experiment,
                                       const CompareResult& result,
                                       const ExperimentReportOptions& options);

// Writes report.md, report.html, tables.csv, tables.tex and plots/*.png into `out_dir`, each
// atomically. Throws Error(kIo) naming the file that cannot be written.
void WriteExperimentReport(const ExperimentReport& report, const std::string& out_dir,
                           const std::string& command_line = "");

// Percentile `p` in [0, 100] with linear interpolation between closest ranks (numpy's default);
// NaN for no values.
double Percentile(std::vector<double> values, double p);

}  // namespace stereobench

#endif  // STEREOBENCH_REPORTS_EXPERIMENT_REPORT_H_
