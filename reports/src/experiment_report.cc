#include "stereobench/reports/experiment_report.h"

#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"
#include "stereobench/host/metrics.h"
#include "stereobench/host/trajectory_io.h"
#include "stereobench/reports/html_page.h"
#include "stereobench/reports/metric_tables.h"
#include "stereobench/reports/plot.h"
#include "stereobench/reports/webgl_viewer.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <tuple>

namespace stereobench {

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

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// frames.csv, column by column.
struct FramesTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> data;  // data[c][row]

  const std::vector<double>* Column(const std::string& name) const {
    const auto it = std::find(columns.begin(), columns.end(), name);
    return it == columns.end() ? nullptr : &data[it - columns.begin()];
  }
  size_t rows() const { return data.empty() ? 0 : data[0].size(); }
  double At(const std::string& name, size_t row) const {
    const std::vector<double>* c = Column(name);
    return c != nullptr && row < c->size() ? (*c)[row] : kNaN;
  }
};

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  size_t begin = 0;
  for (size_t end; (end = line.find(',', begin)) != std::string::npos; begin = end + 1) {
    out.push_back(line.substr(begin, end - begin));
  }
  out.push_back(line.substr(begin));
  return out;
}

FramesTable ReadFramesCsv(const std::string& path) {
  std::istringstream in(ReadFileOrThrow(path));
  FramesTable t;
  std::string line;
  if (!std::getline(in, line)) throw Error(ErrorCode::kInput, path + ": empty, expected a header");
  t.columns = SplitCsvLine(line);
  t.data.resize(t.columns.size());
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = SplitCsvLine(line);
    if (cells.size() != t.columns.size()) {
      throw Error(ErrorCode::kInput, path + ":" + std::to_string(line_no) + ": expected " +
                                         std::to_string(t.columns.size()) + " values, got " +
                                         std::to_string(cells.size()));
    }
    for (size_t c = 0; c < cells.size(); ++c) {
      char* end = nullptr;
      const double v = std::strtod(cells[c].c_str(), &end);
      t.data[c].push_back(end == cells[c].c_str() ? kNaN : v);
    }
  }
  return t;
}

// Where ATE, RPE and drift are computed, for the tables' captions.
constexpr const char* kFileFrameText =
    "; on each run's trajectory.tum against its groundtruth.tum, in the dataset's ground-truth "
    "frame (KITTI: camera 0, as poses/NN.txt; EuRoC: the body), as evo gives on the same files";

struct RunData {
  bool ok = false;
  std::string error;  // why it could not be read
  // world_from_robot from the identity (trajectory_robot.tum, groundtruth_robot.tum): the per-axis
  // and thesis tables, the plots.
  std::vector<TimedPose> gt, est;
  // The files in the dataset's ground-truth frame (trajectory.tum, groundtruth.tum: KITTI's camera
  // 0, EuRoC's body), on which ATE, RPE and drift are computed, so that they are what evo and the
  // devkit give on the same files and the official poses (a camera 1.65 m above the robot's
  // origin has another ATE than the robot's origin).
  std::vector<TimedPose> gt_file, est_file;
  FramesTable frames;
  // feature_truth.csv (measured against true 3D positions), when the run has one.
  FramesTable feature_truth;
  std::string odometry_note;
  std::optional<AteResult> ate;
  std::optional<AteResult> ate_unaligned;  // no alignment: both start at the identity
  std::optional<RpeResult> rpe;
  std::optional<PaperAxisErrors> axis;
};

RunData LoadRun(const std::string& dir) {
  RunData d;
  try {
    d.odometry_note = ReadRunManifest(dir).odometry_note;
    // Runs from before the robot-frame files existed have only the plain files, then in the
    // robot frame.
    std::error_code ec;
    const bool robot_files = fs::is_regular_file(dir + "/trajectory_robot.tum", ec);
    const std::string suffix = robot_files ? "_robot.tum" : ".tum";
    d.est = ReadTrajectory(dir + "/trajectory" + suffix, TrajectoryFormat::kTum);
    if (fs::is_regular_file(dir + "/groundtruth" + suffix, ec)) {
      d.gt = ReadTrajectory(dir + "/groundtruth" + suffix, TrajectoryFormat::kTum);
    }
    d.est_file =
        robot_files ? ReadTrajectory(dir + "/trajectory.tum", TrajectoryFormat::kTum) : d.est;
    if (robot_files && fs::is_regular_file(dir + "/groundtruth.tum", ec)) {
      d.gt_file = ReadTrajectory(dir + "/groundtruth.tum", TrajectoryFormat::kTum);
    } else {
      d.gt_file = d.gt;
    }
    d.frames = ReadFramesCsv(dir + "/frames.csv");
    if (fs::is_regular_file(dir + "/feature_truth.csv", ec)) {
      d.feature_truth = ReadFramesCsv(dir + "/feature_truth.csv");
    }
  } catch (const std::exception& e) {
    d.error = e.what();
    return d;
  }
  d.ok = true;
  if (!d.gt.empty()) {
    // Each metric on its own: a too-short run may allow one and not another.
    try {
      d.ate = ComputeAte(d.gt_file, d.est_file, AteOptions{});
    } catch (const Error&) {
    }
    try {
      AteOptions none;
      none.alignment = Alignment::kNone;
      d.ate_unaligned = ComputeAte(d.gt_file, d.est_file, none);
    } catch (const Error&) {
    }
    try {
      d.rpe = ComputeRpe(d.gt_file, d.est_file, RpeOptions{});
    } catch (const Error&) {
    }
    try {
      d.axis = ComputePaperAxisErrors(d.gt, d.est);
    } catch (const Error&) {
    }
  }
  return d;
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  size_t n = 0;
  for (double x : v) {
    if (std::isfinite(x)) {
      s += x;
      ++n;
    }
  }
  return n ? s / n : kNaN;
}

double PopulationStd(const std::vector<double>& v) {
  const double m = Mean(v);
  double s = 0;
  size_t n = 0;
  for (double x : v) {
    if (std::isfinite(x)) {
      s += (x - m) * (x - m);
      ++n;
    }
  }
  return n ? std::sqrt(s / n) : kNaN;
}

// One cell from the values of the repeats that have results (NaN: not computable).
Cell AggregateCell(const std::vector<double>& values, int expected, int precision) {
  if (values.empty()) return Cell::Text("failed");
  std::vector<double> finite;
  for (double v : values) {
    if (std::isfinite(v)) finite.push_back(v);
  }
  if (finite.empty()) return Cell::Text("n/a");
  if (expected <= 1) return Cell::Number(finite[0], precision);
  std::string text = Cell::Number(Mean(finite), precision).text() + " (" +
                     Cell::Number(PopulationStd(finite), precision).text() + ")";
  if (static_cast<int>(finite.size()) < expected) text += " n=" + std::to_string(finite.size());
  return Cell::Text(text);
}

std::string RepeatAveraging(int repeats) {
  return repeats > 1 ? "; with " + std::to_string(repeats) +
                           " repeats each cell is mean (std) over the repeats"
                     : "";
}

// "12.3" for captions.
std::string Short(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", v);
  return buf;
}

constexpr const char* kStageColumns[] = {"decode_ms",   "detect_ms", "track_ms", "stereo_ms",
                                         "estimate_ms", "fusion_ms", "total_ms"};
