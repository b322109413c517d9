// PLY/PCD export, read back with PCL.
#include "stereobench/viewer/export.h"

#include "stereobench/error.h"
#include "viewer_fixture.h"

#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <filesystem>
#include <map>

namespace stereobench::viewer {
namespace {

using testing::Point;
using testing::TempDir;

RunData SevenPoints() {
  RunData run;
  run.run_dir = "seven";
  run.estimated = {testing::Pose(0, 0, 0, 0)};
  run.map_points = {Point(1.5, 2, 3, PointOrigin::kStereoMatched, 0),
                    Point(-1, 0.25, 2, PointOrigin::kStereoMatched, 0),
                    Point(4, 4, 4, PointOrigin::kStereoMatched, 1),
                    Point(0, -7.5, 1, PointOrigin::kBlockMatched, 1),
                    Point(2, 2, 0, PointOrigin::kBlockMatched, 2),
                    Point(9, 1, -1, PointOrigin::kTracked, 2),
                    Point(0.125, 0, 0.5, PointOrigin::kTracked, 3)};
  run.has_map_points = true;
  return run;
}

void ExpectSameCloud(const RunData& run, const pcl::PointCloud<pcl::PointXYZRGB>& cloud) {
  ASSERT_EQ(cloud.size(), run.map_points.size());
  std::map<PointOrigin, int> per_origin;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const MapPoint& expected = run.map_points[i];
    EXPECT_FLOAT_EQ(cloud[i].x, static_cast<float>(expected.world_p[0])) << i;
    EXPECT_FLOAT_EQ(cloud[i].y, static_cast<float>(expected.world_p[1])) << i;
    EXPECT_FLOAT_EQ(cloud[i].z, static_cast<float>(expected.world_p[2])) << i;
    const auto rgb = PointOriginColor(expected.origin);
    EXPECT_EQ(cloud[i].r, rgb[0]) << i;
    EXPECT_EQ(cloud[i].g, rgb[1]) << i;
    EXPECT_EQ(cloud[i].b, rgb[2]) << i;
    // Count by colour, as a viewer of the file would.
    for (int o = 0; o < kNumPointOrigins; ++o) {
      const auto c = PointOriginColor(static_cast<PointOrigin>(o));
      if (cloud[i].r == c[0] && cloud[i].g == c[1] && cloud[i].b == c[2]) {
        ++per_origin[static_cast<PointOrigin>(o)];
      }
    }
  }
  EXPECT_EQ(per_origin[PointOrigin::kStereoMatched], 3);
  EXPECT_EQ(per_origin[PointOrigin::kBlockMatched], 2);
  EXPECT_EQ(per_origin[PointOrigin::kTracked], 2);
}

TEST(Export, PlyAndPcdReadBackWithSamePointsAndColours) {
  TempDir dir;
  const RunData run = SevenPoints();
  const ExportResult result = ExportMapCloud(run, dir / "out");
  EXPECT_EQ(result.num_points, 7u);
  EXPECT_EQ(result.ply_path, dir / "out/map.ply");
  EXPECT_EQ(result.pcd_path, dir / "out/map.pcd");

  pcl::PointCloud<pcl::PointXYZRGB> ply;
  ASSERT_EQ(pcl::io::loadPLYFile(result.ply_path, ply), 0);
  ExpectSameCloud(run, ply);
  pcl::PointCloud<pcl::PointXYZRGB> pcd;
  ASSERT_EQ(pcl::io::loadPCDFile(result.pcd_path, pcd), 0);
  ExpectSameCloud(run, pcd);
  // Nothing but the two files: the temporaries were renamed.
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir / "out")) {
    ++files;
  }
  EXPECT_EQ(files, 2);
}

TEST(Export, RunWithoutMapIsAnInputError) {
  TempDir dir;
  RunData run = SevenPoints();
  run.has_map_points = false;
  run.map_points.clear();
  try {
    ExportMapCloud(run, dir.path());
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInput);
    EXPECT_NE(std::string(e.what()).find("map_points.csv"), std::string::npos) << e.what();
  }
  run.has_map_points = true;  // a header-only file
  EXPECT_THROW(ExportMapCloud(run, dir.path()), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "map.ply"));
}

}  // namespace
}  // namespace stereobench::viewer
