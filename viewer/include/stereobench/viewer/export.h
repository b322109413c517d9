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

// Writes out_dir/map.ply and out_dir/map.pcd (out_dir is created), each to "<name>.tmp.<pid>",
// flushed to the disk (fsync) and read back as the cloud before it is renamed into place: PCL's
// PLY writer does not report a short write, so a full disk would otherwise leave a cut file that
// looks whole. Throws Error(kInput) when the run has no map_points.csv or it holds no points (PCL
// cannot write an empty cloud), Error(kIo) naming the file and the system's reason ("No space
// left on device") when a file cannot be written; no temporary is left behind then.
ExportResult ExportMapCloud(const RunData& run, const std::string& out_dir);

}  // namespace stereobench::viewer

#endif  // STEREOBENCH_VIEWER_EXPORT_H_
