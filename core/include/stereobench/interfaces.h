// The C++ interfaces of the six plugin kinds. A plugin class derives from exactly one of them and
// is registered with STEREOBENCH_REGISTER_PLUGIN (plugin.h).
//
// Each interface carries kKind and kInterfaceVersion; bump kInterfaceVersion whenever the
// interface or a type it uses changes, so that stale plugins are refused at load time.
//
// Methods may throw stereobench::Error (or any std::exception) to report a failure: the host
// catches it at the call, names the plugin and the frame, and stops the run cleanly.
//
// What the host does around the calls (core/src/runner.cc), which a plugin may rely on:
//
// Threads.
//   - Source::Next runs on the host's prefetch thread (up to RunOptions::prefetch_frames ahead;
//     on the main thread with prefetching off),
//     Source::Open, Info and Skipped on the main thread; never two calls at once on one source.
//   - When a stereo matcher of the pipeline declares SB_FLAG_NEEDS_RIGHT_FEATURES, the host
//     creates a second instance of the detector, with the same parameters, and calls its Detect
//     on the right image on a thread of its own while the first instance detects in the left
//     image: two instances of one detector class run Detect concurrently, so they must share no
//     mutable state (statics, caches) unguarded. One instance is never called concurrently.
//   - Every other method (Detect of the first instance, Track, Match, Estimate, Update) runs on
//     the processing thread, one call at a time, frames in order.
//
// The frame, in order: motion prior (the odometry increment, or the previous frame's motion
// without odometry) -> Detector::Detect (left; right on its thread) -> Tracker::Track (not on the
// first frame) -> disparity prediction -> replenishment -> each StereoMatcher::Match of the chain
// -> host triangulation -> Estimator::Estimate -> Fusion::Update.
//
// Feature fields the host owns (a plugin reads them; what it writes there is overwritten):
//   - After Track, on every tracked feature the host resets has_right = false, has_point = false,
//     matched_by = -1 and sets predicted_disparity_px (from the previous 3D point of the same id
//     moved by the motion prior; 0 when unknown): the stereo chain matches every feature again.
//   - Replenishment takes detections, in Detect's order, that lie at least
//     Detector::MinDistancePx() from every kept feature (no spacing without a tracker) until
//     Detector::TargetCount() features are kept, and sets on each a new id, tracked = false,
//     track_length = 0, has_right = false, has_point = false, matched_by = -1, origin kDetected
//     and its descriptor_row in the frame's descriptors. A detector's own ids are ignored.
//   - After each stereo plugin of the chain the host sets matched_by (the plugin's index) on the
//     features that gained a right correspondence.
//   - Triangulation: after the whole stereo chain, before Estimate, the host sets cam_point and
//     has_point = true on every feature with has_right, disparity_px > 0 and has_point still
//     false, from the rectified pinhole model (z = fx * baseline_m / disparity_px). A matcher that
//     triangulates itself sets has_point and cam_point, and the host keeps them.
//
// Outputs the host writes from a plugin's results: MotionEstimate::reason goes into frames.csv
// (estimate_reason), FusionOutput::covariance_xy_theta into frames.csv (cov_* columns) beside the
// pose.
#ifndef STEREOBENCH_INTERFACES_H_
#define STEREOBENCH_INTERFACES_H_

#include "stereobench/plugin_abi.h"
#include "stereobench/types.h"

#include <optional>
#include <string>
#include <vector>

