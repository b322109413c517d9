// Reading and formatting trajectories in the three text formats stereobench meets: TUM RGB-D,
// KITTI odometry poses and EuRoC MAV ground truth.
//
// Formats:
// - TUM:   one pose per line, `t_s x y z qx qy qz qw` separated by spaces; lines starting with '#'
//          are comments. t_s is in seconds; it is parsed exactly (decimal digits, not through a
//          double) so nanosecond timestamps round-trip.
// - KITTI: one pose per line, 12 numbers: the 3x4 matrix [R | t] row-major (world_from_camera).
//          No timestamps: pose i gets t_ns = i * 100 ms (KITTI's 10 Hz) unless times are given.
// - EuRoC: state_groundtruth_estimate0/data.csv: `#timestamp [ns], p_RS_R_x [m], p_RS_R_y [m],
//          p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], ...` (quaternion w first),
//          comma-separated, further columns ignored.
//
// Every parse error names file:line, what was expected and what was found (Error kInput).
// Writing to disk is the caller's job (WriteFileAtomic in host/atomic_file.h).
#ifndef STEREOBENCH_HOST_TRAJECTORY_IO_H_
#define STEREOBENCH_HOST_TRAJECTORY_IO_H_

#include "stereobench/types.h"

#include <cstdint>
#include <string>
#include <vector>

namespace stereobench {

enum class TrajectoryFormat {
  kAuto,   // by extension (.csv -> EuRoC) and else by column count (8 -> TUM, 12 -> KITTI)
  kTum,    // t_s x y z qx qy qz qw
  kKitti,  // 12 numbers, 3x4 row-major
  kEuroc,  // EuRoC ground-truth CSV
};

// "auto", "tum", "kitti", "euroc".
const char* ToString(TrajectoryFormat format);
// Parses a format name case-insensitively; throws Error(kConfig) listing the valid names.
TrajectoryFormat ParseTrajectoryFormat(const std::string& name);

// Detects the format of `path` (extension, then the column count of its first data row).
// Throws Error(kInput) "path:line: cannot tell the trajectory format ..." when it is neither.
TrajectoryFormat DetectTrajectoryFormat(const std::string& path);

// Reads a trajectory. Quaternions are normalized (a norm off by more than 1e-2 is an error),
// KITTI rotations are projected onto SO(3) (more than 1e-3 from orthonormal is an error).
// Timestamps must strictly increase. An empty file (no poses) is an error.
std::vector<TimedPose> ReadTrajectory(const std::string& path,
                                      TrajectoryFormat format = TrajectoryFormat::kAuto);
// The same with explicit timestamps, one per pose (KITTI `times.txt`, see ReadKittiTimes); the
// counts must agree. For TUM and EuRoC, the file's own timestamps are replaced.
std::vector<TimedPose> ReadTrajectory(const std::string& path, TrajectoryFormat format,
                                      const std::vector<int64_t>& times_ns);

// Reads a KITTI `times.txt` (one time in seconds per line, e.g. 1.000000e-01) as nanoseconds.
std::vector<int64_t> ReadKittiTimes(const std::string& path);

// The same parsers on text in memory; `name` stands for the file in messages. kAuto detects by
// column count only.
std::vector<TimedPose> ParseTrajectory(const std::string& text, const std::string& name,
                                       TrajectoryFormat format);

// TUM text: "t_s x y z qx qy qz qw\n" per pose, t_s with 9 decimals (exact nanoseconds), the
// other numbers with the shortest representation that round-trips a double.
std::string FormatTum(const std::vector<TimedPose>& trajectory);
// KITTI text: 12 numbers per pose (timestamps dropped), shortest round-trip representation.
std::string FormatKitti(const std::vector<TimedPose>& trajectory);

// Reads one numeric column, by its header name, of a CSV file whose first line is a header
// (e.g. a per-frame count of frames.csv). Throws Error(kInput) naming the file and listing the
// columns when `column` is absent, and file:line when a value is not a number.
std::vector<double> ReadCsvColumn(const std::string& path, const std::string& column);

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_TRAJECTORY_IO_H_
