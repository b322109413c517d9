// metrics.json of a run folder: every figure `stereobench eval` prints for the run's files (ATE,
// RPE, KITTI drift, the per-axis table), the feature counts and the per-stage timings of
// frames.csv, as one JSON document a script can read.
//
// The evaluation is `stereobench eval --gt groundtruth.tum --est trajectory.tum` (the dataset's
// ground-truth frame) with eval's defaults (SE(3) ATE, RPE over 1 frame, KITTI devkit lengths and
// float arithmetic, max dt 0.01 s), and its per-axis table is `eval --gt groundtruth_robot.tum
// --est trajectory_robot.tum --body-frame robot`; both commands are written into the file. A run
// without ground truth has "evaluation": null.
#ifndef STEREOBENCH_HOST_RUN_METRICS_H_
#define STEREOBENCH_HOST_RUN_METRICS_H_

#include <string>

namespace stereobench {

// The name of the file in a run folder.
inline constexpr char kRunMetricsFile[] = "metrics.json";

// The metrics of the run folder `dir`, computed from its files (trajectory*.tum, groundtruth*.tum,
// frames.csv), as pretty-printed JSON. Throws Error(kInput) naming the file that cannot be read;
// a metric that cannot be computed (too few poses) holds {"error": "..."} instead of numbers.
std::string ComputeRunMetricsJson(const std::string& dir);

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_RUN_METRICS_H_