namespace stereobench {

// One problem a plugin finds in its parameters (see the static Validate of plugin.h).
struct ParamProblem {
  std::string param;    // the parameter's name; empty when the problem is not one parameter's
  std::string message;  // "expected an odd integer, got 10"
};

class Plugin {
 public:
  virtual ~Plugin();
  // What this instance needs beyond the flags its library declares (StereobenchPluginFlags,
  // SB_FLAG_NEEDS_*), for needs that depend on its parameters (dead_reckoning with source:
  // encoders needs wheel odometry). The host checks the union before the first frame.
  virtual uint32_t Needs() const { return SB_FLAG_NONE; }
};

// ---------------------------------------------------------------------------------------------
// Source: frames, odometry, ground truth and calibration of one sequence.

// The frame a sequence's ground truth is given in, so that a run writes its trajectory files in
// it (evo and the KITTI devkit then give on them what `stereobench eval` gives). The host
// estimates world_from_robot with the world at the first frame's robot; a trajectory file holds
//   file_world_from_body(t) = A * world_from_robot(t) * robot_from_body
// where A makes the estimate coincide with the ground truth at the first frame that has it (with
// groundtruth_world), or makes the first pose the identity (without).
struct TrajectoryConvention {
  // Short name for the manifest: "robot", "kitti_camera0", "euroc_body".
  std::string frame = "robot";
  // One line for the manifest and reports.
  std::string description = "robot frame (x forward, y left, z up), relative to the first frame";
  // The body whose poses the files give, in the robot frame (KITTI: the left camera; EuRoC: the
  // IMU).
  Eigen::Isometry3d robot_from_body = Eigen::Isometry3d::Identity();
  // True: the files continue the ground truth's own world (KITTI: the first camera 0 of
  // poses/NN.txt; EuRoC: the motion-capture world), so an unaligned comparison with the official
  // file is meaningful. False: the first pose is the identity.
  bool groundtruth_world = false;
  // The ground truth's world from the world of SourceFrame::world_from_robot_gt (with
  // groundtruth_world).
  Eigen::Isometry3d file_world_from_source_world = Eigen::Isometry3d::Identity();
};

struct SequenceInfo {
  std::string name;  // e.g. "kitti-06", "straight-seed1"
  StereoCalibration calibration;
  std::optional<RobotModel> robot;  // present when the sequence has wheel ticks
  // True when the sequence delivers PoseOdometrySample (SourceFrame::pose_odometry) instead of
  // ticks. A sequence has odometry (SB_FLAG_NEEDS_ODOMETRY is met) with either.
  bool has_pose_odometry = false;
  bool has_groundtruth = false;
  // True when the encoder ticks were derived from ground truth rather than measured; the note
  // says how (noise model), and every report built on the sequence repeats it.
  bool odometry_simulated = false;
  std::string odometry_note;
  int64_t num_frames = -1;  // -1 when unknown (live)
  // Identity of the data for the manifest: paths, hashes, seeds, generator parameters.
  std::map<std::string, std::string> metadata;
  // The frame of the ground truth, and so of the run's trajectory files.
  TrajectoryConvention trajectory;
};

struct SourceFrame {
  StereoFrame frame;
  // Encoder samples with t_ns in (previous frame's t_ns, this frame's t_ns]; the first frame
  // gets every sample up to its time.
  std::vector<WheelOdometrySample> odometry;
  // Odometry poses (a sequence without ticks: SequenceInfo::has_pose_odometry) with t_ns in the
  // same interval; empty for every other source.
  std::vector<PoseOdometrySample> pose_odometry;
  // Ground-truth pose of the robot at frame time, when known.
  std::optional<Eigen::Isometry3d> world_from_robot_gt;
  // Ground-truth depth of the left (rectified) image, when known (a synthetic world): CV_32FC1,
  // the z-depth in the camera frame in m per pixel, 0 where nothing was hit; empty otherwise. The
  // host then writes each triangulated feature's true 3D position beside the measured one
  // (feature_truth.csv).
  cv::Mat left_depth_gt;
};

class Source : public Plugin {
 public:
  static constexpr uint32_t kKind = SB_KIND_SOURCE;
  // 3: SourceFrame::left_depth_gt. 4: SourceFrame::pose_odometry and
  // SequenceInfo::has_pose_odometry (odometry as robots publish it).
  static constexpr uint32_t kInterfaceVersion = 4;

