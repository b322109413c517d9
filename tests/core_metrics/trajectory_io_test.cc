// TUM / KITTI / EuRoC parsing and formatting, on small in-memory fixtures and on the shared KITTI
// and EuRoC extracts.
#include "stereobench/host/trajectory_io.h"

#include "stereobench/error.h"
#include "tests/common/data_dir.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

namespace stereobench {
namespace {

using test::DataDir;

// Runs `f`, expecting an Error(kInput) whose message contains `needle`.
template <typename F>
void ExpectInputError(F f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "expected an error containing '" << needle << "'";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInput) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

bool Exists(const std::string& path) { return std::ifstream(path).good(); }

#define SKIP_WITHOUT(path)                                                     \
  do {                                                                         \
    if (!Exists(path)) {                                                       \
      const char* req = std::getenv("STEREOBENCH_REQUIRE_DATA");               \
      if (req && std::string(req) == "1") FAIL() << "missing data: " << path;  \
      GTEST_SKIP() << "data not found: " << path << " (set STEREOBENCH_DATA)"; \
    }                                                                          \
  } while (0)

TEST(TrajectoryIo, TumWithCommentsAndExactNanoseconds) {
  const std::string text =
      "# timestamp tx ty tz qx qy qz qw\n"
      "1305031102.175304123 1 2 3 0 0 0 1\n"
      "\n"
      "1305031102.2 1.5 2 3 0 0 0.7071067811865476 0.7071067811865476\n";
  const auto t = ParseTrajectory(text, "a.tum", TrajectoryFormat::kAuto);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].t_ns, 1305031102175304123);
  EXPECT_EQ(t[1].t_ns, 1305031102200000000);
  EXPECT_DOUBLE_EQ(t[1].pose.translation().x(), 1.5);
  // qz = qw = sqrt(1/2): 90 degrees about z, so robot x maps to world y.
  EXPECT_TRUE((t[1].pose.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
}

TEST(TrajectoryIo, TumBadInputNamesFileAndLine) {
  ExpectInputError(
      [] {
        ParseTrajectory("0 1 2 3 0 0 0 1\n1 1 2 x 0 0 0 1\n", "b.tum", TrajectoryFormat::kTum);
      },
      "b.tum:2: column 4 (z): expected a number, got 'x'");
  ExpectInputError([] { ParseTrajectory("# c\n0 1 2 3 0 0 1\n", "c.tum", TrajectoryFormat::kTum); },
                   "c.tum:2: expected 8 columns");
  ExpectInputError([] { ParseTrajectory("0 0 0 0 0 0 0 2\n", "d.tum", TrajectoryFormat::kTum); },
                   "d.tum:1: quaternion norm is 2");
  ExpectInputError(
      [] {
        ParseTrajectory("1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n", "e.tum", TrajectoryFormat::kTum);
      },
      "e.tum:2: timestamps must strictly increase");
  ExpectInputError([] { ParseTrajectory("# only a comment\n", "f.tum", TrajectoryFormat::kTum); },
                   "f.tum: no poses");
  ExpectInputError([] { ParseTrajectory("1 2 3\n", "g.txt", TrajectoryFormat::kAuto); },
                   "g.txt:1: cannot tell the trajectory format");
}

TEST(TrajectoryIo, KittiTimesAndBadRows) {
  const std::string text =
      "1 0 0 0 0 1 0 0 0 0 1 0\n"
      "0 -1 0 5 1 0 0 6 0 0 1 7\n";
  const auto t = ParseTrajectory(text, "p.txt", TrajectoryFormat::kAuto);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].t_ns, 0);
  EXPECT_EQ(t[1].t_ns, 100'000'000);  // 10 Hz by default
  EXPECT_EQ(t[1].pose.translation(), Eigen::Vector3d(5, 6, 7));
  EXPECT_DOUBLE_EQ(t[1].pose.linear()(0, 1), -1.0);
  ExpectInputError(
      [] { ParseTrajectory("1 0 0 0 0 1 0 0 0 0 1\n", "q.txt", TrajectoryFormat::kKitti); },
      "q.txt:1: expected 12 columns");
  ExpectInputError(
      [] { ParseTrajectory("2 0 0 0 0 1 0 0 0 0 1 0\n", "r.txt", TrajectoryFormat::kKitti); },
      "r.txt:1: the 3x3 part is not a rotation");
}

TEST(TrajectoryIo, EurocQuaternionWFirst) {
  const std::string text =
      "#timestamp [ns], p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
      "q_RS_z [], v_x\n"
      "1403715274302142976,0.5,1.5,2.5,0.7071067811865476,0.7071067811865476,0,0,9\n"
      "1403715274307142912,0.6,1.5,2.5,1,0,0,0,9\n";
  const auto t = ParseTrajectory(text, "gt.csv", TrajectoryFormat::kAuto);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].t_ns, 1403715274302142976);
  // w = x = sqrt(1/2): 90 degrees about x, so y maps to z.
  EXPECT_TRUE((t[0].pose.linear() * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ()));
  ExpectInputError(
      [] { ParseTrajectory("#h\n1,0,0,0,1,0,0\n", "short.csv", TrajectoryFormat::kEuroc); },
      "short.csv:2: expected at least 8 columns");
  ExpectInputError(
      [] { ParseTrajectory("1.5,0,0,0,1,0,0,0\n", "t.csv", TrajectoryFormat::kEuroc); },
      "t.csv:1: column 1 (timestamp [ns]): expected an integer");
}

