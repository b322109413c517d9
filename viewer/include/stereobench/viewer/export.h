// PLY/PCD export of a run's 3D feature map with PCL (pcl::PointXYZRGB, coloured by origin with
// PointOriginColor, so a cloud viewer shows the same colours as the renders).
#ifndef STEREOBENCH_VIEWER_EXPORT_H_
#define STEREOBENCH_VIEWER_EXPORT_H_

#include "stereobench/viewer/run_data.h"

#include <string>

namespace stereobench::viewer {

struct ExportResult {
  std::string ply_path;  // <out_dir>/map.ply (binary little-endian PLY)
  std::string pcd_path;  // <out_dir>/map.pcd (binary PCD)
  size_t num_points = 0;
};

// Writes out_dir/map.ply and out_dir/map.pcd (each to "<name>.tmp.<pid>" then renamed; out_dir
// is created). Throws Error(kInput) when the run has no map_points.csv or it holds no points (PCL
// cannot write an empty cloud), Error(kIo) when a file cannot be written.
ExportResult ExportMapCloud(const RunData& run, const std::string& out_dir);

}  // namespace stereobench::viewer

#endif  // STEREOBENCH_VIEWER_EXPORT_H_
