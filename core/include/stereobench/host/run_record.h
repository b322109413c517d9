// What a run records, and the one definition of its CSV files: RunSummary and FrameRecord (what
// RunPipeline returns), frames.csv's columns (the writer, metrics.json, `stereobench bench` and
// the experiment report all use FrameColumns() and the names below), feature_truth.csv's, and a
// column-wise reader of both.
//
// Adding a column to frames.csv is one entry in FrameColumns() (core/src/run_record.cc), after
// the field in FrameRecord: the writer writes it, the readers find it by name, and metrics.json
// summarises it when its kind is kCount or kTiming and `summarised` is set. A reader that needs
// the column by name takes its constant from namespace frames_csv. A text cell must hold no ','
// and no line break: the readers (ReadTextTable) split at every ',' and know no quoting.
#ifndef STEREOBENCH_HOST_RUN_RECORD_H_
#define STEREOBENCH_HOST_RUN_RECORD_H_

#include "stereobench/interfaces.h"
#include "stereobench/types.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace stereobench {

// Per-frame record; one row of frames.csv.
struct FrameRecord {
  int64_t index = 0;
  int64_t t_ns = 0;
  int detected = 0;        // detections in the left image
  int detected_right = 0;  // detections in the right image (stereo stages that need them)
  int tracked = 0;         // features carried over by the tracker
  int replaced = 0;        // new detections added to keep the target count (frame 0: all kept ones)
  std::vector<int> matched_by_stage;  // per stereo-chain plugin
  int matched = 0;                    // total with a right correspondence
  int points = 0;                     // triangulated 3D points
  bool estimate_valid = false;
  bool estimate_rejected = false;  // valid but non-finite or with a singular covariance: refused
  bool fusion_fallback = false;    // fusion gave a non-finite pose: odometry prediction used
  int estimate_used = 0;
  int estimate_inliers = 0;
  double estimate_fitness = 0.0;
  // Why the estimate is invalid (MotionEstimate::reason, or the host's refusal); empty when valid.
  std::string estimate_reason;
  bool vision_used = false;
  bool vision_rejected = false;
  // The fusion's covariance of (x, y, yaw) of world_from_robot (FusionOutput::covariance_xy_theta;
  // m^2, m rad, rad^2), zero when the fusion gives none.
  Eigen::Matrix3d covariance_xy_theta = Eigen::Matrix3d::Zero();
  // world_from_robot: position (m) and orientation as yaw, pitch, roll (rad; R = Rz Ry Rx).
  double x_m = 0, y_m = 0, z_m = 0, roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
  // Milliseconds: source (decode; on the prefetch thread when there is one), the wait for the
  // frame on the processing thread, detect (the left image's, plus the right image's or, when it
  // has its own thread, the wait for it after tracking), track, stereo, estimate, fusion, and the
  // whole frame on the processing thread (wait included).
  double decode_ms = 0, wait_ms = 0, detect_ms = 0, track_ms = 0, stereo_ms = 0, estimate_ms = 0,
         fusion_ms = 0, total_ms = 0;
};

// A triangulated feature of a frame whose source knows the true depth (SourceFrame::
// left_depth_gt): its measured position and the true position of the surface its left pixel sees,
// both in that frame's robot frame (x forward, y left, z up; origin on the ground).
struct FeatureTruth {
  int64_t frame = 0;
  int64_t id = -1;
  float u_px = 0, v_px = 0;  // left image
  Eigen::Vector3d measured = Eigen::Vector3d::Zero();
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
};

struct RunSummary {
  std::string out_dir;
  std::string sequence_name;
  int64_t frames = 0;
  double wall_s = 0.0;
  double fps = 0.0;  // frames per second of processing, decode included
  bool has_groundtruth = false;
  std::vector<TimedPose> estimate;     // world_from_robot
  std::vector<TimedPose> groundtruth;  // world_from_robot, re-based to start at the identity
  // The frame of the trajectory files (the dataset's ground truth's), and the source's ground
  // truth (SourceFrame::world_from_robot_gt, not re-based) at the first frame that has it, with
  // that frame's index in `estimate`: what EstimateInFileFrame anchors the estimate with.
  TrajectoryConvention convention;
  std::optional<Eigen::Isometry3d> groundtruth_anchor;
  size_t groundtruth_anchor_index = 0;
  // How the estimator's and tracker's motion prior was made: "wheel odometry", "constant
  // velocity (no wheel odometry)".
  std::string motion_prior;
  std::vector<FrameRecord> records;
  std::vector<std::string> stage_names;  // stereo-chain plugin names, for the matched columns
  std::string odometry_note;             // non-empty when encoders were simulated
  int64_t peak_rss_kb = 0;
  // Per frame with a ground-truth depth image: its triangulated features, measured and true.
  std::vector<FeatureTruth> feature_truth;
  // The estimator's own map at the end of the run (Estimator::MapPoints), in the robot world
  // (as `estimate`); empty when the estimator keeps none. Written as estimator_map.csv.
  std::vector<Eigen::Vector3d> estimator_map;
};

