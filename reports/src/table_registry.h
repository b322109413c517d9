// Private to the experiment report: the tables a report can hold, found by the name experiment
// files give them (`tables:`, ExperimentTableNames()). Adding a table: its name in the core's
// experiment config, a builder, and one entry in table_registry.cc.
#ifndef STEREOBENCH_REPORTS_SRC_TABLE_REGISTRY_H_
#define STEREOBENCH_REPORTS_SRC_TABLE_REGISTRY_H_

#include "report_context.h"
#include "stereobench/reports/table.h"

#include <string>
#include <vector>

namespace stereobench::report_internal {

struct ReportTableEntry {
  const char* name;         // as in experiment files: "paper_axis_errors"
  const char* description;  // one line, for listings
  // Appends the table(s) to `tables` (none, with a reason in `notes`, when the experiment's
  // variants cannot fill it).
  void (*build)(const ReportContext& c, std::vector<Table>* tables,
                std::vector<std::string>* notes);
};

// Every table, in ExperimentTableNames()' order.
const std::vector<ReportTableEntry>& ReportTableRegistry();
// The entry named `name`, or null.
const ReportTableEntry* FindReportTable(const std::string& name);

}  // namespace stereobench::report_internal

#endif  // STEREOBENCH_REPORTS_SRC_TABLE_REGISTRY_H_
