#include "stereobench/viewer/run_data.h"

#include "stereobench/error.h"
#include "stereobench/text_table.h"

#include <cmath>
#include <filesystem>

namespace stereobench::viewer {
namespace {

constexpr PointOrigin kAllOrigins[kNumPointOrigins] = {
    PointOrigin::kStereoMatched, PointOrigin::kBlockMatched, PointOrigin::kTracked};

std::string Where(const std::string& path, const TextRow& row) {
  return path + ":" + std::to_string(row.line);
}

double FiniteField(const std::string& path, const TextRow& row, size_t column, const char* what) {
  const double value = ParseDoubleField(path, row, column, what);
  if (!std::isfinite(value)) {
    throw Error(ErrorCode::kInput, Where(path, row) + ": column " + std::to_string(column + 1) +
                                       " (" + what + "): expected a finite number, got '" +
                                       row.fields[column] + "'");
  }
  return value;
}

}  // namespace

const char* PointOriginName(PointOrigin origin) {
  switch (origin) {
    case PointOrigin::kStereoMatched:
      return "stereo_matched";
    case PointOrigin::kBlockMatched:
      return "block_matched";
    case PointOrigin::kTracked:
      return "tracked";
  }
  return "unknown";
}

const char* PointOriginLabel(PointOrigin origin) {
  switch (origin) {
    case PointOrigin::kStereoMatched:
      return "stereo-matched (descriptor)";
    case PointOrigin::kBlockMatched:
      return "block-matched";
    case PointOrigin::kTracked:
      return "tracked";
  }
  return "unknown";
}

bool ParsePointOrigin(const std::string& name, PointOrigin* origin) {
  for (PointOrigin candidate : kAllOrigins) {
    if (name == PointOriginName(candidate)) {
      *origin = candidate;
      return true;
    }
  }
  return false;
}

// Tableau-10 colours: distinguishable, print well on white, and colour-blind tolerable.
std::array<uint8_t, 3> PointOriginColor(PointOrigin origin) {
  switch (origin) {
    case PointOrigin::kStereoMatched:
      return {31, 119, 180};  // blue
    case PointOrigin::kBlockMatched:
      return {255, 127, 14};  // orange
    case PointOrigin::kTracked:
      return {44, 160, 44};  // green
  }
  return {127, 127, 127};
}

std::array<uint8_t, 3> EstimatedTrajectoryColor() { return {214, 39, 40}; }  // red
std::array<uint8_t, 3> TrueTrajectoryColor() { return {20, 20, 20}; }        // near black

std::vector<TumPose> ReadTumTrajectory(const std::string& path) {
  TextTableOptions table_options;
  table_options.separator = ' ';
  const std::vector<TextRow> rows = ReadTextTable(path, table_options);
  std::vector<TumPose> poses;
  poses.reserve(rows.size());
  for (const TextRow& row : rows) {
    ExpectColumns(path, row, 8, "t_s x y z qx qy qz qw");
    TumPose pose;
    pose.t_s = FiniteField(path, row, 0, "t_s");
    static const char* kNames[7] = {"x", "y", "z", "qx", "qy", "qz", "qw"};
    for (int i = 0; i < 3; ++i) pose.world_t_robot[i] = FiniteField(path, row, 1 + i, kNames[i]);
    for (int i = 0; i < 4; ++i) {
      pose.world_q_robot[i] = FiniteField(path, row, 4 + i, kNames[3 + i]);
    }
    if (!poses.empty() && !(pose.t_s > poses.back().t_s)) {
      throw Error(ErrorCode::kInput, Where(path, row) + ": timestamp " + row.fields[0] +
                                         " does not increase (previous " +
                                         std::to_string(poses.back().t_s) + ")");
    }
    poses.push_back(pose);
  }
  return poses;
}

std::vector<MapPoint> ReadMapPoints(const std::string& path) {
  TextTableOptions table_options;
  table_options.separator = ',';
  const std::vector<TextRow> rows = ReadTextTable(path, table_options);
  static const char* kHeader[5] = {"x_m", "y_m", "z_m", "origin", "frame"};
  const auto header_matches = [&](const TextRow& row) {
    if (row.fields.size() != 5) return false;
    for (int i = 0; i < 5; ++i) {
      if (row.fields[i] != kHeader[i]) return false;
    }
    return true;
  };
  if (rows.empty() || !header_matches(rows[0])) {
    std::string found = "an empty file";
    if (!rows.empty()) {
      found.clear();
      for (size_t i = 0; i < rows[0].fields.size(); ++i) {
        found += (i ? "," : "") + rows[0].fields[i];
      }
      found = "'" + found + "'";
    }
    throw Error(ErrorCode::kInput, path + ":" + std::to_string(rows.empty() ? 1 : rows[0].line) +
                                       ": expected the header 'x_m,y_m,z_m,origin,frame', got " +
                                       found);
  }
  std::vector<MapPoint> points;
  points.reserve(rows.size() - 1);
  for (size_t r = 1; r < rows.size(); ++r) {
    const TextRow& row = rows[r];
    ExpectColumns(path, row, 5, "x_m,y_m,z_m,origin,frame");
    MapPoint point;
    for (int i = 0; i < 3; ++i) point.world_p[i] = FiniteField(path, row, i, kHeader[i]);
    if (!ParsePointOrigin(row.fields[3], &point.origin)) {
      throw Error(ErrorCode::kInput, Where(path, row) +
                                         ": column 4 (origin): expected one of stereo_matched, " +
                                         "block_matched, tracked, got '" + row.fields[3] + "'");
    }
    point.frame = ParseIntField(path, row, 4, "frame");
    points.push_back(point);
  }
  return points;
}

RunData LoadRunData(const std::string& run_dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(run_dir)) {
    throw Error(ErrorCode::kInput,
                run_dir +
                    ": not a directory (expected a run directory written by `stereobench "
                    "run`)");
  }
  RunData run;
  run.run_dir = run_dir;
  // The robot-frame files, in the world of map_points.csv (trajectory.tum is in the dataset's
  // ground-truth frame, e.g. KITTI's camera 0); older runs have only trajectory.tum.
  const bool robot_files = fs::exists(fs::path(run_dir) / "trajectory_robot.tum");
  const std::string suffix = robot_files ? "_robot.tum" : ".tum";
  const std::string trajectory = (fs::path(run_dir) / ("trajectory" + suffix)).string();
  if (!fs::exists(trajectory)) {
    throw Error(ErrorCode::kInput, trajectory +
                                       ": missing (expected the estimated trajectory that "
                                       "`stereobench run` writes into its run directory)");
  }
  run.estimated = ReadTumTrajectory(trajectory);
  const std::string ground_truth = (fs::path(run_dir) / ("groundtruth" + suffix)).string();
  if (fs::exists(ground_truth)) {
    run.ground_truth = ReadTumTrajectory(ground_truth);
    run.has_ground_truth = true;
  }
  const std::string map_points = (fs::path(run_dir) / "map_points.csv").string();
  if (fs::exists(map_points)) {
    run.map_points = ReadMapPoints(map_points);
    run.has_map_points = true;
  }
  return run;
}

}  // namespace stereobench::viewer
