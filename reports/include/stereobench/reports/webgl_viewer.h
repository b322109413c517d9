// The interactive map of report.html: a small WebGL viewer (plain JavaScript, inlined, no network
// and no library) showing each sequence's map points (map_points.csv) and trajectories
// (trajectory_robot.tum) of every variant, orbit with the mouse, zoom with the wheel, points
// coloured by their source (descriptor-matched, block-matched, tracked, detected) or by height,
// as the renders colour them. The points are embedded, subsampled to a bounded number per run.
//
// Each viewer's canvas gets data-status="ok: N points" once drawn (or "error: ..." when the
// browser has no WebGL), and ReportStatusHtml() adds a line to the page, #sb-status, that says
// whether every image decoded, every viewer drew and no script failed: what the headless-browser
// test reads.
#ifndef STEREOBENCH_REPORTS_WEBGL_VIEWER_H_
#define STEREOBENCH_REPORTS_WEBGL_VIEWER_H_

#include "stereobench/host/compare.h"
#include "stereobench/host/experiment_config.h"

#include <cstddef>
#include <string>
#include <vector>

namespace stereobench {

// At most this many points of one run are embedded (every k-th point of map_points.csv).
inline constexpr size_t kViewerMaxPointsPerRun = 6000;

struct ViewerLayer {
  std::string name;               // the variant
  std::vector<float> xyz;         // points, robot world (x forward, y left, z up), m
  std::vector<uint8_t> src;       // per point: 0 descriptor-matched, 1 block-matched, 2 tracked,
                                  // 3 detected
  std::vector<float> trajectory;  // x y z per pose
};

// One viewer: a canvas, its controls and the script that draws `layers` (and `groundtruth`, x y z
// per pose, when not empty). `id` must be unique in the page. The first viewer of a page carries
// the shared script (`with_library`).
std::string PointCloudViewerHtml(const std::string& id, const std::string& title,
                                 const std::vector<ViewerLayer>& layers,
                                 const std::vector<float>& groundtruth, bool with_library);

// One viewer per sequence with the first run with results of every variant that has map points.
// Run folders that cannot be read are left out.
std::vector<std::string> PointCloudViews(const ExperimentConfig& experiment,
                                         const CompareResult& result);

// The first script of the page: collects uncaught errors and console.error calls.
std::string ReportErrorHookHtml();
// The page's status line (a <p id="sb-status">) and the script that fills it on load and logs it
// to the console: "report-status: ok images=I viewers=V", or "report-status: FAILED ..." naming
// each image that did not decode, each viewer that did not draw and each script error.
std::string ReportStatusHtml();

}  // namespace stereobench

#endif  // STEREOBENCH_REPORTS_WEBGL_VIEWER_H_