constexpr const char* kStageNames[] = {"decode",   "detect", "track", "stereo",
                                       "estimate", "fusion", "total"};

class ReportBuilder {
 public:
  ReportBuilder(const ExperimentConfig& e, const CompareResult& r, const ExperimentReportOptions& o)
      : e_(e), r_(r), o_(o), repeats_(std::max(1, r.repeats)) {
    data_.reserve(r.runs.size());
    for (const CompareRun& run : r.runs) {
      data_.push_back(run.has_results() ? LoadRun(run.dir) : RunData{});
    }
  }

  ExperimentReport Build();

 private:
  const RunData* Data(size_t v, size_t s, int rep) const {
    for (size_t i = 0; i < r_.runs.size(); ++i) {
      const CompareRun& run = r_.runs[i];
      if (run.variant == v && run.sequence == s && run.repeat == rep) {
        return data_[i].ok ? &data_[i] : nullptr;
      }
    }
    return nullptr;
  }
  // The first repeat of (v, s) with results.
  const RunData* FirstData(size_t v, size_t s) const {
    for (int rep = 0; rep < repeats_; ++rep) {
      if (const RunData* d = Data(v, s, rep)) return d;
    }
    return nullptr;
  }
  // Ground truth of a sequence: the same in every run of it.
  const RunData* AnyWithGroundTruth(size_t s) const {
    for (size_t v = 0; v < e_.variants.size(); ++v) {
      for (int rep = 0; rep < repeats_; ++rep) {
        const RunData* d = Data(v, s, rep);
        if (d != nullptr && !d->gt.empty()) return d;
      }
    }
    return nullptr;
  }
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

  Table RunsTable() const;
  Table PaperAxisErrorsTable() const;
  std::optional<Table> FeatureCountsTable(std::vector<std::string>* notes) const;
  Table AteTableOf(bool unaligned) const;
  Table RpeTableOf() const;
  Table KittiDriftTableOf() const;
  Table RuntimeTable() const;
  Table ThesisLocationsTable() const;
  std::optional<Table> ThesisStatisticsTable(std::vector<std::string>* notes) const;
  std::vector<Table> ThesisFeaturesTables(std::vector<std::string>* notes) const;
  // The paper's own values of `table` (the experiment's paper_values), or null.
  const PaperValues* Paper(ExperimentTable table) const {
    const auto it = e_.paper_values.find(table);
    return it == e_.paper_values.end() ? nullptr : &it->second;
  }
  std::vector<size_t> Locations(size_t frames, std::string* note) const;
  void AddPlots(ExperimentReport* report) const;

  const ExperimentConfig& e_;
  const CompareResult& r_;
  const ExperimentReportOptions& o_;
  int repeats_;
  std::vector<RunData> data_;  // per r_.runs entry
};

Table ReportBuilder::RunsTable() const {
  Table t;
  t.title = "Runs";
  t.units = "s (wall time of each run's process)";
  t.averaging = "one row per run";
  t.run_count = static_cast<int>(r_.runs.size());
  t.note = "skipped: complete from an earlier invocation with the same run key";
  t.AddColumn("Variant", ColumnAlign::kLeft);
  t.AddColumn("Sequence", ColumnAlign::kLeft);
  if (repeats_ > 1) t.AddColumn("Repeat");
  t.AddColumn("Status", ColumnAlign::kLeft);
  t.AddColumn("Time [s]");
  t.AddColumn("Reason", ColumnAlign::kLeft);
  for (size_t i = 0; i < r_.runs.size(); ++i) {
    const CompareRun& run = r_.runs[i];
    std::vector<Cell> row = {Cell::Text(e_.variants[run.variant].label),
                             Cell::Text(e_.sequences[run.sequence].label)};
    if (repeats_ > 1) row.push_back(Cell::Integer(run.repeat + 1));
    const bool unreadable = run.has_results() && !data_[i].ok;
    row.push_back(Cell::Text(unreadable ? "failed" : ToString(run.state)));
    row.push_back(run.state == RunState::kSkipped ? Cell::Text("-") : Cell::Number(run.seconds, 1));
    row.push_back(Cell::Text(unreadable ? "unreadable results: " + data_[i].error : run.reason));
    t.AddRow(std::move(row));
  }
  return t;
}

// The paper's source line for a caption ("" without paper figures).
std::string PaperSourceText(const PaperFigures& figures, ExperimentTable table) {
  for (const PaperFigure& f : figures.values) {
    if (f.table == table) {
      return "; \"paper\" columns: the paper's own published figures (" + figures.source +
             "), copied from the experiment file, not measured here";
    }
  }
  return "";
}

Table ReportBuilder::PaperAxisErrorsTable() const {
  // The paper's Table 1: one row group per experiment and axis (its "Error" 1, 2, ... : x then
  // y of each experiment), Average, Max, RMSE rows, a column per method; here each variant's
  // column, and beside it the paper's figure where the experiment file gives one. Max is the
  // paper's: the largest signed error (its y rows read Average -3, Max 0 or 1), not |error|.
  const ExperimentTable kTable = ExperimentTable::kPaperAxisErrors;
  auto has_figures = [&](size_t v) {
    for (const PaperFigure& f : e_.paper_figures.values) {
      if (f.table == kTable && f.variant == e_.variants[v].label) return true;
    }
    return false;
  };
  Table t;
  t.title = "Per-axis position error (Kim et al., Table 1 layout)";
  t.units =
      "mm; in the robot's ground-plane axes whatever the dataset's file frame: x along the "
      "robot's initial heading, y to its left";
  t.alignment = "none beyond the common start (each trajectory relative to its first pose)";
  t.averaging =
      "the paper's definitions: Average is the signed mean and Max the largest signed error "
      "(not |error|) over the frames of a run; RMSE is the true root mean square and Std the "
      "standard deviation (the paper's RMSE, below its Average, cannot be a root mean square; "
      "it prints no Std)" +
      RepeatAveraging(repeats_) + PaperSourceText(e_.paper_figures, kTable);
  t.run_count = repeats_;
  t.AddColumn("Error", ColumnAlign::kLeft);
  for (size_t v = 0; v < e_.variants.size(); ++v) {
    if (has_figures(v)) {
      t.AddColumnGroup(e_.variants[v].label, {"ours", "paper"});
    } else {
      t.AddColumnGroup(e_.variants[v].label, {"ours"});
    }
  }
  const char* labels[] = {"Average", "Max", "RMSE", "Std"};
  const char* keys[] = {"average", "max", "rmse", nullptr};
  for (size_t s = 0; s < e_.sequences.size(); ++s) {
    for (int axis = 0; axis < 2; ++axis) {
      t.AddRowGroup(std::to_string(2 * s + axis + 1) + ": " + e_.sequences[s].label +
                    (axis == 0 ? ", x" : ", y"));
      for (int row = 0; row < 4; ++row) {
        std::vector<Cell> cells = {Cell::Text(labels[row])};
        for (size_t v = 0; v < e_.variants.size(); ++v) {
          cells.push_back(Aggregate(v, s, 0, [&](const RunData& d) {
            if (!d.axis) return kNaN;
            const AxisErrorStats& a = axis == 0 ? d.axis->x : d.axis->y;
            return row == 0   ? a.average_mm
                   : row == 1 ? a.max_signed_mm
                   : row == 2 ? a.rmse_mm
                              : a.std_mm;
          }));
          if (!has_figures(v)) continue;
          const PaperFigure* f =
              e_.paper_figures.Find(kTable, e_.sequences[s].label, e_.variants[v].label);
          const std::string key =
              keys[row] == nullptr ? "" : std::string(axis == 0 ? "x_" : "y_") + keys[row];
          const auto it = f != nullptr && !key.empty()
                              ? f->values.find(key)
                              : std::map<std::string, double>::const_iterator();
          cells.push_back(f != nullptr && !key.empty() && it != f->values.end()
                              ? Cell::Number(it->second, 0)
                              : Cell::Text("-"));
        }
        t.AddRow(std::move(cells));
      }
    }
  }
  return t;
}

