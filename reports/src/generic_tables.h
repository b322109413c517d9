// Private to the experiment report: the tables any experiment can ask for (standard trajectory
// metrics and runtime), and the run overview every report starts with.
#ifndef STEREOBENCH_REPORTS_SRC_GENERIC_TABLES_H_
#define STEREOBENCH_REPORTS_SRC_GENERIC_TABLES_H_

#include "report_context.h"
#include "stereobench/reports/table.h"

namespace stereobench::report_internal {

// One row per run: variant, sequence, (repeat), status, wall time, reason.
Table RunsTable(const ReportContext& c);
// "ate" (SE(3) Umeyama) and, with `unaligned`, "ate_unaligned" (from the common start).
Table AteTableOf(const ReportContext& c, bool unaligned);
// "rpe": over 1 frame.
Table RpeTableOf(const ReportContext& c);
// "kitti_drift": segment lengths suited to each sequence's path, double arithmetic.
Table KittiDriftTableOf(const ReportContext& c);
// "runtime": median and p90 per stage over the pooled frames of a variant, fps.
Table RuntimeTable(const ReportContext& c);

}  // namespace stereobench::report_internal

#endif  // STEREOBENCH_REPORTS_SRC_GENERIC_TABLES_H_
