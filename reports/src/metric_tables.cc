#include "stereobench/reports/metric_tables.h"

#include "stereobench/error.h"

#include <cstdio>

namespace stereobench {
namespace {

void CheckSameSize(size_t names, size_t results, const char* what) {
  if (names != results) {
    throw Error(ErrorCode::kInternal, std::string(what) + ": " + std::to_string(names) +
                                          " names for " + std::to_string(results) + " results");
  }
}

}  // namespace

Table PaperAxisTable(const std::vector<std::string>& variant_names,
                     const std::vector<std::vector<PaperAxisErrors>>& results,
                     const std::vector<std::string>& experiment_names, int run_count,
                     int precision) {
  Table t;
  t.title = "Per-axis position error (Kim et al., Table 1 layout)";
  t.units =
      "mm; in the robot's ground-plane axes whatever the dataset's file frame: x along the "
      "robot's initial heading, y to its left";
  t.alignment = "none beyond the common start (each trajectory relative to its first pose)";
  t.averaging =
      "Average is the signed mean and Max the largest |error| over the frames of a run; "
      "RMSE is the true root mean square and Std the standard deviation";
  t.run_count = run_count;
  t.AddColumn("Error", ColumnAlign::kLeft);
  for (const std::string& v : variant_names) t.AddColumnGroup(v, {"x", "y"});
  for (size_t e = 0; e < results.size(); ++e) {
    CheckSameSize(variant_names.size(), results[e].size(), "PaperAxisTable");
    t.AddRowGroup(e < experiment_names.size() ? experiment_names[e]
                                              : "Experiment " + std::to_string(e + 1));
    const char* labels[] = {"Average", "Max", "RMSE", "Std"};
    for (int row = 0; row < 4; ++row) {
      std::vector<Cell> cells = {Cell::Text(labels[row])};
      for (const PaperAxisErrors& p : results[e]) {
        for (const AxisErrorStats* a : {&p.x, &p.y}) {
          const double v = row == 0   ? a->average_mm
                           : row == 1 ? a->max_abs_mm
                           : row == 2 ? a->rmse_mm
                                      : a->std_mm;
          cells.push_back(Cell::Number(v, precision));
        }
      }
      t.AddRow(std::move(cells));
    }
  }
  return t;
}

Table AteTable(const std::vector<std::string>& names, const std::vector<AteResult>& results,
               int run_count, int precision) {
  CheckSameSize(names.size(), results.size(), "AteTable");
  Table t;
  t.title = "Absolute trajectory error";
  t.units = "m (translation), deg (rotation)";
  t.alignment = results.empty() ? "" : std::string(ToString(results.front().alignment));
  if (t.alignment == "se3") t.alignment = "SE(3) Umeyama";
  if (t.alignment == "sim3") t.alignment = "Sim(3) Umeyama (with scale)";
  if (t.alignment == "se2") t.alignment = "SE(2) planar Umeyama";
  if (t.alignment == "first") t.alignment = "first pose";
  t.averaging = "statistics over all matched poses (timestamps within the association tolerance)";
  t.run_count = run_count;
  t.AddColumn("Variant", ColumnAlign::kLeft);
  t.AddColumnGroup("Translation", {"RMSE", "Mean", "Median", "Std", "Min", "Max"});
  t.AddColumnGroup("Rotation", {"RMSE"});
  t.AddColumn("Poses");
  for (size_t i = 0; i < results.size(); ++i) {
    const ErrorStats& s = results[i].translation_m;
    t.AddRow({Cell::Text(names[i]), Cell::Number(s.rmse, precision),
              Cell::Number(s.mean, precision), Cell::Number(s.median, precision),
              Cell::Number(s.std, precision), Cell::Number(s.min, precision),
              Cell::Number(s.max, precision), Cell::Number(results[i].rotation_deg.rmse, 3),
              Cell::Integer(static_cast<int64_t>(results[i].matched))});
  }
  return t;
}

Table RpeTable(const std::vector<std::string>& names, const std::vector<RpeResult>& results,
               const std::string& delta, int run_count, int precision) {
  CheckSameSize(names.size(), results.size(), "RpeTable");
  Table t;
  t.title = "Relative pose error over " + delta;
  t.units = "m (translation), deg (rotation)";
  t.alignment = "none (relative motions)";
  t.averaging = "statistics over all pose pairs " + delta + " apart";
  t.run_count = run_count;
  t.AddColumn("Variant", ColumnAlign::kLeft);
  t.AddColumnGroup("Translation", {"RMSE", "Mean", "Max"});
  t.AddColumnGroup("Rotation", {"RMSE", "Mean", "Max"});
  t.AddColumn("Pairs");
  for (size_t i = 0; i < results.size(); ++i) {
    const ErrorStats& tr = results[i].translation_m;
    const ErrorStats& rot = results[i].rotation_deg;
    t.AddRow({Cell::Text(names[i]), Cell::Number(tr.rmse, precision),
              Cell::Number(tr.mean, precision), Cell::Number(tr.max, precision),
              Cell::Number(rot.rmse, 3), Cell::Number(rot.mean, 3), Cell::Number(rot.max, 3),
              Cell::Integer(static_cast<int64_t>(results[i].pairs))});
  }
  return t;
}

Table KittiDriftTable(const std::vector<std::string>& names,
                      const std::vector<KittiDriftResult>& results,
                      const std::vector<double>& lengths_m, int run_count) {
  CheckSameSize(names.size(), results.size(), "KittiDriftTable");
  std::string lengths;
  for (size_t i = 0; i < lengths_m.size(); ++i) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%s%g", i ? ", " : "", lengths_m[i]);
    lengths += buf;
  }
  Table t;
  t.title = "KITTI odometry drift";
  t.units = "t_err in %, r_err in deg/100 m";
  t.alignment = "none (segment-relative, KITTI devkit protocol)";
  t.averaging = "mean over all segments of lengths " + lengths + " m";
  t.run_count = run_count;
  t.note = "n/a: the trajectory is shorter than every segment length";
  t.AddColumn("Variant", ColumnAlign::kLeft);
  t.AddColumn("Segments");
  t.AddColumn("t_err [%]");
  t.AddColumn("r_err [deg/100 m]");
  for (size_t i = 0; i < results.size(); ++i) {
    t.AddRow({Cell::Text(names[i]), Cell::Integer(static_cast<int64_t>(results[i].segments)),
              Cell::Number(results[i].t_err_percent, 3),
              Cell::Number(results[i].r_err_deg_per_100m, 3)});
  }
  return t;
}

}  // namespace stereobench