std::optional<Table> ReportBuilder::FeatureCountsTable(std::vector<std::string>* notes) const {
  const ExperimentTable kTable = ExperimentTable::kFeatureCounts;
  Table t;
  t.title = "Stereo-matched features (Kim et al., Table 2 layout)";
  t.units = "features with a right-image correspondence";
  t.alignment = "not applicable";
  t.averaging =
      "Mean/frame over all frames of a run, Total summed over them; per-matcher columns count "
      "what each plugin of a chained stereo stage matched (frames.csv matched_<i>_<plugin>)" +
      RepeatAveraging(repeats_) + PaperSourceText(e_.paper_figures, kTable) +
      (PaperSourceText(e_.paper_figures, kTable).empty()
           ? ""
           : " (the paper's feature points a frame, against our Mean/frame)");
  t.run_count = repeats_;
  t.AddColumn("Experiment", ColumnAlign::kLeft);
  std::vector<size_t> variants;
  std::vector<char> with_paper;
  for (size_t v = 0; v < e_.variants.size(); ++v) {
    if (!HasStereo(v)) continue;
    variants.push_back(v);
    bool paper = false;
    for (const PaperFigure& f : e_.paper_figures.values) {
      paper |= f.table == kTable && f.variant == e_.variants[v].label;
    }
    with_paper.push_back(paper);
    std::vector<std::string> headers = {"Mean/frame"};
    if (paper) headers.push_back("paper");
    headers.push_back("Total");
    const auto& stereo = e_.variants[v].pipeline.stereo;
    if (stereo.size() > 1) {
      for (const StageConfig& st : stereo) headers.push_back(st.plugin + " mean/frame");
    }
    t.AddColumnGroup(e_.variants[v].label, headers);
  }
  if (variants.empty()) {
    notes->push_back("feature_counts: no variant has a stereo stage; the table is left out");
    return std::nullopt;
  }
  for (size_t s = 0; s < e_.sequences.size(); ++s) {
    std::vector<Cell> cells = {Cell::Text(e_.sequences[s].label)};
    for (size_t i = 0; i < variants.size(); ++i) {
      const size_t v = variants[i];
      auto column_stats = [](const RunData& d, const std::string& column) {
        const std::vector<double>* c = d.frames.Column(column);
        return c != nullptr ? ComputeCountStats(*c) : CountStats{kNaN, kNaN, kNaN, kNaN, 0};
      };
      cells.push_back(
          Aggregate(v, s, 1, [&](const RunData& d) { return column_stats(d, "matched").mean; }));
      if (with_paper[i]) {
        const PaperFigure* f =
            e_.paper_figures.Find(kTable, e_.sequences[s].label, e_.variants[v].label);
        const auto it = f != nullptr ? f->values.find("points_per_frame")
                                     : std::map<std::string, double>::const_iterator();
        cells.push_back(f != nullptr && it != f->values.end() ? Cell::Number(it->second, 0)
                                                              : Cell::Text("-"));
      }
      cells.push_back(
          Aggregate(v, s, 0, [&](const RunData& d) { return column_stats(d, "matched").sum; }));
      const auto& stereo = e_.variants[v].pipeline.stereo;
      if (stereo.size() > 1) {
        for (size_t k = 0; k < stereo.size(); ++k) {
          const std::string column = "matched_" + std::to_string(k) + "_" + stereo[k].plugin;
          cells.push_back(
              Aggregate(v, s, 1, [&](const RunData& d) { return column_stats(d, column).mean; }));
        }
      }
    }
    t.AddRow(std::move(cells));
  }
  return t;
}

Table ReportBuilder::AteTableOf(bool unaligned) const {
  Table t;
  t.title = unaligned ? "Absolute trajectory error, unaligned" : "Absolute trajectory error";
  t.units = "m (translation), deg (rotation)";
  t.alignment = unaligned ? "none: estimate and ground truth from the common start (both start at "
                            "the first frame's pose), so the error grows with the drift"
                          : "SE(3) Umeyama (rotation and translation, no scale), per run";
  t.averaging = "statistics over all matched poses of a run" + MeanOverSequencesText() +
                RepeatAveraging(repeats_);
  t.averaging += kFileFrameText;
  t.run_count = repeats_;
  if (!unaligned) {
    t.note =
        "On a straight path the rotation about the path is not observable by the SE(3) fit, so "
        "the rotation RMSE can be arbitrary there";
  }
  t.AddColumn("Variant", ColumnAlign::kLeft);
  t.AddColumnGroup("Translation", {"RMSE", "Mean", "Median", "Max"});
  t.AddColumnGroup("Rotation", {"RMSE"});
  t.AddColumn("Poses");
  AddMetricRows<AteResult>(
      &t, unaligned ? &RunData::ate_unaligned : &RunData::ate,
      {{4, [](const AteResult& a) { return a.translation_m.rmse; }},
       {4, [](const AteResult& a) { return a.translation_m.mean; }},
       {4, [](const AteResult& a) { return a.translation_m.median; }},
       {4, [](const AteResult& a) { return a.translation_m.max; }},
       {3, [](const AteResult& a) { return a.rotation_deg.rmse; }},
       {0, [](const AteResult& a) { return static_cast<double>(a.matched); }}});
  return t;
}

Table ReportBuilder::RpeTableOf() const {
  Table t;
  t.title = "Relative pose error over 1 frame";
  t.units = "m (translation), deg (rotation)";
  t.alignment = "none (relative motions)";
  t.averaging = "statistics over all pose pairs 1 frame apart" + MeanOverSequencesText() +
                RepeatAveraging(repeats_);
  t.averaging += kFileFrameText;
  t.run_count = repeats_;
  t.AddColumn("Variant", ColumnAlign::kLeft);
  t.AddColumnGroup("Translation", {"RMSE", "Mean", "Max"});
  t.AddColumnGroup("Rotation", {"RMSE", "Mean", "Max"});
  t.AddColumn("Pairs");
  AddMetricRows<RpeResult>(&t, &RunData::rpe,
                           {{4, [](const RpeResult& a) { return a.translation_m.rmse; }},
                            {4, [](const RpeResult& a) { return a.translation_m.mean; }},
                            {4, [](const RpeResult& a) { return a.translation_m.max; }},
                            {3, [](const RpeResult& a) { return a.rotation_deg.rmse; }},
                            {3, [](const RpeResult& a) { return a.rotation_deg.mean; }},
                            {3, [](const RpeResult& a) { return a.rotation_deg.max; }},
                            {0, [](const RpeResult& a) { return static_cast<double>(a.pairs); }}});
  return t;
}

