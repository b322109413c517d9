// The report finds each table an experiment lists by its name: every name the experiment config
// accepts has a builder, and the registry has no table the config cannot name.
#include "stereobench/host/experiment_config.h"
#include "stereobench/reports/experiment_report.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace stereobench {
namespace {

TEST(ReportTables, RegistryHoldsEveryTableTheConfigNames) {
  const std::vector<std::string> config = ExperimentTableNames();
  std::vector<std::string> registry;
  for (const ReportTableInfo& t : ReportTables()) {
    registry.push_back(t.name);
    EXPECT_FALSE(t.description.empty()) << t.name;
  }
  EXPECT_EQ(registry, config);
}

}  // namespace
}  // namespace stereobench
