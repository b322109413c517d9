#include "paper_tables.h"

#include <algorithm>
#include <cmath>

namespace stereobench::report_internal {
namespace {

namespace ft = feature_truth_csv;

std::vector<size_t> Locations(size_t frames, std::string* note) {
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

}  // namespace

Table ThesisLocationsTable(const ReportContext& c) {
  const ExperimentConfig& ex = c.experiment();
  Table t;
  t.title = "Robot locations (thesis Tables 1 and 2 layout)";
  t.units = "cm (x to the right, z forward), deg (heading, counter-clockwise, modulo 360)";
  t.alignment =
      "none beyond the common start: every trajectory relative to its first pose (the thesis "
      "adds its start offset x = 257.5 cm)";
  t.averaging =
      "one pose per location (frame); dx, dz: step from the previous location; Error: "
      "planar distance to the true location" +
      RepeatAveraging(c.repeats());
  t.run_count = c.repeats();
  const PaperValues* paper = c.Paper(ExperimentTable::kThesisLocations);
  t.averaging += PaperCaption(paper);
  t.AddColumn("Location");
  AddPaperColumns(&t, paper);
  t.AddColumnGroup("True", {"x", "z", "dx", "dz"});
  for (const ExperimentVariant& v : ex.variants) {
    t.AddColumnGroup(v.label, {"theta", "x", "z", "dx", "dz", "Error"});
  }
  std::string note;
  for (size_t s = 0; s < ex.sequences.size(); ++s) {
    t.AddRowGroup(ex.sequences[s].label);
    const RunData* truth = c.AnyWithGroundTruth(s);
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
      for (size_t v = 0; v < ex.variants.size(); ++v) {
        const auto at = [&](const RunData& d, size_t frame) {
          const Eigen::Isometry3d* p = PoseAt(d.est, gt[frame].t_ns);
          return p != nullptr ? ToThesis(*p) : ThesisPose{};
        };
        cells.push_back(c.Aggregate(v, s, 2, [&](const RunData& d) { return at(d, k).theta_deg; }));
        cells.push_back(c.Aggregate(v, s, 1, [&](const RunData& d) { return at(d, k).x_cm; }));
        cells.push_back(c.Aggregate(v, s, 1, [&](const RunData& d) { return at(d, k).z_cm; }));
        for (int axis = 0; axis < 2; ++axis) {
          if (li == 0) {
            cells.push_back(Cell::Empty());
            continue;
          }
          cells.push_back(c.Aggregate(v, s, 1, [&](const RunData& d) {
            const ThesisPose a = at(d, k), b = at(d, prev);
            return axis == 0 ? a.x_cm - b.x_cm : a.z_cm - b.z_cm;
          }));
        }
        cells.push_back(c.Aggregate(v, s, 1, [&](const RunData& d) {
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

std::optional<Table> ThesisStatisticsTable(const ReportContext& c,
                                           std::vector<std::string>* notes) {
  const ExperimentConfig& ex = c.experiment();
  Table t;
  t.title = "Feature statistics per location (thesis Table 4 layout)";
  t.units = "features";
  t.alignment = "not applicable";
  const PaperValues* paper = c.Paper(ExperimentTable::kThesisStatistics);
  t.averaging =
      "one frame per location: Found = left, right: the left image's features (found at "
      "location 0; tracked plus replaced after it, the tracker's survivors topped up with new "
      "detections to the target count) and the right image's detections; Matched = "
      "stereo-matched; Tracked = carried over by the tracker; Used = shifts that entered the "
      "position estimate after the estimator's outlier gate (the thesis's 40 cm), '-' where no "
      "estimate was made (too few tracked features with 3D points before or after the gate)" +
      RepeatAveraging(c.repeats()) + PaperCaption(paper);
  t.run_count = c.repeats();
  t.AddColumn("Location");
  AddPaperColumns(&t, paper);
  std::vector<size_t> variants;
  for (size_t v = 0; v < ex.variants.size(); ++v) {
    if (!c.HasDetector(v)) continue;
    variants.push_back(v);
    t.AddColumnGroup(ex.variants[v].label, {"Found", "Matched", "Tracked", "Used"});
  }
  if (variants.empty()) {
    notes->push_back("thesis_statistics: no variant has a detector; the table is left out");
    return std::nullopt;
  }
  std::string note;
  for (size_t s = 0; s < ex.sequences.size(); ++s) {
    t.AddRowGroup(ex.sequences[s].label);
    size_t frames = 0;
    for (size_t v : variants) {
      if (const RunData* d = c.FirstData(v, s)) frames = std::max(frames, d->frames.rows());
    }
    const std::vector<size_t> locations = Locations(frames, &note);
    for (size_t li = 0; li < locations.size(); ++li) {
      const size_t k = locations[li];
      std::vector<Cell> cells = {Cell::Integer(static_cast<int64_t>(li))};
      AddPaperCells(paper, li, &cells);
      for (size_t v : variants) {
        const Cell left = c.Aggregate(v, s, 0, [&](const RunData& d) {
          return d.frames.At(frames_csv::kTracked, k) + d.frames.At(frames_csv::kReplaced, k);
        });
        const Cell right = c.Aggregate(
            v, s, 0, [&](const RunData& d) { return d.frames.At(frames_csv::kDetectedRight, k); });
        cells.push_back(Cell::Text(left.text() + "," + right.text()));  // as the thesis prints
        cells.push_back(c.Aggregate(
            v, s, 0, [&](const RunData& d) { return d.frames.At(frames_csv::kMatched, k); }));
        if (li == 0) {
          cells.push_back(Cell::Empty());  // nothing to track from at the first location
          cells.push_back(Cell::Empty());
          continue;
        }
        cells.push_back(c.Aggregate(
            v, s, 0, [&](const RunData& d) { return d.frames.At(frames_csv::kTracked, k); }));
        // The gate's survivors where an estimate was made; "-" where none of the repeats made
        // one.
        bool any_estimate = false;
        for (int rep = 0; rep < c.repeats(); ++rep) {
          if (const RunData* d = c.Data(v, s, rep)) {
            any_estimate = any_estimate || d->frames.At(frames_csv::kEstimateValid, k) == 1;
          }
        }
        cells.push_back(
            any_estimate ? c.Aggregate(v, s, 0,
                                       [&](const RunData& d) {
                                         return d.frames.At(frames_csv::kEstimateValid, k) == 1
                                                    ? d.frames.At(frames_csv::kEstimateInliers, k)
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

// Thesis Table 3: each feature matched at the first location, its measured 3D position against
// the true one (feature_truth.csv: the synthetic world's depth at the feature's left pixel), in
// the thesis's axes (x to the right, y up, z forward; cm). Then the thesis's own table.
std::vector<Table> ThesisFeaturesTables(const ReportContext& c, std::vector<std::string>* notes) {
  const ExperimentConfig& ex = c.experiment();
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
  for (size_t s = 0; s < ex.sequences.size(); ++s) {
    for (size_t v = 0; v < ex.variants.size(); ++v) {
      if (!c.HasDetector(v)) continue;
      const RunData* d = c.FirstData(v, s);
      const std::string group = ex.sequences[s].label + ", " + ex.variants[v].label;
      if (d == nullptr || d->feature_truth.rows() == 0) {
        notes->push_back("thesis_features: " + group +
                         ": no feature_truth.csv (the source gives no ground-truth depth; "
                         "synthetic sources need groundtruth_depth=true)");
        continue;
      }
      const RunCsvColumns& f = d->feature_truth;
      const double first_frame = f.At(ft::kFrame, 0);
      t.AddRowGroup(group);
      double sum[3] = {0, 0, 0};
      int n = 0;
      for (size_t r = 0; r < f.rows() && f.At(ft::kFrame, r) == first_frame; ++r) {
        // Robot frame (x forward, y left, z up) to the thesis's (x right, y up, z forward).
        const double m[3] = {-f.At(ft::kYM, r) * 100, f.At(ft::kZM, r) * 100,
                             f.At(ft::kXM, r) * 100};
        const double g[3] = {-f.At(ft::kTrueYM, r) * 100, f.At(ft::kTrueZM, r) * 100,
                             f.At(ft::kTrueXM, r) * 100};
        std::vector<Cell> cells = {Cell::Integer(static_cast<int64_t>(f.At(ft::kId, r)))};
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
  if (const PaperValues* paper = c.Paper(ExperimentTable::kThesisFeatures)) {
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

}  // namespace stereobench::report_internal
