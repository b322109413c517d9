// What the viewer reads from a run directory written by `stereobench run`: the estimated and the
// true trajectory (TUM files) and the 3D feature map (map_points.csv), all in the world frame
// (world = robot frame at the first frame: x forward, y left, z up).
#ifndef STEREOBENCH_VIEWER_RUN_DATA_H_
#define STEREOBENCH_VIEWER_RUN_DATA_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace stereobench::viewer {

// How a map point was obtained by the front end; selects its colour in renders and exports.
enum class PointOrigin : int {
  kStereoMatched = 0,  // matched left/right by descriptors ("stereo_matched")
  kBlockMatched = 1,   // matched left/right by block matching along the epipolar line
  kTracked = 2,        // carried over from a previous frame by the tracker
};
inline constexpr int kNumPointOrigins = 3;

// The name used in map_points.csv ("stereo_matched", "block_matched", "tracked").
const char* PointOriginName(PointOrigin origin);
// A human-readable label for legends ("stereo-matched (descriptor)", ...).
const char* PointOriginLabel(PointOrigin origin);
// Parses a CSV name; returns false (leaving `origin` as is) when `name` is none of them.
bool ParsePointOrigin(const std::string& name, PointOrigin* origin);
// The 8-bit RGB colour of an origin, the same in renders and PLY/PCD exports.
std::array<uint8_t, 3> PointOriginColor(PointOrigin origin);
// Colours of the trajectory polylines in renders.
std::array<uint8_t, 3> EstimatedTrajectoryColor();
std::array<uint8_t, 3> TrueTrajectoryColor();

// One pose of a TUM file; the orientation is kept for completeness (renders use positions).
struct TumPose {
  double t_s = 0.0;                                 // timestamp (s)
  std::array<double, 3> world_t_robot{};            // position of the robot in the world (m)
  std::array<double, 4> world_q_robot{0, 0, 0, 1};  // orientation, (qx, qy, qz, qw)
};

struct MapPoint {
  std::array<double, 3> world_p{};  // position in the world frame (m)
  PointOrigin origin = PointOrigin::kStereoMatched;
  int64_t frame = 0;  // index of the frame that produced the point
};

struct RunData {
  std::string run_dir;
  std::vector<TumPose> estimated;     // trajectory.tum (required)
  std::vector<TumPose> ground_truth;  // groundtruth.tum (empty when the file is absent)
  bool has_ground_truth = false;
  std::vector<MapPoint> map_points;  // map_points.csv (empty when the file is absent)
  bool has_map_points = false;
};

// Reads a TUM trajectory: lines of `t_s x y z qx qy qz qw`, whitespace separated, '#' comments
// and blank lines skipped. Throws Error(kInput) "file:line: ..." on a malformed line, on a
// non-finite value or on a timestamp that does not increase.
std::vector<TumPose> ReadTumTrajectory(const std::string& path);

// Reads map_points.csv: header `x_m,y_m,z_m,origin,frame`, then one point per row. Throws
// Error(kInput) "file:line: ..." on a wrong header, a malformed row or an unknown origin (the
// message lists the valid names).
std::vector<MapPoint> ReadMapPoints(const std::string& path);

// Reads RUN_DIR/trajectory.tum (required; Error(kInput) naming the file and `stereobench run`
// when it is missing), RUN_DIR/groundtruth.tum and RUN_DIR/map_points.csv (optional).
RunData LoadRunData(const std::string& run_dir);

}  // namespace stereobench::viewer

#endif  // STEREOBENCH_VIEWER_RUN_DATA_H_
