// `stereobench dataset import|export`: any sequence a source plugin reads into the native format
// (native_format.h), and a native sequence into the KITTI odometry layout, the EuRoC ASL layout
// or a ROS 1 bag. Both write into a temporary folder beside the output and rename it into place
// at the end, so that an interrupted conversion leaves no folder that looks complete.
#ifndef STEREOBENCH_DATASETS_DATASET_CONVERT_H_
#define STEREOBENCH_DATASETS_DATASET_CONVERT_H_

#include "stereobench/interfaces.h"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace stereobench {
namespace datasets {

// Writes `dir` through `write`, which gets a temporary folder beside it (DIR/../.NAME.partial-PID)
// to fill; on success the folder is renamed to `dir`. `dir` must not exist, or be an empty folder;
// with `force` a non-empty one is replaced (moved aside, then removed once the new one is in
// place). Throws Error(kConfig) for an existing non-empty `dir` without force or one that is not
// a folder, Error(kIo) when the folder cannot be written or renamed; on any exception the
// temporary folder is removed.
void WriteFolderAtomically(const std::string& dir, bool force,
                           const std::function<void(const std::string& tmp)>& write);

struct ImportOptions {
  std::string spec;         // the dataset spec, for metadata.yaml
  int64_t max_frames = -1;  // -1: every frame
};

struct ImportStats {
  int64_t frames = 0;
  int64_t odometry_samples = 0;
  int64_t pose_odometry_samples = 0;  // odometry poses (odometry_pose.csv)
  int64_t groundtruth_poses = 0;
  std::vector<std::string> notes;  // what the native format could not keep
};

// Reads every frame of an opened `source` (Open already called) into a native sequence in `dir`
// (a new folder; NativeWriter): the rectified images as PNG, calib.yaml, robot.yaml and
// odometry.csv when the source has wheel ticks, odometry_pose.csv when it has odometry poses
// (SourceFrame::pose_odometry, every value exact), groundtruth.csv (every double in full precision)
// at the frame times where the source gives ground truth, and metadata.yaml with the spec, the
// source's name and metadata (as `parameters`), odometry_simulated / odometry_note, and the
// trajectory convention (TrajectoryConventionToMetadata), so that `stereobench run` on `dir`
// writes its trajectory files as on the original spec. The per-pixel depth truth of a synthetic
// world is not kept (noted). Throws what the source throws, and NativeWriter's errors.
ImportStats ImportToNative(Source* source, const std::string& dir, const ImportOptions& options);

enum class ExportFormat { kKitti, kEuroc, kRosbag };

// "kitti" | "euroc" | "rosbag" to the format; throws Error(kConfig) naming the choices.
ExportFormat ParseExportFormat(const std::string& text);

struct ExportStats {
  int64_t frames = 0;
  std::vector<std::string> notes;  // what the format cannot hold, and was dropped
  std::string spec;                // the dataset spec that reads the export back from final_dir
};

// Writes the native sequence `native_dir` into the new folder `dir` (which becomes `final_dir`,
// named in ExportStats::spec; WriteFolderAtomically) as
//   kitti:  sequences/00/{image_0,image_1}/NNNNNN.png, calib.txt (P0..P3: P2, P3 repeat the
//           rectified pair), times.txt, poses/00.txt (camera 0 in the first camera 0's frame, when
//           every frame has ground truth);
//   euroc:  mav0/cam{0,1}/{data/<t_ns>.png, data.csv, sensor.yaml} (rectified intrinsics, zero
//           distortion, T_BS = the native robot frame from the camera) and
//           mav0/state_groundtruth_estimate0/data.csv (the robot's pose: position, quaternion);
//   rosbag: sequence.bag (ROS 1, Ros1BagWriter): /stereo/{left,right}/image_raw (mono8) and
//           camera_info (rectified P), /wheel_ticks (std_msgs/Int64MultiArray [left, right]),
//           /odom (nav_msgs/Odometry odom -> base_link: pose, covariance, twist and its
//           covariance; zeros, ROS's "unknown", where the native sample has none) for
//           odometry poses, /groundtruth (geometry_msgs/PoseStamped), /tf_static
//           (base_link -> cam0), and
//           robot.yaml beside it (the wheel model the rosbag source reads).
// Wheel odometry in KITTI and EuRoC, and a trajectory convention other than the format's own, are
// dropped with a note. Throws Error(kInput) on what the native reader refuses, Error(kIo) on a
// write failure.
ExportStats ExportNative(const std::string& native_dir, ExportFormat format, const std::string& dir,
                         const std::string& final_dir);

}  // namespace datasets
}  // namespace stereobench

#endif  // STEREOBENCH_DATASETS_DATASET_CONVERT_H_
