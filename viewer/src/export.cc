#include "stereobench/viewer/export.h"

#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <unistd.h>

namespace stereobench::viewer {
namespace {

// PCL writes the file in place; the temporary name plus rename keeps a killed export from
// leaving a file that looks whole.
template <typename SaveFn>
void SaveAtomically(const std::string& path, const char* format, SaveFn save) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  int status = -1;
  try {
    status = save(tmp);
  } catch (const std::exception& e) {
    ::unlink(tmp.c_str());
    throw Error(ErrorCode::kIo, path + ": cannot write " + format + ": " + e.what());
  }
  if (status != 0) {
    ::unlink(tmp.c_str());
    throw Error(ErrorCode::kIo, path + ": cannot write " + format + " (PCL returned " +
                                    std::to_string(status) + ")");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw Error(ErrorCode::kIo, path + ": cannot rename into place: " + reason);
  }
}

}  // namespace

ExportResult ExportMapCloud(const RunData& run, const std::string& out_dir) {
  if (!run.has_map_points) {
    throw Error(ErrorCode::kInput,
                (std::filesystem::path(run.run_dir) / "map_points.csv").string() +
                    ": missing (the run wrote no 3D feature map; nothing to export)");
  }
  if (run.map_points.empty()) {
    // PCL refuses to write an empty cloud; say so in the project's terms instead.
    throw Error(ErrorCode::kInput,
                (std::filesystem::path(run.run_dir) / "map_points.csv").string() +
                    ": holds no points (only the header); nothing to export");
  }
  EnsureWritableDir(out_dir);

  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  cloud.resize(run.map_points.size());
  cloud.width = static_cast<uint32_t>(run.map_points.size());
  cloud.height = 1;
  cloud.is_dense = true;
  for (size_t i = 0; i < run.map_points.size(); ++i) {
    const MapPoint& p = run.map_points[i];
    const auto rgb = PointOriginColor(p.origin);
    pcl::PointXYZRGB& q = cloud[i];
    q.x = static_cast<float>(p.world_p[0]);
    q.y = static_cast<float>(p.world_p[1]);
    q.z = static_cast<float>(p.world_p[2]);
    q.r = rgb[0];
    q.g = rgb[1];
    q.b = rgb[2];
  }

  ExportResult result;
  result.num_points = cloud.size();
  result.ply_path = (std::filesystem::path(out_dir) / "map.ply").string();
  result.pcd_path = (std::filesystem::path(out_dir) / "map.pcd").string();
  SaveAtomically(result.ply_path, "PLY",
                 [&](const std::string& tmp) { return pcl::io::savePLYFileBinary(tmp, cloud); });
  SaveAtomically(result.pcd_path, "PCD",
                 [&](const std::string& tmp) { return pcl::io::savePCDFileBinary(tmp, cloud); });
  return result;
}

}  // namespace stereobench::viewer
