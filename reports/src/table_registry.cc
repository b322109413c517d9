#include "table_registry.h"

#include "generic_tables.h"
#include "paper_tables.h"
#include "stereobench/reports/experiment_report.h"

namespace stereobench::report_internal {
namespace {

using Tables = std::vector<Table>*;
using Notes = std::vector<std::string>*;

void Append(std::optional<Table> t, Tables tables) {
  if (t) tables->push_back(std::move(*t));
}

}  // namespace

const std::vector<ReportTableEntry>& ReportTableRegistry() {
  using C = const ReportContext&;
  static const std::vector<ReportTableEntry> registry = {
      {"paper_axis_errors", "Kim et al. Table 1: x/y Average, Max, RMSE in mm",
       [](C c, Tables t, Notes) { t->push_back(PaperAxisErrorsTable(c)); }},
      {"feature_counts", "Kim et al. Table 2: stereo-matched features",
       [](C c, Tables t, Notes n) { Append(FeatureCountsTable(c, n), t); }},
      {"ate", "absolute trajectory error, SE(3) Umeyama",
       [](C c, Tables t, Notes) { t->push_back(AteTableOf(c, false)); }},
      {"rpe", "relative pose error over 1 frame",
       [](C c, Tables t, Notes) { t->push_back(RpeTableOf(c)); }},
      {"kitti_drift", "KITTI devkit drift",
       [](C c, Tables t, Notes) { t->push_back(KittiDriftTableOf(c)); }},
      {"runtime", "ms per frame per stage, fps",
       [](C c, Tables t, Notes) { t->push_back(RuntimeTable(c)); }},
      {"thesis_locations", "thesis Tables 1 and 2: true, odometry and estimated locations",
       [](C c, Tables t, Notes) { t->push_back(ThesisLocationsTable(c)); }},
      {"thesis_statistics", "thesis Table 4: features found, matched, tracked, used",
       [](C c, Tables t, Notes n) { Append(ThesisStatisticsTable(c, n), t); }},
      {"ate_unaligned", "absolute trajectory error from the common start",
       [](C c, Tables t, Notes) { t->push_back(AteTableOf(c, true)); }},
      {"thesis_features", "thesis Table 3: measured against true 3D positions",
       [](C c, Tables t, Notes n) {
         for (Table& table : ThesisFeaturesTables(c, n)) t->push_back(std::move(table));
       }},
  };
  return registry;
}

const ReportTableEntry* FindReportTable(const std::string& name) {
  for (const ReportTableEntry& e : ReportTableRegistry()) {
    if (name == e.name) return &e;
  }
  return nullptr;
}

}  // namespace stereobench::report_internal

namespace stereobench {

std::vector<ReportTableInfo> ReportTables() {
  std::vector<ReportTableInfo> out;
  for (const report_internal::ReportTableEntry& e : report_internal::ReportTableRegistry()) {
    out.push_back({e.name, e.description});
  }
  return out;
}

}  // namespace stereobench