  // Opens the sequence at `location` (the part of a dataset spec after "name:"; for
  // "kitti:/data/sequences/06" it is "/data/sequences/06"). Throws stereobench::Error with the
  // file and line of the first problem.
  virtual void Open(const std::string& location) = 0;
  virtual const SequenceInfo& Info() const = 0;
  // Fills `out` with the next frame; returns false at the end of the sequence.
  virtual bool Next(SourceFrame* out) = 0;
  // Frames dropped by `on_error: skip` so far, with their reasons.
  virtual std::vector<std::string> Skipped() const { return {}; }
};

// ---------------------------------------------------------------------------------------------
// Detector: keypoints (and optionally descriptors) in one image.

class Detector : public Plugin {
 public:
  static constexpr uint32_t kKind = SB_KIND_DETECTOR;
  static constexpr uint32_t kInterfaceVersion = 3;  // 3: MinDistancePx

  // The number of features the pipeline keeps per frame (tracked + replaced).
  virtual int TargetCount() const = 0;
  // Minimum distance in px between a replacement detection and every feature kept in the frame
  // (see "Feature fields the host owns" above); 0: no spacing. A detector that spaces its own
  // detections returns its spacing, so that replacements are spaced like detections.
  virtual double MinDistancePx() const { return 8.0; }
  // Detects at most `max_features` features in `image` (CV_8UC1) where `mask` is non-zero (an
  // empty mask means everywhere), strongest first, and appends them to `out` with id -1, origin
  // kDetected and, when the plugin declares SB_FLAG_PROVIDES_DESCRIPTORS, a descriptor row.
  virtual void Detect(const cv::Mat& image, const cv::Mat& mask, int max_features,
                      FeatureSet* out) = 0;
};

// ---------------------------------------------------------------------------------------------
// Stereo matcher: right-image correspondences for left features.

struct StereoInput {
  const StereoFrame* frame = nullptr;
  // Features detected in the right image; non-null when the plugin declares
  // SB_FLAG_NEEDS_RIGHT_FEATURES.
  const FeatureSet* right_features = nullptr;
  // Camera motion since the previous frame predicted from the odometry (ticks or poses), when
  // the sequence has it (the same prior the tracker and the estimator get).
  std::optional<Eigen::Isometry3d> cam_prev_from_cam_cur_prior;
};

class StereoMatcher : public Plugin {
 public:
  static constexpr uint32_t kKind = SB_KIND_STEREO;
  static constexpr uint32_t kInterfaceVersion = 3;  // 3: StereoInput::cam_prev_from_cam_cur_prior

  // For every feature of `left` that has no right correspondence yet (has_right == false), tries
  // to find one. On success sets right, has_right, disparity_px and origin (kStereoMatched or
  // kBlockMatched); the host sets matched_by and triangulates. Features already matched by an
  // earlier plugin of the chain must be left unchanged.
  virtual void Match(const StereoInput& input, FeatureSet* left) = 0;
};

// ---------------------------------------------------------------------------------------------
// Tracker: carries the previous frame's features into the current image.

struct TrackInput {
  const cv::Mat* prev_image = nullptr;  // previous left image
  const cv::Mat* image = nullptr;       // current left image
  const FeatureSet* prev = nullptr;     // previous frame's features (with ids and 3D points)
  // Features detected in the current left image (with descriptors when the detector has them).
  const FeatureSet* detections = nullptr;
  const StereoCalibration* calibration = nullptr;
  // Camera motion predicted from the odometry (ticks or poses), when the sequence has it.
  std::optional<Eigen::Isometry3d> cam_prev_from_cam_cur_prior;
};

class Tracker : public Plugin {
 public:
  static constexpr uint32_t kKind = SB_KIND_TRACKER;
  static constexpr uint32_t kInterfaceVersion = 2;

