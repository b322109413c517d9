// Private to the experiment report: one run folder, read once (its trajectories, frames.csv and
// feature_truth.csv through the core's readers) with the metrics every table shares computed.
#ifndef STEREOBENCH_REPORTS_SRC_REPORT_RUNS_H_
#define STEREOBENCH_REPORTS_SRC_REPORT_RUNS_H_

#include "stereobench/host/metrics.h"
#include "stereobench/host/run_record.h"
#include "stereobench/types.h"

#include <optional>
#include <string>
#include <vector>

namespace stereobench::report_internal {

struct RunData {
  bool ok = false;
  std::string error;  // why it could not be read
  // world_from_robot from the identity (trajectory_robot.tum, groundtruth_robot.tum): the per-axis
  // and thesis tables, the plots.
  std::vector<TimedPose> gt, est;
  // The files in the dataset's ground-truth frame (trajectory.tum, groundtruth.tum: KITTI's camera
  // 0, EuRoC's body), on which ATE, RPE and drift are computed, so that they are what evo and the
  // devkit give on the same files and the official poses (a camera 1.65 m above the robot's
  // origin has another ATE than the robot's origin).
  std::vector<TimedPose> gt_file, est_file;
  RunCsvColumns frames;
  // feature_truth.csv (measured against true 3D positions), when the run has one.
  RunCsvColumns feature_truth;
  std::string odometry_note;
  std::optional<AteResult> ate;
  std::optional<AteResult> ate_unaligned;  // no alignment: both start at the identity
  std::optional<RpeResult> rpe;
  std::optional<PaperAxisErrors> axis;
};

// Reads the run folder `dir`. A folder that cannot be read gives ok = false and the reason in
// `error`; a metric the run is too short for stays empty. Never throws.
RunData LoadRun(const std::string& dir);

}  // namespace stereobench::report_internal

#endif  // STEREOBENCH_REPORTS_SRC_REPORT_RUNS_H_