// The names of the two CSV files in a run folder.
inline constexpr char kFramesCsvFile[] = "frames.csv";
inline constexpr char kFeatureTruthCsvFile[] = "feature_truth.csv";

// The frames.csv columns a reader looks up by name (FrameColumns() holds every column).
namespace frames_csv {
inline constexpr char kFrame[] = "frame";
inline constexpr char kTNs[] = "t_ns";
inline constexpr char kDetected[] = "detected";
inline constexpr char kTracked[] = "tracked";
inline constexpr char kReplaced[] = "replaced";
inline constexpr char kMatched[] = "matched";
inline constexpr char kPoints[] = "points";
inline constexpr char kEstimateValid[] = "estimate_valid";
inline constexpr char kEstimateUsed[] = "estimate_used";
inline constexpr char kEstimateInliers[] = "estimate_inliers";
inline constexpr char kDecodeMs[] = "decode_ms";
inline constexpr char kWaitMs[] = "wait_ms";
inline constexpr char kDetectMs[] = "detect_ms";
inline constexpr char kTrackMs[] = "track_ms";
inline constexpr char kStereoMs[] = "stereo_ms";
inline constexpr char kEstimateMs[] = "estimate_ms";
inline constexpr char kFusionMs[] = "fusion_ms";
inline constexpr char kTotalMs[] = "total_ms";
inline constexpr char kDetectedRight[] = "detected_right";
}  // namespace frames_csv

// The columns of feature_truth.csv, in the file's order.
namespace feature_truth_csv {
inline constexpr char kFrame[] = "frame";
inline constexpr char kId[] = "id";
inline constexpr char kUPx[] = "u_px";
inline constexpr char kVPx[] = "v_px";
inline constexpr char kXM[] = "x_m";  // measured, robot frame
inline constexpr char kYM[] = "y_m";
inline constexpr char kZM[] = "z_m";
inline constexpr char kTrueXM[] = "true_x_m";  // the ground-truth depth's point
inline constexpr char kTrueYM[] = "true_y_m";
inline constexpr char kTrueZM[] = "true_z_m";
}  // namespace feature_truth_csv

// What a frames.csv column holds, for the readers that summarise columns by kind.
enum class FrameColumnKind {
  kKey,             // frame, t_ns
  kCount,           // a number of features (metrics.json "counts")
  kMatchedByStage,  // stands for one count column per stereo-chain plugin: matched_<i>_<plugin>
  kFlag,            // 0 or 1
  kValue,           // a measured value (estimate_fitness, the pose)
  kTiming,          // milliseconds, named "<stage>_ms" (metrics.json "timings_ms", bench)
};

struct FrameColumn {
  const char* name;  // the header; for kMatchedByStage see MatchedByStageColumn()
  FrameColumnKind kind;
  // metrics.json summarises this column (kCount and kTiming only). False for a count added after
  // metrics.json's schema was fixed (stereobench-metrics/1 keeps its keys).
  bool summarised;
  // The cell of a record, as written (no separator). Unused for kMatchedByStage.
  std::string (*cell)(const FrameRecord& record);
  // The value as a number (what `bench` takes for the timings). Unused for kMatchedByStage.
  double (*value)(const FrameRecord& record);
};

// Every column of frames.csv, in the file's order.
const std::vector<FrameColumn>& FrameColumns();
// The column named `name` (kMatchedByStage for "matched_<i>_<plugin>"), or null.
const FrameColumn* FindFrameColumn(const std::string& name);
// "matched_<stage>_<plugin>": the features plugin `stage` of a chained stereo stage matched.
std::string MatchedByStageColumn(size_t stage, const std::string& plugin);

// frames.csv of a run: the header (with one matched_<i>_<plugin> column per summary.stage_names)
// and one row per record.
std::string FormatFramesCsv(const RunSummary& summary);
// feature_truth.csv of a run: one row per summary.feature_truth entry.
std::string FormatFeatureTruthCsv(const RunSummary& summary);

// A CSV file of a run folder (frames.csv, feature_truth.csv), column by column: every cell read
// as a number, NaN where it is none ("nan", text).
struct RunCsvColumns {
  std::vector<std::string> names;           // the header
  std::vector<std::vector<double>> values;  // [column][row]

  // The column named `name`, or null.
  const std::vector<double>* Find(const std::string& name) const;
  size_t rows() const { return values.empty() ? 0 : values[0].size(); }
  // The cell; NaN when the column or row is missing.
  double At(const std::string& name, size_t row) const;
};

// Reads `path` (ReadTextTable: blank lines skipped, fields trimmed). Throws Error(kInput)
// "path: cannot open: reason", "path: empty, expected a header" or "path:line: expected N columns
// (as many as the header), got M".
RunCsvColumns ReadRunCsvColumns(const std::string& path);

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_RUN_RECORD_H_
