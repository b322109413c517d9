// Tables built from metric results carry their numbers and say what they are.
#include "stereobench/reports/metric_tables.h"

#include "stereobench/error.h"

#include <gtest/gtest.h>

#include <cmath>

namespace stereobench {
namespace {

PaperAxisErrors Axis(double avg_x, double max_x, double avg_y) {
  PaperAxisErrors p;
  p.x.average_mm = avg_x;
  p.x.max_abs_mm = max_x;
  p.x.rmse_mm = 1.5 * avg_x;
  p.x.std_mm = 0.5 * avg_x;
  p.y.average_mm = avg_y;
  p.y.max_abs_mm = std::fabs(avg_y) + 1;
  p.y.rmse_mm = std::fabs(avg_y) + 2;
  p.y.std_mm = 1;
  return p;
}

TEST(MetricTables, PaperAxisTableLayout) {
  const Table t = PaperAxisTable(
      {"Encoder", "Proposed"},
      {{Axis(669, 903, -3), Axis(205, 447, -1)}, {Axis(269, 617, -3), Axis(176, 505, -2)}});
  ASSERT_EQ(t.columns.size(), 5u);  // Error + 2 variants x (x, y)
  EXPECT_EQ(t.columns[1].group, "Encoder");
  EXPECT_EQ(t.columns[4].group, "Proposed");
  ASSERT_EQ(t.row_groups.size(), 2u);
  EXPECT_EQ(t.row_groups[1].title, "Experiment 2");
  ASSERT_EQ(t.row_groups[0].rows.size(), 4u);  // Average, Max, RMSE, Std
  EXPECT_EQ(t.row_groups[0].rows[0][1].text(), "669");
  EXPECT_EQ(t.row_groups[0].rows[1][3].text(), "447");  // Max, Proposed x
  EXPECT_EQ(t.row_groups[1].rows[2][1].text(), "404");  // RMSE = 1.5 x 269 = 403.5 -> 404
  EXPECT_EQ(t.row_groups[1].rows[0][4].text(), "-2");   // Average, Proposed y
  EXPECT_NE(t.Caption().find("Units: mm"), std::string::npos);
  EXPECT_NE(t.Caption().find("none beyond the common start"), std::string::npos);
  EXPECT_THROW(PaperAxisTable({"Encoder"}, {{Axis(1, 1, 1), Axis(2, 2, 2)}}), Error);
}

TEST(MetricTables, KittiTableSaysNoSegment) {
  KittiDriftResult none;
  none.t_err_percent = none.r_err_deg_per_100m = NAN;
  KittiDriftResult some;
  some.segments = 12;
  some.t_err_percent = 2.16;
  some.r_err_deg_per_100m = 0.5;
  const Table t = KittiDriftTable({"short", "long"}, {none, some}, {100, 200});
  const std::string md = RenderMarkdown(t);
  EXPECT_NE(md.find("| short | 0 | n/a | n/a |"), std::string::npos) << md;
  EXPECT_NE(md.find("| long | 12 | 2.160 | 0.500 |"), std::string::npos) << md;
  EXPECT_NE(md.find("lengths 100, 200 m"), std::string::npos) << md;
}

TEST(MetricTables, AteTableCaptionNamesAlignment) {
  AteResult r;
  r.alignment = Alignment::kSim3;
  r.translation_m = ComputeErrorStats({0.1, 0.3});
  r.rotation_deg = ComputeErrorStats({1.0});
  r.matched = 2;
  const Table t = AteTable({"proposed"}, {r});
  EXPECT_NE(t.Caption().find("Sim(3)"), std::string::npos);
  EXPECT_EQ(t.row_groups[0].rows[0][1].text(), "0.2236");  // sqrt((0.01 + 0.09) / 2)
  EXPECT_EQ(t.row_groups[0].rows[0][8].text(), "2");
}

}  // namespace
}  // namespace stereobench