  // Appends to `tracked` the features of `prev` found again in the current image, each with the
  // same id, its new pixel position, tracked = true, track_length = previous + 1, origin
  // kTracked and has_right = false (the stereo stage runs on them again). Lost features are simply
  // left out; the host replaces them with new detections up to the detector's target count.
  virtual void Track(const TrackInput& input, FeatureSet* tracked) = 0;
};

// ---------------------------------------------------------------------------------------------
// Estimator: camera motion from 3D features.

struct EstimatorInput {
  const StereoFrame* frame = nullptr;
  const FeatureSet* prev = nullptr;  // previous frame's features (empty on the first frame)
  const FeatureSet* cur = nullptr;   // current features: tracked ones share ids with prev
  // Camera motion predicted from the odometry (ticks or poses), when the sequence has it.
  std::optional<Eigen::Isometry3d> cam_prev_from_cam_cur_prior;
  // The previous frame's fused pose (the fusion plugin's output) as the left camera's pose in
  // the first left camera's frame: cam_from_robot * world_from_robot_prev * robot_from_cam (the
  // world is the first robot frame). Absent on the first frame. An estimator that keeps its own
  // map may anchor the next registration there (icp_map's anchor: fused, the feature-map paper's
  // "the compensated position is updated as the position of the current frame").
  std::optional<Eigen::Isometry3d> cam_first_from_cam_prev_fused;
};

class Estimator : public Plugin {
 public:
  static constexpr uint32_t kKind = SB_KIND_ESTIMATOR;
  static constexpr uint32_t kInterfaceVersion =
      3;  // 3: EstimatorInput::cam_first_from_cam_prev_fused

  // Estimates the camera motion from the previous frame to this one. Called on every frame,
  // including the first (where it returns invalid, or initialises a map). Returns an estimate
  // with valid = false and a reason (written into frames.csv, estimate_reason) when it cannot
  // estimate.
  virtual MotionEstimate Estimate(const EstimatorInput& input) = 0;
  // Map points kept by the estimator, in the first camera's frame, for export and renders.
  // Estimators without a map return nothing.
  virtual std::vector<Eigen::Vector3d> MapPoints() const { return {}; }
};

// ---------------------------------------------------------------------------------------------
// Fusion: the robot's pose from the odometry and the vision estimate.

// A camera MotionEstimate expressed in the robot frame.
struct RobotMotionEstimate {
  bool valid = false;
  Eigen::Isometry3d robot_prev_from_robot_cur = Eigen::Isometry3d::Identity();
  // Covariance of [translation (m); rotation vector (rad)] in the previous robot frame.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  bool has_covariance = false;
  int used = 0;
};

struct FusionInput {
  int64_t t_ns = 0;
  bool first_frame = false;
  // Encoder samples since the previous frame (see SourceFrame::odometry).
  const std::vector<WheelOdometrySample>* odometry = nullptr;
  const RobotModel* robot = nullptr;  // null when the sequence has no wheel ticks
  // The odometry's motion since the previous frame, either kind; null on the first frame and
  // while no odometry sample has been seen. With ticks a plugin may use `odometry` and `robot`
  // instead (the EKF does: its per-wheel noise model), without ticks this is the odometry.
  const OdometryIncrement* odometry_increment = nullptr;
  // Vision estimate of the robot's motion since the previous frame (the host converts it from
  // the camera frame with robot_from_cam); null when the pipeline has no estimator, or on the
  // first frame. May be present with valid == false.
  const RobotMotionEstimate* vision = nullptr;
};

struct FusionOutput {
  Eigen::Isometry3d world_from_robot = Eigen::Isometry3d::Identity();
  // Covariance of (x, y, yaw) of world_from_robot (m^2, m rad, rad^2); zero when unknown. The
  // host writes it into frames.csv (cov_x_x_m2 ... cov_yaw_yaw_rad2).
  Eigen::Matrix3d covariance_xy_theta = Eigen::Matrix3d::Zero();
  bool vision_used = false;      // the vision estimate changed the pose this frame
  bool vision_rejected = false;  // a valid vision estimate was refused (gated)
};

class Fusion : public Plugin {
 public:
  static constexpr uint32_t kKind = SB_KIND_FUSION;
  // 3: FusionInput::odometry_increment (odometry of either kind as one relative motion).
  static constexpr uint32_t kInterfaceVersion = 3;

  // Called once per frame in time order. The pose starts at the identity on the first frame.
  virtual FusionOutput Update(const FusionInput& input) = 0;
};

}  // namespace stereobench

#endif  // STEREOBENCH_INTERFACES_H_
