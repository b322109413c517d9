#include "report_runs.h"

#include "stereobench/error.h"
#include "stereobench/host/compare.h"
#include "stereobench/host/trajectory_io.h"

#include <filesystem>

namespace stereobench::report_internal {

namespace fs = std::filesystem;

RunData LoadRun(const std::string& dir) {
  RunData d;
  try {
    d.odometry_note = ReadRunManifest(dir).odometry_note;
    // Runs from before the robot-frame files existed have only the plain files, then in the
    // robot frame.
    std::error_code ec;
    const bool robot_files = fs::is_regular_file(dir + "/trajectory_robot.tum", ec);
    const std::string suffix = robot_files ? "_robot.tum" : ".tum";
    d.est = ReadTrajectory(dir + "/trajectory" + suffix, TrajectoryFormat::kTum);
    if (fs::is_regular_file(dir + "/groundtruth" + suffix, ec)) {
      d.gt = ReadTrajectory(dir + "/groundtruth" + suffix, TrajectoryFormat::kTum);
    }
    d.est_file =
        robot_files ? ReadTrajectory(dir + "/trajectory.tum", TrajectoryFormat::kTum) : d.est;
    if (robot_files && fs::is_regular_file(dir + "/groundtruth.tum", ec)) {
      d.gt_file = ReadTrajectory(dir + "/groundtruth.tum", TrajectoryFormat::kTum);
    } else {
      d.gt_file = d.gt;
    }
    d.frames = ReadRunCsvColumns(dir + "/" + kFramesCsvFile);
    if (fs::is_regular_file(dir + "/" + kFeatureTruthCsvFile, ec)) {
      d.feature_truth = ReadRunCsvColumns(dir + "/" + kFeatureTruthCsvFile);
    }
  } catch (const std::exception& e) {
    d.error = e.what();
    return d;
  }
  d.ok = true;
  if (!d.gt.empty()) {
    // Each metric on its own: a too-short run may allow one and not another.
    try {
      d.ate = ComputeAte(d.gt_file, d.est_file, AteOptions{});
    } catch (const Error&) {
    }
    try {
      AteOptions none;
      none.alignment = Alignment::kNone;
      d.ate_unaligned = ComputeAte(d.gt_file, d.est_file, none);
    } catch (const Error&) {
    }
    try {
      d.rpe = ComputeRpe(d.gt_file, d.est_file, RpeOptions{});
    } catch (const Error&) {
    }
    try {
      d.axis = ComputePaperAxisErrors(d.gt, d.est);
    } catch (const Error&) {
    }
  }
  return d;
}

}  // namespace stereobench::report_internal
