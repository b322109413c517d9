// frames.csv and feature_truth.csv have one definition (host/run_record.h): the writer gives the
// columns the readers look up, byte for byte what runs wrote before the table existed, and the
// core's column reader gives back what was written.
#include "stereobench/host/run_record.h"

#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <unistd.h>

namespace stereobench {
namespace {

std::string TempPath(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("run-record-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

FrameRecord Record() {
  FrameRecord r;
  r.index = 3;
  r.t_ns = 1234567890123456789;  // more digits than a double holds: written as an integer
  r.detected = 250;
  r.detected_right = 240;
  r.tracked = 180;
  r.replaced = 70;
  r.matched_by_stage = {120, 35};
  r.matched = 155;
  r.points = 150;
  r.estimate_valid = true;
  r.estimate_used = 140;
  r.estimate_inliers = 130;
  r.estimate_fitness = 0.0123456789;
  r.vision_used = true;
  r.x_m = 1.5;
  r.y_m = -0.25;
  r.yaw_rad = 0.1234567;
  r.decode_ms = 1.23456;
  r.wait_ms = 0.5;
  r.total_ms = 20.25;
  return r;
}

RunSummary Summary() {
  RunSummary s;
  s.stage_names = {"row_descriptor", "block_matching"};
  s.records = {Record()};
  FrameRecord nan_fitness;
  nan_fitness.index = 4;
  nan_fitness.estimate_fitness = NAN;
  nan_fitness.matched_by_stage = {7};  // fewer than the stages: the rest read 0
  // An invalid estimate's reason is free text: a ',' or line break may not split the row.
  nan_fitness.estimate_reason = "3 inliers, expected 6\nafter RANSAC";
  nan_fitness.covariance_xy_theta << 1.5e-7, 2e-8, -3e-9, 2e-8, 4.25e-7, 1e-10, -3e-9, 1e-10,
      2.5e-6;
  s.records.push_back(nan_fitness);
  return s;
}

TEST(RunRecord, FramesCsvIsTheFormatRunsWroteBefore) {
  // The header and rows as FormatFramesCsv spelled them before the column table, and the fusion's
  // covariance and the estimate's reason added after it (#18): reports and scripts read these
  // names, so a change here must be deliberate.
  const std::string expected =
      "frame,t_ns,detected,tracked,replaced,matched,matched_0_row_descriptor,"
      "matched_1_block_matching,points,estimate_valid,estimate_rejected,estimate_used,"
      "estimate_inliers,estimate_fitness,vision_used,vision_rejected,fusion_fallback,x_m,y_m,z_m,"
      "roll_rad,pitch_rad,yaw_rad,decode_ms,wait_ms,detect_ms,track_ms,stereo_ms,estimate_ms,"
      "fusion_ms,total_ms,detected_right,cov_x_x_m2,cov_x_y_m2,cov_x_yaw_m_rad,cov_y_y_m2,"
      "cov_y_yaw_m_rad,cov_yaw_yaw_rad2,estimate_reason\n"
      "3,1234567890123456789,250,180,70,155,120,35,150,1,0,140,130,0.012346,1,0,0,1.500000,"
      "-0.250000,0.000000,0.000000,0.000000,0.123457,1.235,0.500,0.000,0.000,0.000,0.000,0.000,"
      "20.250,240,0,0,0,0,0,0,\n"
      "4,0,0,0,0,0,7,0,0,0,0,0,0,nan,0,0,0,0.000000,0.000000,0.000000,0.000000,0.000000,0.000000,"
      "0.000,0.000,0.000,0.000,0.000,0.000,0.000,0.000,0,1.5e-07,2e-08,-3e-09,4.25e-07,1e-10,"
      "2.5e-06,3 inliers; expected 6 after RANSAC\n";
  EXPECT_EQ(FormatFramesCsv(Summary()), expected);
}

TEST(RunRecord, WithoutStereoStagesThereAreNoPerStageColumns) {
  RunSummary s;
  s.records = {Record()};
  const std::string csv = FormatFramesCsv(s);
  EXPECT_EQ(csv.rfind("frame,t_ns,detected,tracked,replaced,matched,points,", 0), 0u) << csv;
  EXPECT_EQ(csv.find("matched_"), std::string::npos);
}

TEST(RunRecord, ReaderGivesBackEveryColumnByName) {
  const RunSummary s = Summary();
  const std::string path = TempPath("frames.csv");
  WriteFileAtomic(path, FormatFramesCsv(s));
  const RunCsvColumns c = ReadRunCsvColumns(path);
  ASSERT_EQ(c.rows(), 2u);
  ASSERT_EQ(c.names.size(), FrameColumns().size() - 1 + s.stage_names.size());
  for (const FrameColumn& column : FrameColumns()) {
    if (column.kind == FrameColumnKind::kMatchedByStage) continue;
    ASSERT_NE(c.Find(column.name), nullptr) << column.name;
    if (std::string(column.name) == "estimate_reason") continue;  // text, no number
    // Within the written precision (6 decimals, 3 for milliseconds).
    const double tolerance = column.kind == FrameColumnKind::kTiming ? 5e-4 : 5e-6;
    EXPECT_NEAR(c.At(column.name, 0), column.value(s.records[0]),
                tolerance * std::max(1.0, std::fabs(column.value(s.records[0]))))
        << column.name;
  }
  EXPECT_EQ(c.At(MatchedByStageColumn(0, "row_descriptor"), 0), 120);
  EXPECT_EQ(c.At(MatchedByStageColumn(1, "block_matching"), 1), 0);
  EXPECT_TRUE(std::isnan(c.At("estimate_fitness", 1)));  // "nan" is no number: NaN
  EXPECT_TRUE(std::isnan(c.At("no_such_column", 0)));
  EXPECT_TRUE(std::isnan(c.At(frames_csv::kMatched, 2)));  // past the rows
}

TEST(RunRecord, ColumnsAreUniqueAndTimingsEndInMs) {
  std::set<std::string> names;
  int per_stage = 0;
  for (const FrameColumn& c : FrameColumns()) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
    if (c.kind == FrameColumnKind::kMatchedByStage) {
      ++per_stage;
      continue;
    }
    EXPECT_NE(c.cell, nullptr) << c.name;
    EXPECT_NE(c.value, nullptr) << c.name;
    const std::string n = c.name;
    // metrics.json and bench name a timing by its stage: the name without "_ms".
    EXPECT_EQ(c.kind == FrameColumnKind::kTiming, n.size() > 3 && n.substr(n.size() - 3) == "_ms")
        << n;
  }
  EXPECT_EQ(per_stage, 1);
}

TEST(RunRecord, FindsColumnsByName) {
  ASSERT_NE(FindFrameColumn("tracked"), nullptr);
  EXPECT_EQ(FindFrameColumn("tracked")->kind, FrameColumnKind::kCount);
  ASSERT_NE(FindFrameColumn("matched_1_block_matching"), nullptr);
  EXPECT_EQ(FindFrameColumn("matched_1_block_matching")->kind, FrameColumnKind::kMatchedByStage);
  EXPECT_EQ(FindFrameColumn("matched")->kind, FrameColumnKind::kCount);
  EXPECT_EQ(FindFrameColumn("total_ms")->kind, FrameColumnKind::kTiming);
  EXPECT_EQ(FindFrameColumn("no_such_column"), nullptr);
  // metrics.json's counts predate detected_right.
  EXPECT_FALSE(FindFrameColumn("detected_right")->summarised);
  EXPECT_TRUE(FindFrameColumn("estimate_inliers")->summarised);
}

TEST(RunRecord, FeatureTruthCsvIsTheFormatRunsWroteBefore) {
  RunSummary s;
  FeatureTruth t;
  t.frame = 2;
  t.id = 17;
  t.u_px = 100.25f;
  t.v_px = 50.5f;
  t.measured = Eigen::Vector3d(2.0, 0.5, 0.79);
  t.truth = Eigen::Vector3d(2.01234, 0.49, 0.8);
  s.feature_truth = {t};
  EXPECT_EQ(FormatFeatureTruthCsv(s),
            "frame,id,u_px,v_px,x_m,y_m,z_m,true_x_m,true_y_m,true_z_m\n"
            "2,17,100.25,50.50,2.0000,0.5000,0.7900,2.0123,0.4900,0.8000\n");
}

TEST(RunRecord, ReaderNamesFileAndLineOfABadRow) {
  const std::string path = TempPath("bad.csv");
  WriteFileAtomic(path, "a,b\n1,2\n\n3\n");
  try {
    ReadRunCsvColumns(path);
    FAIL() << "a short row was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInput);
    EXPECT_NE(std::string(e.what()).find(path + ":4:"), std::string::npos) << e.what();
  }
  const std::string empty = TempPath("empty.csv");
  WriteFileAtomic(empty, "");
  try {
    ReadRunCsvColumns(empty);
    FAIL() << "an empty file was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("empty, expected a header"), std::string::npos);
  }
}

}  // namespace
}  // namespace stereobench
