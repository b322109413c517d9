// Trajectory metrics: association by timestamp, alignment (none, first pose, SE(2), SE(3),
// Sim(3)), absolute trajectory error (ATE), relative pose error (RPE) over a frame or distance
// delta, KITTI odometry drift (the devkit's protocol), the feature-map paper's per-axis table
// (Kim et al., Table 1) and front-end count statistics. Eigen only.
//
// Conventions: a trajectory is a vector of TimedPose whose pose is world_from_robot (or
// world_from_camera: whatever body both trajectories describe; CheckBodyFrames tells whether two
// files describe the same one). Errors are "estimate minus ground
// truth". Translation errors are in metres unless a name says otherwise, rotation errors in
// degrees. Every function that takes two trajectories first associates them by timestamp
// (AssociateByTime) and works on the matched pairs.
#ifndef STEREOBENCH_HOST_METRICS_H_
#define STEREOBENCH_HOST_METRICS_H_

#include "stereobench/types.h"

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace stereobench {

// ---------------------------------------------------------------------------------------------
// Summary statistics.

// Statistics of a set of values. `std` is the population standard deviation (divides by n, as
// numpy's default and evo do); `median` averages the two middle values for an even count. With
// no values, count is 0 and every other field is NaN.
struct ErrorStats {
  double rmse = 0.0;    // sqrt(mean(v^2))
  double mean = 0.0;    // signed mean
  double median = 0.0;  //
  double std = 0.0;     // sqrt(mean((v - mean)^2))
  double min = 0.0;     //
  double max = 0.0;     //
  size_t count = 0;     // number of values
};
ErrorStats ComputeErrorStats(const std::vector<double>& values);

// Front-end statistics of a per-frame count column (features detected, matched, tracked, ...).
// With no values, count is 0 and the others are NaN.
struct CountStats {
  double mean = 0.0;
  double min = 0.0;
  double max = 0.0;
  double sum = 0.0;
  size_t count = 0;  // number of frames
};
CountStats ComputeCountStats(const std::vector<double>& per_frame);

// ---------------------------------------------------------------------------------------------
// Association.

// Default maximum timestamp difference for two poses to be matched: 10 ms.
constexpr int64_t kDefaultMaxDtNs = 10'000'000;

// Matched (gt index, est index) pairs, sorted by gt time; each pose is used at most once.
struct Association {
  std::vector<std::pair<size_t, size_t>> pairs;
  size_t unmatched_gt = 0;   // gt poses with no estimate within max_dt_ns
  size_t unmatched_est = 0;  // est poses with no gt within max_dt_ns
};

// Matches poses whose timestamps differ by at most `max_dt_ns` (>= 0), greedily by smallest
// difference first (as TUM's associate.py), so each pose is matched at most once. Inputs need not
// be sorted. Throws Error(kConfig) when max_dt_ns < 0.
Association AssociateByTime(const std::vector<TimedPose>& gt, const std::vector<TimedPose>& est,
                            int64_t max_dt_ns = kDefaultMaxDtNs);

// ---------------------------------------------------------------------------------------------
// Alignment.

enum class Alignment {
  kNone,       // compare as given
  kFirstPose,  // est re-expressed so that its first pose equals gt's first pose
  kSE2,        // rotation about z and x, y translation (planar Umeyama on x, y)
  kSE3,        // rotation and translation (Umeyama on the positions)
  kSim3,       // rotation, translation and scale (Umeyama with scaling)
};
// "none", "first", "se2", "se3", "sim3".
const char* ToString(Alignment alignment);
// Parses the names above case-insensitively; throws Error(kConfig) listing them.
Alignment ParseAlignment(const std::string& name);

// A similarity that maps estimate poses into the ground-truth world:
//   aligned = (scale * R * t_est + t,  R * R_est)  with R, t = gt_from_est.
struct AlignmentTransform {
  Eigen::Isometry3d gt_from_est = Eigen::Isometry3d::Identity();
  double scale = 1.0;  // 1 for every alignment but Sim(3)

  // The estimate pose `world_from_robot` (est world) expressed in the gt world.
  Eigen::Isometry3d Apply(const Eigen::Isometry3d& est_world_from_robot) const;
};

// The alignment of matched poses (gt[k] corresponds to est[k]) minimizing the sum of squared
// position differences (Umeyama 1991), or the first-pose / identity transform. Throws
// Error(kInput) when there are too few poses (first: 1, SE(2): 2, SE(3)/Sim(3): 3) or, for
// Sim(3), when the estimate positions do not spread (zero variance). On a straight-line
// trajectory the rotation about the line is not observable; the SVD then picks one.
AlignmentTransform ComputeAlignment(const std::vector<Eigen::Isometry3d>& gt,
                                    const std::vector<Eigen::Isometry3d>& est, Alignment alignment);

// ---------------------------------------------------------------------------------------------
// Absolute trajectory error.

struct AteOptions {
  Alignment alignment = Alignment::kSE3;  // how est is aligned to gt before comparing
  int64_t max_dt_ns = kDefaultMaxDtNs;    // association tolerance, ns, >= 0
};

struct AteResult {
  Alignment alignment = Alignment::kSE3;
  AlignmentTransform transform;  // est -> gt world; scale 1 unless Sim(3)
  ErrorStats translation_m;      // ||t_gt - t_aligned_est||, m
  ErrorStats rotation_deg;       // angle of R_gt^T * R_aligned_est, deg
  size_t matched = 0;            // pairs compared
  size_t unmatched_gt = 0;       // gt poses without an estimate
  size_t unmatched_est = 0;      // estimates without gt
  // Per matched pair, in gt time order (for plots): gt time, translation error (m), the aligned
  // estimate.
  std::vector<int64_t> t_ns;
  std::vector<double> translation_errors_m;
  std::vector<TimedPose> aligned_est;
};

// Associates, aligns and compares. Throws Error(kInput) when no pose matches (naming the two
// time ranges) or when the alignment cannot be computed.
AteResult ComputeAte(const std::vector<TimedPose>& gt, const std::vector<TimedPose>& est,
                     const AteOptions& options = {});

// ---------------------------------------------------------------------------------------------
// Relative pose error.

enum class RpeDeltaUnit {
  kFrames,  // j = i + delta (matched pose indices)
  kMeters,  // j = the first index at which the gt path length from i reaches >= delta metres
};

struct RpeOptions {
  RpeDeltaUnit unit = RpeDeltaUnit::kFrames;  // what `delta` counts
  double delta = 1.0;                         // frames (integer >= 1) or metres (> 0)
  // true: a pair starts at every matched pose; false: pairs are chained without overlap
  // (evo's default, all_pairs = false).
  bool all_pairs = true;
  // Multiplies the estimate's relative translations (e.g. AteResult::transform.scale after a
  // Sim(3) alignment of a monocular run); > 0.
  double est_scale = 1.0;
  int64_t max_dt_ns = kDefaultMaxDtNs;  // association tolerance, ns, >= 0
};

// Per pair (i, j): E = (gt_i^-1 gt_j)^-1 (est_i^-1 est_j); translation error ||t(E)||, rotation
// error angle(R(E)). Rigid alignments cancel in E, so none is applied.
struct RpeResult {
  ErrorStats translation_m;
  ErrorStats rotation_deg;
  size_t pairs = 0;    // (i, j) pairs evaluated; 0 when the trajectory is shorter than delta
  size_t matched = 0;  // associated poses
};

// Throws Error(kConfig) for a bad delta or scale, Error(kInput) when no pose matches.
RpeResult ComputeRpe(const std::vector<TimedPose>& gt, const std::vector<TimedPose>& est,
                     const RpeOptions& options = {});

// ---------------------------------------------------------------------------------------------
// KITTI odometry drift.

struct KittiDriftOptions {
  // Segment lengths, m, > 0; the devkit's are 100, 200, ..., 800.
  std::vector<double> lengths_m = {100, 200, 300, 400, 500, 600, 700, 800};
  int step_frames = 10;  // a new segment start every this many frames (devkit: 10), >= 1
  int64_t max_dt_ns = kDefaultMaxDtNs;  // association tolerance, ns, >= 0
  // true: the devkit's own arithmetic, float where it stores float (see ComputeKittiDrift), so the
  // numbers are the devkit's; false: double throughout, the same protocol without the devkit's
  // quantisation. Its a + b + c (near 3) is a float in steps of 2.4e-7, so a segment's rotation
  // error below ~3.5e-4 rad reads as 0 and one of 1e-3 rad is off by several per cent.
  bool devkit_float = true;
};

// One evaluated segment, as in the devkit's `errors` struct.
struct KittiSegmentError {
  size_t first_frame = 0;       // index into the matched pairs
  size_t last_frame = 0;        //
  double length_m = 0.0;        // nominal segment length (the divisor, as in the devkit)
  double t_err = 0.0;           // ||t(pose_error)|| / length, m/m
  double r_err_rad_per_m = 0.;  // angle(pose_error) / length, rad/m
};

// Average over segments per length (for the devkit's per-length plots).
struct KittiLengthError {
  double length_m = 0.0;
  size_t segments = 0;
  double t_err_percent = 0.0;
  double r_err_deg_per_100m = 0.0;
};

struct KittiDriftResult {
  size_t segments = 0;                       // 0: no segment fits (t_err/r_err are then NaN)
  double t_err_percent = 0.0;                // mean of t_err over all segments, x 100
  double r_err_deg_per_100m = 0.;            // mean of r_err over all segments, rad/m -> deg/100 m
  double path_length_m = 0.0;                // gt path length over the matched poses
  size_t matched = 0;                        // associated poses
  std::vector<KittiLengthError> per_length;  // lengths with at least one segment
  std::vector<KittiSegmentError> per_segment;
  bool has_segments() const { return segments > 0; }
};

// The KITTI odometry devkit's evaluation (devkit_odometry/cpp/evaluate_odometry.cpp,
// calcSequenceErrors and saveStats): cumulative distances along gt; for every first frame 0, step,
// 2 step, ... and every length, the last frame is the first with dist[last] > dist[first] + length
// (segments that do not fit are skipped); pose_error = (est_first^-1 est_last)^-1 (gt_first^-1
// gt_last); t_err = ||t(pose_error)|| / length, r_err = acos(clamp((r00 + r11 + r22 - 1) / 2)) /
// length; the result averages all segments alike.
//
// With devkit_float (the default) the arithmetic is the devkit's, operation by operation: poses
// and their 4x4 products and inverses in double (its Matrix's FLOAT is double, loadPoses reads
// %lf; the inverse is its Gauss-Jordan elimination with full pivoting, the product its i-j-k loop);
// the distances a vector<float> (dx, dy, dz cast to float, summed in float); the lengths float;
// the last-frame test in float; rotationError's a, b, c and d float (d = 0.5 * (a + b + c - 1.0)
// with a + b + c summed in float and the rest in double, then acosf of the clamped float);
// translationError's dx, dy, dz and the norm float; the per-segment errors float (r_err / len,
// t_err / len in float); their sums and the division by the count float, as saveStats. The
// per-length averages sum in float too, as saveErrorPlots (which plots a length only with >= 3
// segments; per_length here lists every length with one). The poses' 3x3 parts are used as given,
// orthonormal or not (the inverse is the devkit's elimination, not a transpose), so a KITTI file's
// own 7-digit matrices give the devkit's numbers; the rotations ReadTrajectory returns are
// projected onto SO(3), which moves the trace of a small rotation error by ~1e-7 and r_err about as
// much as the float rounding does (KITTI 06 against itself with 1e-4 rad of heading error injected
// every frame, lengths 10-50 m: the devkit's arithmetic on the files' matrices 0.4967, on the
// projected rotations 0.5111, double 0.4981 deg/100 m). `stereobench eval` therefore passes KITTI
// files' own matrices. Without devkit_float everything is double and the poses must be rigid.
// Either way poses are matched by timestamp instead of by line number. The devkit writes r_err in
// rad/m; this reports the mean times 180/pi x 100 (in double) as deg/100 m, and t_err's mean x 100
// as per cent, as KITTI's leaderboard does. Throws Error(kConfig) for bad options, Error(kInput)
// when no pose matches.
KittiDriftResult ComputeKittiDrift(const std::vector<TimedPose>& gt,
                                   const std::vector<TimedPose>& est,
                                   const KittiDriftOptions& options = {});

// ---------------------------------------------------------------------------------------------
// The feature-map paper's per-axis error table (Kim et al., "feature map stereo EKF", Table 1).

// Statistics of one axis' signed error, mm.
struct AxisErrorStats {
  double average_mm = 0.0;     // signed mean: the paper's "Average"
  double max_abs_mm = 0.0;     // largest absolute error: the paper's "Max"
  double rmse_mm = 0.0;        // true RMSE, sqrt(mean(e^2)): NOT what the paper's "RMSE" holds
  double std_mm = 0.0;         // population standard deviation
  double min_signed_mm = 0.0;  // most negative signed error
  double max_signed_mm = 0.0;  // most positive signed error
  size_t count = 0;
};

// The paper's table, one experiment: x and y error of the robot with no alignment beyond the
// common start, i.e. both trajectories re-expressed relative to their own first matched pose
// (gt_0^-1 gt_i and est_0^-1 est_i), in the robot's axes at the start (robot_from_body_rotation
// below), so x is along the robot's initial heading and y to its left.
//
// The paper's "RMSE" cannot be a root mean square of the same errors: RMSE >= |mean| always, yet
// the table prints e.g. Average 669 mm with RMSE 200 mm (experiment 1, encoder). What they
// computed is unknown (a standard deviation, or an RMSE of something else); this computes the true
// RMSE and the standard deviation, and reports both.
struct PaperAxisErrors {
  AxisErrorStats x;
  AxisErrorStats y;
  size_t matched = 0;
};

// `robot_from_body_rotation` rotates the relative translations (in the first body frame) into the
// robot's axes before x (forward) and y (left) are taken: identity for robot-frame files
// (world_from_robot), the camera mounting's rotation for camera-frame ones (e.g. KITTI's
// poses/NN.txt: StereoCalibration::ForwardLookingRobotFromCam().linear(), robot x = camera z,
// y = -camera x), whose own x would be the camera's right. Throws Error(kInput) when no pose
// matches.
PaperAxisErrors ComputePaperAxisErrors(
    const std::vector<TimedPose>& gt, const std::vector<TimedPose>& est,
    int64_t max_dt_ns = kDefaultMaxDtNs,
    const Eigen::Matrix3d& robot_from_body_rotation = Eigen::Matrix3d::Identity());

// ---------------------------------------------------------------------------------------------
// Body frames.

// Whether two trajectories describe the same body: each one's mean direction of travel in its own
// body frame, the sum over matched poses of t(pose_i^-1 pose_{i+1}) = R_i^T (p_{i+1} - p_i),
// normalised. The sum does not depend on the world frame or the scale, so it compares files that
// no alignment has touched: a car's robot-frame file (world_from_robot, x forward) travels along
// +x, KITTI's camera-frame poses (z forward, x right, y down) along +z, and a large angle between
// the two says every per-axis or relative metric would compare different axes.
struct BodyFrameCheck {
  Eigen::Vector3d gt_direction = Eigen::Vector3d::Zero();   // unit; zero when gt does not move
  Eigen::Vector3d est_direction = Eigen::Vector3d::Zero();  // unit; zero when est does not move
  double angle_deg = 0.0;          // between the two directions; NaN unless both are decidable
  double gt_path_length_m = 0.0;   // sum of ||p_{i+1} - p_i|| over the matched poses
  double est_path_length_m = 0.0;  //
  // ||sum of body-frame displacements|| / path length: 1 when a body always moves along one of
  // its axes (a car), near 0 when its motion cancels out in its body frame (hovering, back and
  // forth).
  double gt_straightness = 0.0;
  double est_straightness = 0.0;
  bool gt_decidable = false;   // gt has a direction: path > kBodyFrameMinPathM, straightness >= min
  bool est_decidable = false;  // the same for est
  bool decidable = false;      // both: only then does angle_deg say anything
  size_t matched = 0;          // associated poses
};

// A path shorter than this has no direction worth comparing: over a few centimetres a direction is
// noise (the EuRoC V1_01 clip in shared/data moves 1.5 cm, so its frames cannot be checked).
constexpr double kBodyFrameMinPathM = 0.1;
// Below this straightness the mean direction is a small remainder of motions that cancel out.
constexpr double kBodyFrameMinStraightness = 0.3;
// Directions further apart than this are different bodies: a robot-frame file against
// camera-frame poses is 90 degrees apart.
constexpr double kBodyFrameMaxAngleDeg = 45.0;

// Associates (Error(kInput) when no pose matches) and compares the directions.
BodyFrameCheck CheckBodyFrames(const std::vector<TimedPose>& gt, const std::vector<TimedPose>& est,
                               int64_t max_dt_ns = kDefaultMaxDtNs);

// ---------------------------------------------------------------------------------------------
// Helpers.

// Rotation angle of R in degrees, in [0, 180] (acos of the clamped trace formula).
double RotationAngleDeg(const Eigen::Matrix3d& rotation);
// Cumulative path length of the positions, m: out[0] = 0, out[i] = out[i-1] + ||p_i - p_{i-1}||.
std::vector<double> PathDistances(const std::vector<Eigen::Isometry3d>& poses);

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_METRICS_H_
