#include "stereobench/viewer/run_data.h"

#include "stereobench/error.h"
#include "viewer_fixture.h"

#include <gtest/gtest.h>

#include <fstream>

namespace stereobench::viewer {
namespace {

using testing::TempDir;

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Expects `fn` to throw Error(code) whose message contains every string of `parts`.
template <typename Fn>
void ExpectError(Fn fn, ErrorCode code, const std::vector<std::string>& parts) {
  try {
    fn();
    ADD_FAILURE() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    for (const std::string& part : parts) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << "'" << part << "' not in: " << e.what();
    }
  }
}

TEST(RunData, ReadsTumWithCommentsAndBlankLines) {
  TempDir dir;
  WriteText(dir / "t.tum",
            "# timestamp tx ty tz qx qy qz qw\n"
            "0.5 1 2 3 0 0 0.7071068 0.7071068\n"
            "\n"
            "  # a comment inside\n"
            "1.5\t-1.25  0 4.5 0 0 0 1\n");
  const std::vector<TumPose> poses = ReadTumTrajectory(dir / "t.tum");
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_DOUBLE_EQ(poses[0].t_s, 0.5);
  EXPECT_DOUBLE_EQ(poses[0].world_t_robot[1], 2.0);
  EXPECT_DOUBLE_EQ(poses[0].world_q_robot[2], 0.7071068);
  EXPECT_DOUBLE_EQ(poses[1].world_t_robot[0], -1.25);
  EXPECT_DOUBLE_EQ(poses[1].world_t_robot[2], 4.5);
  EXPECT_DOUBLE_EQ(poses[1].world_q_robot[3], 1.0);
}

TEST(RunData, TumErrorsNameFileAndLine) {
  TempDir dir;
  WriteText(dir / "short.tum", "# header\n0 1 2 3 0 0 0 1\n1 1 2 3 0 0 1\n");
  ExpectError([&] { ReadTumTrajectory(dir / "short.tum"); }, ErrorCode::kInput,
              {"short.tum:3", "8 columns"});
  WriteText(dir / "nan.tum", "0 1 2 nan 0 0 0 1\n");
  ExpectError([&] { ReadTumTrajectory(dir / "nan.tum"); }, ErrorCode::kInput,
              {"nan.tum:1", "column 4"});
  WriteText(dir / "order.tum", "1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n");
  ExpectError([&] { ReadTumTrajectory(dir / "order.tum"); }, ErrorCode::kInput,
              {"order.tum:2", "does not increase"});
}

TEST(RunData, ReadsMapPointsWithOrigins) {
  TempDir dir;
  WriteText(dir / "m.csv",
            "x_m,y_m,z_m,origin,frame\n"
            "1.5,-2,0.25,stereo_matched,0\n"
            "3,4,5,block_matched,7\n"
            "-1,0,2,tracked,12\n");
  const std::vector<MapPoint> points = ReadMapPoints(dir / "m.csv");
  ASSERT_EQ(points.size(), 3u);
  EXPECT_DOUBLE_EQ(points[0].world_p[0], 1.5);
  EXPECT_DOUBLE_EQ(points[0].world_p[2], 0.25);
  EXPECT_EQ(points[0].origin, PointOrigin::kStereoMatched);
  EXPECT_EQ(points[1].origin, PointOrigin::kBlockMatched);
  EXPECT_EQ(points[1].frame, 7);
  EXPECT_EQ(points[2].origin, PointOrigin::kTracked);
  EXPECT_DOUBLE_EQ(points[2].world_p[0], -1.0);
}

TEST(RunData, MapPointErrorsNameFileLineAndChoices) {
  TempDir dir;
  WriteText(dir / "header.csv", "x,y,z,origin,frame\n1,2,3,tracked,0\n");
  ExpectError([&] { ReadMapPoints(dir / "header.csv"); }, ErrorCode::kInput,
              {"header.csv:1", "x_m,y_m,z_m,origin,frame"});
  WriteText(dir / "origin.csv", "x_m,y_m,z_m,origin,frame\n1,2,3,tracked,0\n1,2,3,sift,0\n");
  ExpectError([&] { ReadMapPoints(dir / "origin.csv"); }, ErrorCode::kInput,
              {"origin.csv:3", "stereo_matched, block_matched, tracked", "'sift'"});
  WriteText(dir / "frame.csv", "x_m,y_m,z_m,origin,frame\n1,2,3,tracked,x\n");
  ExpectError([&] { ReadMapPoints(dir / "frame.csv"); }, ErrorCode::kInput, {"frame.csv:2"});
}

TEST(RunData, LoadRunDataRequiresTrajectoryOnly) {
  TempDir dir;
  ExpectError([&] { LoadRunData(dir.path()); }, ErrorCode::kInput,
              {"trajectory.tum", "stereobench run"});
  testing::WriteRun(dir.path(), {testing::Pose(0, 0, 0, 0), testing::Pose(1, 1, 0, 0)}, {}, {});
  const RunData only_estimate = LoadRunData(dir.path());
  EXPECT_EQ(only_estimate.estimated.size(), 2u);
  EXPECT_FALSE(only_estimate.has_ground_truth);
  EXPECT_FALSE(only_estimate.has_map_points);

  testing::WriteRun(dir.path(), {testing::Pose(0, 0, 0, 0)}, {testing::Pose(0, 0, 1, 0)},
                    {testing::Point(1, 2, 3, PointOrigin::kTracked)});
  const RunData full = LoadRunData(dir.path());
  EXPECT_TRUE(full.has_ground_truth);
  ASSERT_EQ(full.ground_truth.size(), 1u);
  EXPECT_DOUBLE_EQ(full.ground_truth[0].world_t_robot[1], 1.0);
  ASSERT_EQ(full.map_points.size(), 1u);
  EXPECT_EQ(full.map_points[0].origin, PointOrigin::kTracked);
}

TEST(RunData, OriginNamesRoundTripAndColoursDiffer) {
  for (int a = 0; a < kNumPointOrigins; ++a) {
    const auto origin = static_cast<PointOrigin>(a);
    PointOrigin parsed = PointOrigin::kTracked;
    ASSERT_TRUE(ParsePointOrigin(PointOriginName(origin), &parsed));
    EXPECT_EQ(parsed, origin);
    for (int b = a + 1; b < kNumPointOrigins; ++b) {
      EXPECT_NE(PointOriginColor(origin), PointOriginColor(static_cast<PointOrigin>(b)));
    }
    EXPECT_NE(PointOriginColor(origin), EstimatedTrajectoryColor());
    EXPECT_NE(PointOriginColor(origin), TrueTrajectoryColor());
  }
  PointOrigin untouched = PointOrigin::kBlockMatched;
  EXPECT_FALSE(ParsePointOrigin("Tracked", &untouched));
  EXPECT_EQ(untouched, PointOrigin::kBlockMatched);
}

}  // namespace
}  // namespace stereobench::viewer
