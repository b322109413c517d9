// The report of an experiment sweep (host/compare.h): the tables the experiment asks for, built
// once as reports::Table models from the run folders, and written as report.md, report.html
// (self-contained: plots, renders and an interactive WebGL view of each sequence's map embedded),
// tables.csv and tables.tex (and figures.tex for PDF or PNG plots), so that every number reads the
// same in every file, and results.csv (results_csv.h: one tidy row per run and figure). Plots go
// to DIR/plots/ as PNG, SVG or PDF.
//
// Cells: a number per (variant, sequence) when the experiment runs once; with repeats, the text
// "mean (std)" over the repeats that succeeded (std: population), followed by "n=K" when only K
// of them did. A run without results reads "failed"; a value that cannot be computed (no ground
// truth, no segment fits) reads "n/a".
#ifndef STEREOBENCH_REPORTS_EXPERIMENT_REPORT_H_
#define STEREOBENCH_REPORTS_EXPERIMENT_REPORT_H_

#include "stereobench/host/compare.h"
#include "stereobench/host/experiment_config.h"
#include "stereobench/reports/plot.h"
#include "stereobench/reports/results_csv.h"
#include "stereobench/reports/table.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace stereobench {

struct ExperimentReportOptions {
  // Renders of runs: (caption, path relative to the output folder, "renders/x-s1.png").
  std::vector<std::pair<std::string, std::string>> renders;
  // Notes added to the report's notes (e.g. why renders were skipped).
  std::vector<std::string> notes;
  std::string command_line;                   // echoed at the top of the report
  bool plots = true;                          // draw the plots
  PlotFormat plot_format = PlotFormat::kPng;  // of the files in plots/ (report.html embeds PNG)
  bool point_clouds = true;  // the interactive WebGL view of each sequence's map in report.html
};

struct ReportPlot {
  std::string title;
  std::string file;   // relative to the output folder: "plots/trajectories-s1.pdf"
  std::string bytes;  // the file's contents, in the report's plot format
  std::string png;    // the same drawing as PNG, for report.html
};

struct ExperimentReport {
  std::string title;
  // The run overview first, then the experiment's tables in the order it lists them.
  std::vector<Table> tables;
  std::vector<std::string> notes;  // odometry notes, failed runs and their reasons, and others
  std::vector<ReportPlot> plots;
  std::vector<std::pair<std::string, std::string>> renders;  // (caption, relative PNG path)
  std::vector<ResultRow> results;                            // results.csv
  std::vector<std::string> point_cloud_html;  // one WebGL viewer (HTML fragment) per sequence
};

// Reads every run folder that has results (trajectory.tum, groundtruth.tum, frames.csv,
// manifest.yaml) and builds the tables and plots. A run folder that cannot be read counts as
// failed, with the reason in the notes. Throws Error only for internal problems.
ExperimentReport BuildExperimentReport(const ExperimentConfig& experiment,
                                       const CompareResult& result,
                                       const ExperimentReportOptions& options);

// Writes report.md, report.html, tables.csv, tables.tex, results.csv and plots/* into `out_dir`,
// each atomically. Throws Error(kIo) naming the file that cannot be written.
void WriteExperimentReport(const ExperimentReport& report, const std::string& out_dir,
                           const std::string& command_line = "");

// A table a report can hold: the name experiment files give it (`tables:`) and what it shows.
struct ReportTableInfo {
  std::string name;  // "paper_axis_errors"
  std::string description;
};

// Every table the report can build, in ExperimentTableNames()' order. BuildExperimentReport finds
// each of the experiment's tables here by name.
std::vector<ReportTableInfo> ReportTables();

// Percentile `p` in [0, 100] with linear interpolation between closest ranks (numpy's default);
// NaN for no values.
double Percentile(std::vector<double> values, double p);

}  // namespace stereobench

#endif  // STEREOBENCH_REPORTS_EXPERIMENT_REPORT_H_