Table ReportBuilder::KittiDriftTableOf() const {
  Table t;
  t.title = "KITTI odometry drift";
  t.units = "t_err in %, r_err in deg/100 m";
  t.alignment = "none (segment-relative, KITTI devkit protocol)";
  t.averaging =
      "mean over all segments of a run (first frames every 10 frames)" + RepeatAveraging(repeats_);
  t.run_count = repeats_;
  t.AddColumn("Variant", ColumnAlign::kLeft);
  t.AddColumn("Segments");
  t.AddColumn("t_err [%]");
  t.AddColumn("r_err [deg/100 m]");
  std::string lengths_note;
  const std::vector<double> devkit = KittiDriftOptions{}.lengths_m;
  for (size_t s = 0; s < e_.sequences.size(); ++s) {
    // Segment lengths suited to the sequence: the devkit's when the longest of them fits in the
    // path, else 10 %, 20 %, ..., 80 % of the path. Double arithmetic: the runs' TUM files hold
    // exact rotations, on which the devkit's float rounding is noise (`stereobench eval` on a
    // KITTI file gives the devkit's own figures).
    KittiDriftOptions options;
    options.devkit_float = false;
    const RunData* with_gt = AnyWithGroundTruth(s);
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
    lengths_note += std::string(lengths_note.empty() ? "" : "; ") + e_.sequences[s].label + ": ";
    if (with_gt == nullptr) {
      lengths_note += "no ground truth";
    } else if (options.lengths_m == devkit) {
      lengths_note += "devkit lengths 100, 200, ..., 800 m (path " + Short(path_m) + " m)";
    } else {
      lengths_note += "10 %, 20 %, ..., 80 % of the " + Short(path_m) + " m path (" +
                      Short(options.lengths_m.front()) + " to " + Short(options.lengths_m.back()) +
                      " m), the path being shorter than 800 m";
    }
    t.AddRowGroup(e_.sequences[s].label);
    for (size_t v = 0; v < e_.variants.size(); ++v) {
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
      t.AddRow({Cell::Text(e_.variants[v].label),
                Aggregate(v, s, 0,
                          [&](const RunData& d) {
                            const auto& k = get(d);
                            return k ? double(k->segments) : kNaN;
                          }),
                Aggregate(v, s, 3,
                          [&](const RunData& d) {
                            const auto& k = get(d);
                            return k && k->has_segments() ? k->t_err_percent : kNaN;
                          }),
                Aggregate(v, s, 3, [&](const RunData& d) {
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

Table ReportBuilder::RuntimeTable() const {
  Table t;
  t.title = "Runtime per frame";
  t.units = "ms per frame (stages), frames/s (fps)";
  t.alignment = "not applicable";
  t.averaging =
      "median and p90 (linear interpolation) over the frames of all sequences of a variant, "
      "pooled; fps = 1000 / mean total ms (frames.csv: decode through fusion, whole frame)" +
      RepeatAveraging(repeats_);
  t.run_count = repeats_;
  t.AddColumn("Variant", ColumnAlign::kLeft);
  for (const char* stage : kStageNames) t.AddColumnGroup(stage, {"median", "p90"});
  t.AddColumn("fps");
  for (size_t v = 0; v < e_.variants.size(); ++v) {
    std::vector<Cell> cells = {Cell::Text(e_.variants[v].label)};
    // Per repeat: the frames of every sequence pooled.
    std::vector<std::vector<std::vector<double>>> pooled;  // [repeat][stage][frame]
    for (int rep = 0; rep < repeats_; ++rep) {
      std::vector<std::vector<double>> stages(std::size(kStageColumns));
      bool any = false;
      for (size_t s = 0; s < e_.sequences.size(); ++s) {
        const RunData* d = Data(v, s, rep);
        if (d == nullptr) continue;
        any = true;
        for (size_t k = 0; k < std::size(kStageColumns); ++k) {
          if (const std::vector<double>* c = d->frames.Column(kStageColumns[k])) {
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
        cells.push_back(AggregateCell(values, repeats_, 2));
      }
    }
    std::vector<double> fps;
    for (const auto& stages : pooled) {
      const double mean_ms = Mean(stages.back());
      fps.push_back(mean_ms > 0 ? 1000.0 / mean_ms : kNaN);
    }
    cells.push_back(AggregateCell(fps, repeats_, 1));
    t.AddRow(std::move(cells));
  }
  return t;
}

std::vector<size_t> ReportBuilder::Locations(size_t frames, std::string* note) const {
  std::vector<size_t> out;
  if (frames <= 20) {
    for (size_t k = 0; k < frames; ++k) out.push_back(k);
    return out;
  }
  // A long sequence: 11 frames evenly spread, first and last included.
  for (size_t i = 0; i <= 10; ++i) out.push_back((i * (frames - 1) + 5) / 10);
  *note = "sequences longer than 20 frames show 11 evenly spaced frames";
  return out;
}

// Planar pose of the thesis's tables: x to the right and z forward (cm), heading in degrees.
struct ThesisPose {
  double x_cm = kNaN, z_cm = kNaN, theta_deg = kNaN;
};

ThesisPose ToThesis(const Eigen::Isometry3d& world_from_robot) {
  ThesisPose p;
  const Eigen::Vector3d t = world_from_robot.translation();
  p.z_cm = t.x() * 100.0;
  p.x_cm = -t.y() * 100.0;
  const Eigen::Vector3d fwd = world_from_robot.linear() * Eigen::Vector3d::UnitX();
  double deg = std::atan2(fwd.y(), fwd.x()) * 180.0 / 3.14159265358979323846;
  // Printed like the thesis's Table 2: 359.47 for a slight turn to the right.
  if (deg < 0) deg += 360.0;
  if (deg >= 359.995) deg -= 360.0;
  p.theta_deg = deg;
  return p;
}

// The pose with timestamp t_ns in a trajectory, or null.
const Eigen::Isometry3d* PoseAt(const std::vector<TimedPose>& trajectory, int64_t t_ns) {
  const auto it = std::lower_bound(trajectory.begin(), trajectory.end(), t_ns,
                                   [](const TimedPose& p, int64_t t) { return p.t_ns < t; });
  return it != trajectory.end() && it->t_ns == t_ns ? &it->pose : nullptr;
}

// The paper's values as a column group of a per-location table: "<source>" over its columns.
void AddPaperColumns(Table* t, const PaperValues* paper) {
  if (paper != nullptr) t->AddColumnGroup(paper->source, paper->columns);
}

// Row `row` of the paper's values (empty cells past its rows).
void AddPaperCells(const PaperValues* paper, size_t row, std::vector<Cell>* cells) {
  if (paper == nullptr) return;
  for (size_t c = 0; c < paper->columns.size(); ++c) {
    const bool have = row < paper->rows.size() && c < paper->rows[row].size();
    cells->push_back(have && !paper->rows[row][c].empty() ? Cell::Text(paper->rows[row][c])
                                                          : Cell::Empty());
  }
}

std::string PaperCaption(const PaperValues* paper) {
  if (paper == nullptr) return "";
  return "; the columns under \"" + paper->source +
         "\" are the thesis's own figures as printed there (from the "
         "experiment file's paper_values), not results of this workbench" +
         (paper->note.empty() ? "" : " (" + paper->note + ")");
}

Table ReportBuilder::ThesisLocationsTable() const {
  Table t;
  t.title = "Robot locations (thesis Tables 1 and 2 layout)";
  t.units = "cm (x to the right, z forward), deg (heading, counter-clockwise, modulo 360)";
  t.alignment =
      "none beyond the common start: every trajectory relative to its first pose (the thesis "
      "adds its start offset x = 257.5 cm)";
  t.averaging =
      "one pose per location (frame); dx, dz: step from the previous location; Error: "
      "planar distance to the true location" +
      RepeatAveraging(repeats_);
  t.run_count = repeats_;
  const PaperValues* paper = Paper(ExperimentTable::kThesisLocations);
  t.averaging += PaperCaption(paper);
  t.AddColumn("Location");
  AddPaperColumns(&t, paper);
  t.AddColumnGroup("True", {"x", "z", "dx", "dz"});
  for (const ExperimentVariant& v : e_.variants) {
    t.AddColumnGroup(v.label, {"theta", "x", "z", "dx", "dz", "Error"});
  }
  std::string note;
  for (size_t s = 0; s < e_.sequences.size(); ++s) {
    t.AddRowGroup(e_.sequences[s].label);
    const RunData* truth = AnyWithGroundTruth(s);
    if (truth == nullptr) {
      std::vector<Cell> cells = {Cell::Text("-")};
      while (cells.size() < t.columns.size()) cells.push_back(Cell::Text("n/a"));
      t.AddRow(std::move(cells));
      continue;
    }
    const std::vector<TimedPose>& gt = truth->gt;
    const std::vector<size_t> locations = Locations(gt.size(), &note);
    for (size_t li = 0; li < locations.size(); ++li) {
      const size_t k = locations[li];
      const size_t prev = li > 0 ? locations[li - 1] : k;
      const ThesisPose g = ToThesis(gt[k].pose), gp = ToThesis(gt[prev].pose);
      std::vector<Cell> cells = {Cell::Integer(static_cast<int64_t>(li))};
      AddPaperCells(paper, li, &cells);
      cells.push_back(Cell::Number(g.x_cm, 1));
      cells.push_back(Cell::Number(g.z_cm, 1));
      cells.push_back(li > 0 ? Cell::Number(g.x_cm - gp.x_cm, 1) : Cell::Empty());
      cells.push_back(li > 0 ? Cell::Number(g.z_cm - gp.z_cm, 1) : Cell::Empty());
      for (size_t v = 0; v < e_.variants.size(); ++v) {
        const auto at = [&](const RunData& d, size_t frame) {
          const Eigen::Isometry3d* p = PoseAt(d.est, gt[frame].t_ns);
          return p != nullptr ? ToThesis(*p) : ThesisPose{};
        };
        cells.push_back(Aggregate(v, s, 2, [&](const RunData& d) { return at(d, k).theta_deg; }));
        cells.push_back(Aggregate(v, s, 1, [&](const RunData& d) { return at(d, k).x_cm; }));
        cells.push_back(Aggregate(v, s, 1, [&](const RunData& d) { return at(d, k).z_cm; }));
        for (int axis = 0; axis < 2; ++axis) {
          if (li == 0) {
            cells.push_back(Cell::Empty());
            continue;
          }
          cells.push_back(Aggregate(v, s, 1, [&](const RunData& d) {
            const ThesisPose a = at(d, k), b = at(d, prev);
            return axis == 0 ? a.x_cm - b.x_cm : a.z_cm - b.z_cm;
          }));
        }
        cells.push_back(Aggregate(v, s, 1, [&](const RunData& d) {
          const ThesisPose a = at(d, k);
          return std::hypot(a.x_cm - g.x_cm, a.z_cm - g.z_cm);
        }));
      }
      t.AddRow(std::move(cells));
    }
  }
  if (!note.empty()) t.note = note;
  return t;
}

std::optional<Table> ReportBuilder::ThesisStatisticsTable(std::vector<std::string>* notes) const {
  Table t;
  t.title = "Feature statistics per location (thesis Table 4 layout)";
  t.units = "features";
  t.alignment = "not applicable";
  const PaperValues* paper = Paper(ExperimentTable::kThesisStatistics);
  t.averaging =
      "one frame per location: Found = left, right: the left image's features (found at "
      "location 0; tracked plus replaced after it, the tracker's survivors topped up with new "
      "detections to the target count) and the right image's detections; Matched = "
      "stereo-matched; Tracked = carried over by the tracker; Used = shifts that entered the "
      "position estimate after the estimator's outlier gate (the thesis's 40 cm), '-' where no "
      "estimate was made (too few tracked features with 3D points before or after the gate)" +
      RepeatAveraging(repeats_) + PaperCaption(paper);
  t.run_count = repeats_;
  t.AddColumn("Location");
  AddPaperColumns(&t, paper);
  std::vector<size_t> variants;
  for (size_t v = 0; v < e_.variants.size(); ++v) {
    if (!HasDetector(v)) continue;
    variants.push_back(v);
    t.AddColumnGroup(e_.variants[v].label, {"Found", "Matched", "Tracked", "Used"});
  }
  if (variants.empty()) {
    notes->push_back("thesis_statistics: no variant has a detector; the table is left out");
    return std::nullopt;
  }
  std::string note;
  for (size_t s = 0; s < e_.sequences.size(); ++s) {
    t.AddRowGroup(e_.sequences[s].label);
    size_t frames = 0;
    for (size_t v : variants) {
      if (const RunData* d = FirstData(v, s)) frames = std::max(frames, d->frames.rows());
    }
    const std::vector<size_t> locations = Locations(frames, &note);
    for (size_t li = 0; li < locations.size(); ++li) {
      const size_t k = locations[li];
      std::vector<Cell> cells = {Cell::Integer(static_cast<int64_t>(li))};
      AddPaperCells(paper, li, &cells);
      for (size_t v : variants) {
        const Cell left = Aggregate(v, s, 0, [&](const RunData& d) {
          return d.frames.At("tracked", k) + d.frames.At("replaced", k);
        });
        const Cell right =
            Aggregate(v, s, 0, [&](const RunData& d) { return d.frames.At("detected_right", k); });
        cells.push_back(Cell::Text(left.text() + "," + right.text()));  // as the thesis prints
        cells.push_back(
            Aggregate(v, s, 0, [&](const RunData& d) { return d.frames.At("matched", k); }));
        if (li == 0) {
          cells.push_back(Cell::Empty());  // nothing to track from at the first location
          cells.push_back(Cell::Empty());
          continue;
        }
        cells.push_back(
            Aggregate(v, s, 0, [&](const RunData& d) { return d.frames.At("tracked", k); }));
        // The gate's survivors where an estimate was made; "-" where none of the repeats made
        // one.
        bool any_estimate = false;
        for (int rep = 0; rep < repeats_; ++rep) {
          if (const RunData* d = Data(v, s, rep)) {
            any_estimate = any_estimate || d->frames.At("estimate_valid", k) == 1;
          }
        }
        cells.push_back(any_estimate ? Aggregate(v, s, 0,
                                                 [&](const RunData& d) {
                                                   return d.frames.At("estimate_valid", k) == 1
                                                              ? d.frames.At("estimate_inliers", k)
                                                              : kNaN;
                                                 })
                                     : Cell::Text("-"));
      }
      t.AddRow(std::move(cells));
    }
  }
  if (!note.empty()) t.note = note;
  return t;
}

// A plot in the report's format, and as PNG for report.html.
template <class P>
ReportPlot MakePlot(const std::string& title, const std::string& stem, const P& plot,
                    PlotFormat format) {
  ReportPlot p;
  p.title = title;
  p.file = "plots/" + stem + "." + PlotFormatExtension(format);
  p.png = plot.Encode(PlotFormat::kPng);
  p.bytes = format == PlotFormat::kPng ? p.png : plot.Encode(format);
  return p;
}

// Thesis Table 3: each feature matched at the first location, its measured 3D position against
// the true one (feature_truth.csv: the synthetic world's depth at the feature's left pixel), in
// the thesis's axes (x to the right, y up, z forward; cm). Then the thesis's own table.
std::vector<Table> ReportBuilder::ThesisFeaturesTables(std::vector<std::string>* notes) const {
  std::vector<Table> out;
  Table t;
  t.title =
      "Measured and true 3D positions of the features matched at location 0 (thesis "
      "Table 3 layout)";
  t.units =
      "cm; x to the right, y up (height above the floor), z forward, in the robot frame at "
      "location 0 (the thesis's x, y are on the wall, from its bottom-left corner)";
  t.alignment = "none: both in the robot frame of the first location (the true pose)";
  t.averaging =
      "one row per stereo-matched feature of the first frame of each variant's first repeat; "
      "True: where the left pixel's ray meets the synthetic world (its ground-truth depth "
      "image, nearest pixel); dx, dy, dz = measured - true; Mean: over the features";
  t.run_count = 1;
  t.AddColumn("Feature");
  t.AddColumnGroup("Measured", {"x", "y", "z"});
  t.AddColumnGroup("True", {"x", "y", "z"});
  t.AddColumn("dx");
  t.AddColumn("dy");
  t.AddColumn("dz");
  bool any = false;
  for (size_t s = 0; s < e_.sequences.size(); ++s) {
    for (size_t v = 0; v < e_.variants.size(); ++v) {
      if (!HasDetector(v)) continue;
      const RunData* d = FirstData(v, s);
      const std::string group = e_.sequences[s].label + ", " + e_.variants[v].label;
      if (d == nullptr || d->feature_truth.rows() == 0) {
        notes->push_back("thesis_features: " + group +
                         ": no feature_truth.csv (the source gives no ground-truth depth; "
                         "synthetic sources need groundtruth_depth=true)");
        continue;
      }
      const FramesTable& f = d->feature_truth;
      const double first_frame = f.At("frame", 0);
      t.AddRowGroup(group);
      double sum[3] = {0, 0, 0};
      int n = 0;
      for (size_t r = 0; r < f.rows() && f.At("frame", r) == first_frame; ++r) {
        // Robot frame (x forward, y left, z up) to the thesis's (x right, y up, z forward).
        const double m[3] = {-f.At("y_m", r) * 100, f.At("z_m", r) * 100, f.At("x_m", r) * 100};
        const double g[3] = {-f.At("true_y_m", r) * 100, f.At("true_z_m", r) * 100,
                             f.At("true_x_m", r) * 100};
        std::vector<Cell> cells = {Cell::Integer(static_cast<int64_t>(f.At("id", r)))};
        for (double x : m) cells.push_back(Cell::Number(x, 1));
        for (double x : g) cells.push_back(Cell::Number(x, 1));
        for (int i = 0; i < 3; ++i) {
          cells.push_back(Cell::Number(m[i] - g[i], 1));
          sum[i] += m[i] - g[i];
        }
        ++n;
        t.AddRow(std::move(cells));
      }
      if (n > 0) {
        std::vector<Cell> cells = {Cell::Text("Mean")};
        for (int i = 0; i < 6; ++i) cells.push_back(Cell::Empty());
        for (double x : sum) cells.push_back(Cell::Number(x / n, 1));
        t.AddRow(std::move(cells));
        any = true;
      }
    }
  }
  if (any) out.push_back(std::move(t));
  if (const PaperValues* paper = Paper(ExperimentTable::kThesisFeatures)) {
    Table p;
    p.title = paper->source + " (beside the table above)";
    p.units = "cm, as printed in the thesis";
    p.alignment = "as in the thesis";
    p.averaging =
        "the thesis's own figures (from the experiment file's paper_values), not "
        "results of this workbench" +
        (paper->note.empty() ? std::string() : "; " + paper->note);
    p.run_count = 1;
    for (const std::string& c : paper->columns) p.AddColumn(c);
    for (const std::vector<std::string>& row : paper->rows) {
      std::vector<Cell> cells;
      for (const std::string& c : row) cells.push_back(c.empty() ? Cell::Empty() : Cell::Text(c));
      p.AddRow(std::move(cells));
    }
    out.push_back(std::move(p));
  }
  return out;
}

void ReportBuilder::AddPlots(ExperimentReport* report) const {
  const PlotFormat format = o_.plot_format;
  // Translation error over time, no alignment beyond the common start (the robot-frame files).
  struct ErrorSeries {
    std::vector<double> t_s, error_m, x, y;
  };
  const auto errors_of = [](const RunData& d) {
    ErrorSeries e;
    const Association a = AssociateByTime(d.gt, d.est);
    const int64_t t0 = d.gt.front().t_ns;
    for (const auto& [gi, ei] : a.pairs) {
      e.t_s.push_back((d.gt[gi].t_ns - t0) * 1e-9);
      e.error_m.push_back((d.est[ei].pose.translation() - d.gt[gi].pose.translation()).norm());
      e.x.push_back(d.est[ei].pose.translation().x());
      e.y.push_back(d.est[ei].pose.translation().y());
    }
    return e;
  };
  for (size_t s = 0; s < e_.sequences.size(); ++s) {
    const std::string& label = e_.sequences[s].label;
    const std::string file_label = e_.sequences[s].dir_name;
    const RunData* truth = AnyWithGroundTruth(s);

    PlotOptions o;
    o.title = "Trajectories, " + label + " (top-down, common start)";
    o.x_label = "x [m]";
    o.y_label = "y [m]";
    o.equal_axes = true;
    LinePlot trajectories(o);
    LineSeries gt_series{"ground truth", {}, {}};
    gt_series.color = cv::Scalar(0, 0, 0);
    gt_series.dashed = true;
    if (truth != nullptr) {
      for (const TimedPose& p : truth->gt) {
        gt_series.x.push_back(p.pose.translation().x());
        gt_series.y.push_back(p.pose.translation().y());
      }
      trajectories.AddSeries(gt_series);
    }
    PlotOptions eo;
    eo.title = "Translation error, " + label + " (no alignment beyond the common start)";
    eo.x_label = "t [s]";
    eo.y_label = "error [m]";
    eo.y_from_zero = true;
    LinePlot errors(eo);
    PlotOptions mo;
    mo.title = "Stereo-matched features per frame, " + label;
    mo.x_label = "frame";
    mo.y_label = "features";
    mo.y_from_zero = true;
    LinePlot matched(mo);
    bool any_matched = false;
    std::vector<ReportPlot> colored;
    for (size_t v = 0; v < e_.variants.size(); ++v) {
      const RunData* d = FirstData(v, s);
      if (d == nullptr) continue;
      const cv::Scalar color = PlotColor(v);
      LineSeries est{e_.variants[v].label, {}, {}, color};
      for (const TimedPose& p : d->est) {
        est.x.push_back(p.pose.translation().x());
        est.y.push_back(p.pose.translation().y());
      }
      trajectories.AddSeries(std::move(est));
      if (!d->gt.empty()) {
        const ErrorSeries es = errors_of(*d);
        // evo's APE plot: the error, its mean (dashed), median (dotted) and mean +- std (band).
        std::vector<double> finite = es.error_m;
        const double mean = Mean(finite), sd = PopulationStd(finite);
        const double median = Percentile(finite, 50);
        if (std::isfinite(mean)) {
          errors.AddBand({"", mean - sd, mean + sd, color});
          errors.AddLine({"", mean, color, HorizontalLine::kDashed});
          errors.AddLine({"", median, color, HorizontalLine::kDotted});
        }
        errors.AddSeries({e_.variants[v].label, es.t_s, es.error_m, color});
        // evo's trajectory coloured by the error.
        PlotOptions co = o;
        co.title = e_.variants[v].label + " on " + label + ", coloured by the translation error";
        co.colorbar_label = "error [m]";
        LinePlot by_error(co);
        if (truth != nullptr) by_error.AddSeries(gt_series);
        LineSeries c{e_.variants[v].label, es.x, es.y};
        c.values = es.error_m;
        c.thickness_px = 3;
        by_error.AddSeries(std::move(c));
        colored.push_back(MakePlot(co.title,
                                   "trajectory-error-" + e_.variants[v].dir_name + "-" + file_label,
                                   by_error, format));
      }
      if (HasStereo(v)) {
        if (const std::vector<double>* c = d->frames.Column("matched")) {
          LineSeries m{e_.variants[v].label, {}, *c, color};
          for (size_t i = 0; i < c->size(); ++i) m.x.push_back(static_cast<double>(i));
          matched.AddSeries(std::move(m));
          any_matched = true;
        }
      }
    }
    if (truth != nullptr) {
      // The key of the lines that carry no name of their own.
      errors.AddLine({"mean (dashed)", kNaN, cv::Scalar(90, 90, 90), HorizontalLine::kDashed});
      errors.AddLine({"median (dotted)", kNaN, cv::Scalar(90, 90, 90), HorizontalLine::kDotted});
      errors.AddBand({"mean +- std", kNaN, kNaN, cv::Scalar(90, 90, 90)});
    }
    report->plots.push_back(MakePlot(o.title, "trajectories-" + file_label, trajectories, format));
    for (ReportPlot& p : colored) report->plots.push_back(std::move(p));
    if (truth != nullptr) {
      report->plots.push_back(MakePlot(eo.title, "errors-" + file_label, errors, format));
    }
    if (any_matched) {
      report->plots.push_back(MakePlot(mo.title, "matched-" + file_label, matched, format));
    }
  }

  // Box plots over every (sequence, repeat) run of a variant.
  for (int which = 0; which < 2; ++which) {
    PlotOptions xo;
    xo.title = which == 0 ? "ATE translation RMSE over sequences and repeats (SE(3) aligned)"
                          : "RPE translation RMSE over 1 frame, over sequences and repeats";
    xo.y_label = which == 0 ? "ATE RMSE [m]" : "RPE RMSE [m]";
    xo.y_from_zero = true;
    BoxPlot box(xo);
    size_t values = 0;
    for (size_t v = 0; v < e_.variants.size(); ++v) {
      BoxGroup g{e_.variants[v].label, {}, PlotColor(v)};
      for (size_t s = 0; s < e_.sequences.size(); ++s) {
        for (int rep = 0; rep < repeats_; ++rep) {
          const RunData* d = Data(v, s, rep);
          if (d == nullptr) continue;
          if (which == 0 && d->ate) g.values.push_back(d->ate->translation_m.rmse);
          if (which == 1 && d->rpe) g.values.push_back(d->rpe->translation_m.rmse);
        }
      }
      values += g.values.size();
      box.AddGroup(std::move(g));
    }
    if (values > 0) {
      report->plots.push_back(MakePlot(xo.title, which == 0 ? "box-ate" : "box-rpe", box, format));
    }
  }

  // Mean time per stage (the means add up to the mean frame time, unlike medians).
  std::vector<std::string> categories;
  for (const ExperimentVariant& v : e_.variants) categories.push_back(v.label);
  PlotOptions bo;
  bo.title = "Mean time per stage (all frames of all sequences)";
  bo.y_label = "ms per frame";
  BarChart bars(categories, true, bo);
  for (size_t k = 0; k + 1 < std::size(kStageColumns); ++k) {
    BarSeries series{kStageNames[k], {}};
    for (size_t v = 0; v < e_.variants.size(); ++v) {
      std::vector<double> all;
      for (size_t s = 0; s < e_.sequences.size(); ++s) {
        for (int rep = 0; rep < repeats_; ++rep) {
          const RunData* d = Data(v, s, rep);
          if (d == nullptr) continue;
          if (const std::vector<double>* c = d->frames.Column(kStageColumns[k])) {
            all.insert(all.end(), c->begin(), c->end());
          }
        }
      }
      const double m = Mean(all);
      series.values.push_back(std::isfinite(m) ? std::max(0.0, m) : 0.0);
    }
    bars.AddSeries(std::move(series));
  }
  report->plots.push_back(MakePlot(bo.title, "time-per-stage", bars, format));
}

ExperimentReport ReportBuilder::Build() {
  ExperimentReport report;
  report.title = "Experiment " + e_.name;
  std::vector<std::string> notes;

  // Odometry notes, once per distinct note, in the order of their first sequence.
  std::vector<std::pair<std::string, std::vector<std::string>>> odometry;
  for (size_t s = 0; s < e_.sequences.size(); ++s) {
    for (size_t v = 0; v < e_.variants.size(); ++v) {
      const RunData* d = FirstData(v, s);
      if (d == nullptr || d->odometry_note.empty()) continue;
      auto it = std::find_if(odometry.begin(), odometry.end(),
                             [&](const auto& n) { return n.first == d->odometry_note; });
      if (it == odometry.end()) it = odometry.insert(odometry.end(), {d->odometry_note, {}});
      auto& labels = it->second;
      if (std::find(labels.begin(), labels.end(), e_.sequences[s].label) == labels.end()) {
        labels.push_back(e_.sequences[s].label);
      }
    }
  }
  for (const auto& [note, labels] : odometry) {
    std::string list;
    for (const std::string& l : labels) list += (list.empty() ? "" : ", ") + l;
    notes.push_back("Odometry of " + list + ": " + note);
  }
  // Variants whose fusion assumes planar motion (the papers' ground robots) say so.
  for (const ExperimentVariant& v : e_.variants) {
    const ParamValues& fusion = v.pipeline.fusion.params;
    if (fusion.Has("planar") && fusion.GetBool("planar")) {
      notes.push_back("Planar model: " + v.label + " (fusion " + v.pipeline.fusion.plugin +
                      " with planar: true estimates x, y and heading only, z = 0, no roll or "
                      "pitch: a ground robot on a flat floor)");
    }
  }
  // In (sequence, variant, repeat) order, not the order the runs finished in.
  std::vector<size_t> order(r_.runs.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const CompareRun &x = r_.runs[a], &y = r_.runs[b];
    return std::tie(x.sequence, x.variant, x.repeat) < std::tie(y.sequence, y.variant, y.repeat);
  });
  for (size_t i : order) {
    const CompareRun& run = r_.runs[i];
    std::string where = e_.variants[run.variant].label + " on " + e_.sequences[run.sequence].label;
    if (repeats_ > 1) where += " (repeat " + std::to_string(run.repeat + 1) + ")";
    const std::string log = fs::path(run.dir).lexically_relative(r_.out_dir).string() + "/log.txt";
    if (run.state == RunState::kFailed) {
      notes.push_back("Failed run: " + where + ": " + run.reason + " (log: " + log + ")");
    } else if (!data_[i].ok) {
      notes.push_back("Failed run: " + where + ": unreadable results: " + data_[i].error);
    }
  }

  report.tables.push_back(RunsTable());
  for (ExperimentTable table : e_.tables) {
    switch (table) {
      case ExperimentTable::kPaperAxisErrors:
        report.tables.push_back(PaperAxisErrorsTable());
        break;
      case ExperimentTable::kFeatureCounts:
        if (auto t = FeatureCountsTable(&notes)) report.tables.push_back(std::move(*t));
        break;
      case ExperimentTable::kAte:
        report.tables.push_back(AteTableOf(false));
        break;
      case ExperimentTable::kAteUnaligned:
        report.tables.push_back(AteTableOf(true));
        break;
      case ExperimentTable::kRpe:
        report.tables.push_back(RpeTableOf());
        break;
      case ExperimentTable::kKittiDrift:
        report.tables.push_back(KittiDriftTableOf());
        break;
      case ExperimentTable::kRuntime:
        report.tables.push_back(RuntimeTable());
        break;
      case ExperimentTable::kThesisLocations:
        report.tables.push_back(ThesisLocationsTable());
        break;
      case ExperimentTable::kThesisStatistics:
        if (auto t = ThesisStatisticsTable(&notes)) report.tables.push_back(std::move(*t));
        break;
      case ExperimentTable::kThesisFeatures:
        for (Table& t : ThesisFeaturesTables(&notes)) report.tables.push_back(std::move(t));
        break;
    }
  }
  if (o_.plots) AddPlots(&report);
  report.renders = o_.renders;
  report.results = CollectResults(e_, r_, &notes);
  if (o_.point_clouds) report.point_cloud_html = PointCloudViews(e_, r_);
  notes.insert(notes.end(), o_.notes.begin(), o_.notes.end());
  report.notes = std::move(notes);
  return report;
}

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&t));
  return buf;
}

std::vector<uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

ExperimentReport BuildExperimentReport(const ExperimentConfig& experiment,
                                       const CompareResult& result,
                                       const ExperimentReportOptions& options) {
  return ReportBuilder(experiment, result, options).Build();
}

void WriteExperimentReport(const ExperimentReport& report, const std::string& out_dir,
                           const std::string& command_line) {
  EnsureWritableDir(out_dir);
  if (!report.plots.empty()) EnsureWritableDir(out_dir + "/plots");
  for (const ReportPlot& p : report.plots) {
    WriteFileAtomic(out_dir + "/" + p.file, p.bytes);
    // The same plot in another format, from an earlier compare with another --plot-format.
    const fs::path file(out_dir + "/" + p.file);
    for (const char* ext : {".png", ".svg", ".pdf"}) {
      if (file.extension() == ext) continue;
      std::error_code ec;
      fs::remove(fs::path(file).replace_extension(ext), ec);
    }
  }
  const std::string generated = "Generated " + UtcNow() + " by stereobench compare.";

  std::string md = "# " + report.title + "\n\n" + generated + "\n\n";
  if (!command_line.empty()) md += "```\n" + command_line + "\n```\n\n";
  HtmlPage html(report.title);
  html.AddRawHtml(ReportErrorHookHtml());
  html.AddParagraph(generated);
  if (!command_line.empty()) html.AddPreformatted(command_line);
  if (!report.notes.empty()) {
    md += "## Notes\n\n";
    std::string list = "<ul>";
    for (const std::string& n : report.notes) {
      md += "- " + n + "\n";
      list += "<li>" + EscapeHtml(n) + "</li>";
    }
    md += "\n";
    html.AddSection("Notes");
    html.AddRawHtml(list + "</ul>");
  }
  std::string csv, tex = "% stereobench compare tables; needs \\usepackage{booktabs}\n\n";
  for (const Table& t : report.tables) {
    // The section heading carries the title; the table's own bold title would repeat it.
    Table untitled = t;
    untitled.title.clear();
    md += "## " + t.title + "\n\n" + RenderMarkdown(untitled) + "\n";
    html.AddSection(t.title);
    html.AddTable(t);
    csv += RenderCsv(t) + "\n";
    tex += RenderLatex(t) + "\n";
  }
  if (!report.plots.empty()) {
    md += "## Plots\n\n";
    html.AddSection("Plots");
    for (size_t i = 0; i < report.plots.size(); ++i) {
      md += "![" + report.plots[i].title + "](" + report.plots[i].file + ")\n\n";
      const std::string& png = report.plots[i].png;
      html.AddPng(std::vector<uint8_t>(png.begin(), png.end()), report.plots[i].title);
    }
  }
  if (!report.point_cloud_html.empty()) {
    md += "## Maps\n\nInteractive in report.html (drag to orbit, wheel to zoom).\n\n";
    html.AddSection("Maps (interactive)");
    for (const std::string& view : report.point_cloud_html) html.AddRawHtml(view);
  }
  if (!report.renders.empty()) {
    md += "## Renders\n\n";
    html.AddSection("Renders");
    for (const auto& [caption, file] : report.renders) {
      md += "[![" + caption + "](" + file + ")](" + file + ")\n\n";
      const std::vector<uint8_t> png = ReadBytes(out_dir + "/" + file);
      if (png.empty()) {
        html.AddParagraph(caption + ": " + file + " could not be read");
      } else {
        html.AddPng(png, caption);
      }
    }
  }
  if (!report.plots.empty() && report.plots.front().file.find(".svg") == std::string::npos) {
    // The figures for a paper, beside tables.tex (pdflatex takes PDF and PNG, not SVG).
    std::string fig = "% stereobench compare figures; needs \\usepackage{graphicx}\n\n";
    for (const ReportPlot& p : report.plots) {
      fig += "\\begin{figure}[tbp]\n  \\centering\n  \\includegraphics[width=\\linewidth]{" +
             p.file + "}\n  \\caption{" + LatexText(p.title) + "}\n\\end{figure}\n\n";
    }
    WriteFileAtomic(out_dir + "/figures.tex", fig);
  }
  WriteFileAtomic(out_dir + "/tables.csv", csv);
  WriteFileAtomic(out_dir + "/results.csv", FormatResultsCsv(report.results));
  WriteFileAtomic(out_dir + "/tables.tex", tex);
  WriteFileAtomic(out_dir + "/report.md", md);
  html.AddRawHtml(ReportStatusHtml());
  html.Write(out_dir + "/report.html");
}

}  // namespace stereobench
