// Private to the experiment report: the tables laid out as the two papers print them, Kim & Kim's
// Tables 1 and 2 (kim_tables.cc) and the thesis's Tables 1-4 (thesis_tables.cc), with the papers'
// own figures beside ours where the experiment file gives them (never measured here).
#ifndef STEREOBENCH_REPORTS_SRC_PAPER_TABLES_H_
#define STEREOBENCH_REPORTS_SRC_PAPER_TABLES_H_

#include "report_context.h"
#include "stereobench/reports/table.h"

#include <optional>
#include <string>
#include <vector>

namespace stereobench::report_internal {

// "paper_axis_errors": Kim et al. Table 1 (x/y Average, Max, RMSE, Std in mm).
Table PaperAxisErrorsTable(const ReportContext& c);
// "feature_counts": Kim et al. Table 2 (stereo-matched features). Null, with a note, when no
// variant has a stereo stage.
std::optional<Table> FeatureCountsTable(const ReportContext& c, std::vector<std::string>* notes);
// "thesis_locations": thesis Tables 1 and 2 (true and estimated locations).
Table ThesisLocationsTable(const ReportContext& c);
// "thesis_statistics": thesis Table 4 (found, matched, tracked, used). Null, with a note, when
// no variant has a detector.
std::optional<Table> ThesisStatisticsTable(const ReportContext& c, std::vector<std::string>* notes);
// "thesis_features": thesis Table 3 (measured against true 3D positions; notes for runs without
// feature_truth.csv), then the thesis's own table when the experiment gives it.
std::vector<Table> ThesisFeaturesTables(const ReportContext& c, std::vector<std::string>* notes);

}  // namespace stereobench::report_internal

#endif  // STEREOBENCH_REPORTS_SRC_PAPER_TABLES_H_
