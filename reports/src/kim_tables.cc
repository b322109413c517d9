#include "paper_tables.h"

#include <map>
#include <optional>

namespace stereobench::report_internal {
namespace {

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

}  // namespace

Table PaperAxisErrorsTable(const ReportContext& c) {
  const ExperimentConfig& ex = c.experiment();
  // The paper's Table 1: one row group per experiment and axis (its "Error" 1, 2, ... : x then
  // y of each experiment), Average, Max, RMSE rows, a column per method; here each variant's
  // column, and beside it the paper's figure where the experiment file gives one. Max is the
  // paper's: the largest signed error (its y rows read Average -3, Max 0 or 1), not |error|.
  const ExperimentTable kTable = ExperimentTable::kPaperAxisErrors;
  auto has_figures = [&](size_t v) {
    for (const PaperFigure& f : ex.paper_figures.values) {
      if (f.table == kTable && f.variant == ex.variants[v].label) return true;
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
      RepeatAveraging(c.repeats()) + PaperSourceText(ex.paper_figures, kTable);
  t.run_count = c.repeats();
  t.AddColumn("Error", ColumnAlign::kLeft);
  for (size_t v = 0; v < ex.variants.size(); ++v) {
    if (has_figures(v)) {
      t.AddColumnGroup(ex.variants[v].label, {"ours", "paper"});
    } else {
      t.AddColumnGroup(ex.variants[v].label, {"ours"});
    }
  }
  const char* labels[] = {"Average", "Max", "RMSE", "Std"};
  const char* keys[] = {"average", "max", "rmse", nullptr};
  for (size_t s = 0; s < ex.sequences.size(); ++s) {
    for (int axis = 0; axis < 2; ++axis) {
      t.AddRowGroup(std::to_string(2 * s + axis + 1) + ": " + ex.sequences[s].label +
                    (axis == 0 ? ", x" : ", y"));
      for (int row = 0; row < 4; ++row) {
        std::vector<Cell> cells = {Cell::Text(labels[row])};
        for (size_t v = 0; v < ex.variants.size(); ++v) {
          cells.push_back(c.Aggregate(v, s, 0, [&](const RunData& d) {
            if (!d.axis) return kNaN;
            const AxisErrorStats& a = axis == 0 ? d.axis->x : d.axis->y;
            return row == 0   ? a.average_mm
                   : row == 1 ? a.max_signed_mm
                   : row == 2 ? a.rmse_mm
                              : a.std_mm;
          }));
          if (!has_figures(v)) continue;
          const PaperFigure* f =
              ex.paper_figures.Find(kTable, ex.sequences[s].label, ex.variants[v].label);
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

std::optional<Table> FeatureCountsTable(const ReportContext& c, std::vector<std::string>* notes) {
  const ExperimentConfig& ex = c.experiment();
  const ExperimentTable kTable = ExperimentTable::kFeatureCounts;
  Table t;
  t.title = "Stereo-matched features (Kim et al., Table 2 layout)";
  t.units = "features with a right-image correspondence";
  t.alignment = "not applicable";
  t.averaging =
      "Mean/frame over all frames of a run, Total summed over them; per-matcher columns count "
      "what each plugin of a chained stereo stage matched (frames.csv matched_<i>_<plugin>)" +
      RepeatAveraging(c.repeats()) + PaperSourceText(ex.paper_figures, kTable) +
      (PaperSourceText(ex.paper_figures, kTable).empty()
           ? ""
           : " (the paper's feature points a frame, against our Mean/frame)");
  t.run_count = c.repeats();
  t.AddColumn("Experiment", ColumnAlign::kLeft);
  std::vector<size_t> variants;
  std::vector<char> with_paper;
  for (size_t v = 0; v < ex.variants.size(); ++v) {
    if (!c.HasStereo(v)) continue;
    variants.push_back(v);
    bool paper = false;
    for (const PaperFigure& f : ex.paper_figures.values) {
      paper |= f.table == kTable && f.variant == ex.variants[v].label;
    }
    with_paper.push_back(paper);
    std::vector<std::string> headers = {"Mean/frame"};
    if (paper) headers.push_back("paper");
    headers.push_back("Total");
    const auto& stereo = ex.variants[v].pipeline.stereo;
    if (stereo.size() > 1) {
      for (const StageConfig& st : stereo) headers.push_back(st.plugin + " mean/frame");
    }
    t.AddColumnGroup(ex.variants[v].label, headers);
  }
  if (variants.empty()) {
    notes->push_back("feature_counts: no variant has a stereo stage; the table is left out");
    return std::nullopt;
  }
  for (size_t s = 0; s < ex.sequences.size(); ++s) {
    std::vector<Cell> cells = {Cell::Text(ex.sequences[s].label)};
    for (size_t i = 0; i < variants.size(); ++i) {
      const size_t v = variants[i];
      auto column_stats = [](const RunData& d, const std::string& column) {
        const std::vector<double>* c = d.frames.Find(column);
        return c != nullptr ? ComputeCountStats(*c) : CountStats{kNaN, kNaN, kNaN, kNaN, 0};
      };
      cells.push_back(c.Aggregate(
          v, s, 1, [&](const RunData& d) { return column_stats(d, frames_csv::kMatched).mean; }));
      if (with_paper[i]) {
        const PaperFigure* f =
            ex.paper_figures.Find(kTable, ex.sequences[s].label, ex.variants[v].label);
        const auto it = f != nullptr ? f->values.find("points_per_frame")
                                     : std::map<std::string, double>::const_iterator();
        cells.push_back(f != nullptr && it != f->values.end() ? Cell::Number(it->second, 0)
                                                              : Cell::Text("-"));
      }
      cells.push_back(c.Aggregate(
          v, s, 0, [&](const RunData& d) { return column_stats(d, frames_csv::kMatched).sum; }));
      const auto& stereo = ex.variants[v].pipeline.stereo;
      if (stereo.size() > 1) {
        for (size_t k = 0; k < stereo.size(); ++k) {
          const std::string column = MatchedByStageColumn(k, stereo[k].plugin);
          cells.push_back(
              c.Aggregate(v, s, 1, [&](const RunData& d) { return column_stats(d, column).mean; }));
        }
      }
    }
    t.AddRow(std::move(cells));
  }
  return t;
}

}  // namespace stereobench::report_internal
