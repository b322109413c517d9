#include "stereobench/viewer/export.h"

#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <unistd.h>

namespace stereobench::viewer {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZRGB>;

// Keeps PCL's own console messages (errors of a read that is expected to fail, warnings) out of
// the output while it lives: the export reports its failures itself, once.
class QuietPcl {
 public:
  QuietPcl() : previous_(pcl::console::getVerbosityLevel()) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }
  ~QuietPcl() { pcl::console::setVerbosityLevel(previous_); }
  QuietPcl(const QuietPcl&) = delete;
  QuietPcl& operator=(const QuietPcl&) = delete;

 private:
  pcl::console::VERBOSITY_LEVEL previous_;
};

// Flushes `path` to the disk; "" when done, else the system's reason.
std::string SyncFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::strerror(errno);
  const bool synced = ::fsync(fd) == 0;
  const int sync_errno = errno;
  const bool closed = ::close(fd) == 0;
  if (!synced) return std::strerror(sync_errno);
  if (!closed) return std::strerror(errno);
  return "";
}

// Why a write at the end of `path` fails now ("File too large", "No space left on device"), or ""
// when it succeeds: the reason that PCL's writers do not report (the PLY writer ignores the state
// of its stream, so a short write leaves a cut file and a status of 0).
std::string WriteFailure(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) return std::strerror(errno);
  const char byte = 0;
  ssize_t n;
  while ((n = ::write(fd, &byte, 1)) < 0 && errno == EINTR) {
  }
  std::string reason = n == 1 ? "" : (n < 0 ? std::strerror(errno) : "short write");
  if (reason.empty() && ::fsync(fd) != 0) reason = std::strerror(errno);
  ::close(fd);
  return reason;
}

// "" when `path` reads back as exactly `cloud`, else what is wrong.
template <typename LoadFn>
std::string ReadsBackAs(const std::string& path, const Cloud& cloud, LoadFn load) {
  Cloud back;
  int status = -1;
  try {
    status = load(path, back);
  } catch (const std::exception& e) {
    return std::string("it does not read back: ") + e.what();
  }
  if (status != 0) return "it does not read back whole (PCL: " + std::to_string(status) + ")";
  if (back.size() != cloud.size()) {
    return "it reads back with " + std::to_string(back.size()) + " of " +
           std::to_string(cloud.size()) + " points";
  }
  for (size_t i = 0; i < cloud.size(); ++i) {
    const pcl::PointXYZRGB &a = cloud[i], &b = back[i];
    const auto same = [](float u, float v) { return u == v || (std::isnan(u) && std::isnan(v)); };
    if (!same(a.x, b.x) || !same(a.y, b.y) || !same(a.z, b.z) || a.r != b.r || a.g != b.g ||
        a.b != b.b) {
      return "point " + std::to_string(i) + " reads back different";
    }
  }
  return "";
}

// PCL writes the file in place, and its PLY writer does not report a short write (a full disk):
// the file goes to a temporary name, is flushed to the disk, must read back as the cloud, and only
// then is renamed into place. A killed or failed export leaves no file that looks whole.
template <typename SaveFn, typename LoadFn>
void SaveAtomically(const std::string& path, const char* format, const Cloud& cloud, SaveFn save,
                    LoadFn load) {
  const std::string tmp = AtomicTempPath(path);
  const QuietPcl quiet;
  // What went wrong, and whether the system's reason is still to be found out.
  std::string problem;
  bool ask_system = true;
  try {
    const int status = save(tmp);
    if (status != 0) problem = "PCL returned " + std::to_string(status);
  } catch (const std::exception& e) {
    problem = e.what();
  }
  if (problem.empty()) {
    problem = SyncFile(tmp);
    ask_system = false;
  }
  if (problem.empty()) {
    problem = ReadsBackAs(tmp, cloud, load);
    ask_system = true;
  }
  if (!problem.empty()) {
    const std::string reason = ask_system ? WriteFailure(tmp) : "";
    ::unlink(tmp.c_str());
    throw Error(ErrorCode::kIo,
                path + ": cannot write " + format + ": " + (reason.empty() ? problem : reason));
  }
  RenameIntoPlace(tmp, path, FileSync::kNone);  // synced above, before the read-back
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

  Cloud cloud;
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
  SaveAtomically(
      result.ply_path, "PLY", cloud,
      [&](const std::string& tmp) { return pcl::io::savePLYFileBinary(tmp, cloud); },
      [](const std::string& file, Cloud& back) { return pcl::io::loadPLYFile(file, back); });
  SaveAtomically(
      result.pcd_path, "PCD", cloud,
      [&](const std::string& tmp) { return pcl::io::savePCDFileBinary(tmp, cloud); },
      [](const std::string& file, Cloud& back) { return pcl::io::loadPCDFile(file, back); });
  return result;
}

}  // namespace stereobench::viewer