TEST(TrajectoryIo, FormatRoundTrips) {
  std::vector<TimedPose> poses(3);
  for (int i = 0; i < 3; ++i) {
    poses[i].t_ns = 1305031102175304123 + i * int64_t{33333333};
    poses[i].pose.linear() =
        Eigen::AngleAxisd(0.3 + i, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
    poses[i].pose.translation() << 0.1 * i, -1234.56789 + i, 1e-7 * i;
  }
  const std::string tum = FormatTum(poses);
  EXPECT_NE(tum.find("1305031102.175304123 0 -1234.56789 0 "), std::string::npos) << tum;
  const auto back = ParseTrajectory(tum, "rt.tum", TrajectoryFormat::kTum);
  ASSERT_EQ(back.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(back[i].t_ns, poses[i].t_ns);
    EXPECT_EQ(back[i].pose.translation(), poses[i].pose.translation());
    EXPECT_TRUE(back[i].pose.linear().isApprox(poses[i].pose.linear(), 1e-14));
  }
  const auto kitti = ParseTrajectory(FormatKitti(poses), "rt.txt", TrajectoryFormat::kKitti);
  ASSERT_EQ(kitti.size(), 3u);
  EXPECT_EQ(kitti[2].pose.translation(), poses[2].pose.translation());
  EXPECT_TRUE(kitti[2].pose.linear().isApprox(poses[2].pose.linear(), 1e-14));
}

TEST(TrajectoryIo, FormatNames) {
  EXPECT_EQ(ParseTrajectoryFormat("KITTI"), TrajectoryFormat::kKitti);
  EXPECT_THROW(ParseTrajectoryFormat("bag"), Error);
}

TEST(TrajectoryIoData, KittiSequence06Poses) {
  const std::string poses = DataDir() + "/kitti-odometry/poses/06.txt";
  const std::string times = DataDir() + "/kitti-odometry/sequences/06/times.txt";
  SKIP_WITHOUT(poses);
  EXPECT_EQ(DetectTrajectoryFormat(poses), TrajectoryFormat::kKitti);
  const auto t = ReadTrajectory(poses);
  // The extract has frames 0-50; the official first pose is the identity.
  ASSERT_EQ(t.size(), 51u);
  EXPECT_TRUE(t[0].pose.isApprox(Eigen::Isometry3d::Identity(), 1e-9));
  EXPECT_EQ(t[50].t_ns, 5'000'000'000);
  SKIP_WITHOUT(times);
  const std::vector<int64_t> times_ns = ReadKittiTimes(times);
  ASSERT_EQ(times_ns.size(), 51u);
  EXPECT_EQ(times_ns[1], 100'000'000);  // "1.000000e-01"
  const auto timed = ReadTrajectory(poses, TrajectoryFormat::kAuto, times_ns);
  EXPECT_EQ(timed[50].t_ns, times_ns[50]);
  ExpectInputError(
      [&] {
        ReadTrajectory(poses, TrajectoryFormat::kKitti, {0, 1});
      },
      "51 poses but 2 timestamps");
}

TEST(TrajectoryIoData, EurocGroundTruth) {
  const std::string gt = DataDir() + "/euroc/V1_01_easy/mav0/state_groundtruth_estimate0/data.csv";
  SKIP_WITHOUT(gt);
  const auto t = ReadTrajectory(gt);
  // The extract keeps the first 999 rows (200 Hz, about 5 s).
  ASSERT_EQ(t.size(), 999u);
  EXPECT_EQ(t[0].t_ns, 1403715274302142976);
  EXPECT_NEAR(t[0].pose.translation().x(), 0.878612, 1e-12);
  // q_RS = (w 0.060514, x -0.828459, ...): w comes first in the file.
  const Eigen::Quaterniond q(t[0].pose.linear());
  EXPECT_NEAR(std::abs(q.w()), 0.060514, 1e-4);
  EXPECT_NEAR(t[998].t_ns - t[0].t_ns, 998 * 5e6, 1e6);
}

// Found by tests/fuzz/trajectory_fuzz: whole seconds beyond int64 nanoseconds (and long digit
// runs) overflowed int64 in the exact decimal path (undefined behaviour, a garbage timestamp)
// instead of being reported.
TEST(TrajectoryIo, TumSecondsBeyondInt64NanosecondsAreAnError) {
  ExpectInputError(
      [] { ParseTrajectory("13005031102.2 0 0 0 0 0 0 1\n", "h.tum", TrajectoryFormat::kTum); },
      "h.tum:1: column 1 (t_s): time 13005031102.2 s is out of range");
  ExpectInputError(
      [] {
        ParseTrajectory("930503110224224121101.5 0 0 0 0 0 0 1\n", "i.tum", TrajectoryFormat::kTum);
      },
      "i.tum:1: column 1 (t_s): time 930503110224224121101.5 s is out of range");
  // The largest whole second that fits stays exact to the nanosecond.
  const auto t =
      ParseTrajectory("9223372035.999999999 0 0 0 0 0 0 1\n", "j.tum", TrajectoryFormat::kTum);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].t_ns, 9223372035999999999);
}

}  // namespace
}  // namespace stereobench
