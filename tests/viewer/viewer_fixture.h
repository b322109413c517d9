// Test helpers: temporary run directories with known content, PNG pixel access, process checks.
#ifndef STEREOBENCH_TESTS_VIEWER_VIEWER_FIXTURE_H_
#define STEREOBENCH_TESTS_VIEWER_VIEWER_FIXTURE_H_

#include "stereobench/viewer/run_data.h"
#include "tests/common/run_command.h"

#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <dirent.h>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace stereobench::viewer::testing {

// A fresh directory under $TMPDIR (or /tmp), removed with its content on destruction.
class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && base[0] ? base : "/tmp") + "/sb_viewer_test_XXXXXX";
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    if (::mkdtemp(buffer.data()) != nullptr) path_ = buffer.data();
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

inline TumPose Pose(double t_s, double x, double y, double z) {
  TumPose pose;
  pose.t_s = t_s;
  pose.world_t_robot = {x, y, z};
  return pose;
}

inline MapPoint Point(double x, double y, double z, PointOrigin origin, int64_t frame = 0) {
  MapPoint point;
  point.world_p = {x, y, z};
  point.origin = origin;
  point.frame = frame;
  return point;
}

inline void WriteTum(const std::string& path, const std::vector<TumPose>& poses) {
  std::ofstream out(path);
  out << "# timestamp tx ty tz qx qy qz qw\n";
  for (const TumPose& p : poses) {
    out << p.t_s << " " << p.world_t_robot[0] << " " << p.world_t_robot[1] << " "
        << p.world_t_robot[2] << " 0 0 0 1\n";
  }
}

inline void WriteMapPoints(const std::string& path, const std::vector<MapPoint>& points) {
  std::ofstream out(path);
  out << "x_m,y_m,z_m,origin,frame\n";
  for (const MapPoint& p : points) {
    out << p.world_p[0] << "," << p.world_p[1] << "," << p.world_p[2] << ","
        << PointOriginName(p.origin) << "," << p.frame << "\n";
  }
}

// Writes a run directory; ground truth and map are skipped when empty.
inline void WriteRun(const std::string& dir, const std::vector<TumPose>& estimated,
                     const std::vector<TumPose>& ground_truth,
                     const std::vector<MapPoint>& points) {
  std::filesystem::create_directories(dir);
  WriteTum(dir + "/trajectory.tum", estimated);
  if (!ground_truth.empty()) WriteTum(dir + "/groundtruth.tum", ground_truth);
  if (!points.empty()) WriteMapPoints(dir + "/map_points.csv", points);
}

// The RGB colour of pixel (col, row) of a BGR image read by OpenCV.
inline std::array<int, 3> Rgb(const cv::Mat& image, int col, int row) {
  const cv::Vec3b bgr = image.at<cv::Vec3b>(row, col);
  return {bgr[2], bgr[1], bgr[0]};
}

inline bool Near(const std::array<int, 3>& a, const std::array<uint8_t, 3>& b, int tol = 3) {
  for (int i = 0; i < 3; ++i) {
    if (std::abs(a[i] - static_cast<int>(b[i])) > tol) return false;
  }
  return true;
}

inline std::string BuildDir() {
  const char* dir = std::getenv("STEREOBENCH_BUILD_DIR");
  return dir && dir[0] ? dir : STEREOBENCH_BUILD_DIR_FALLBACK;
}

// Pids of this process's children whose command name is `comm` (e.g. "Xvfb"), zombies included.
inline std::vector<int> ChildrenNamed(const std::string& comm) {
  std::vector<int> pids;
  DIR* proc = ::opendir("/proc");
  if (proc == nullptr) return pids;
  const int self = ::getpid();
  while (dirent* entry = ::readdir(proc)) {
    const int pid = std::atoi(entry->d_name);
    if (pid <= 0) continue;
    std::ifstream stat("/proc/" + std::string(entry->d_name) + "/stat");
    std::string content((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
    const size_t open = content.find('(');
    const size_t close = content.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    const std::string name = content.substr(open + 1, close - open - 1);
    int ppid = 0;
    char state = 0;
    if (std::sscanf(content.c_str() + close + 1, " %c %d", &state, &ppid) != 2) continue;
    if (ppid == self && name == comm) pids.push_back(pid);
  }
  ::closedir(proc);
  return pids;
}

// True when a process with this pid exists (as anything, zombie included).
inline bool ProcessExists(int pid) {
  return pid > 0 && std::filesystem::exists("/proc/" + std::to_string(pid));
}

// Runs `command` through the shell, capturing stdout and stderr together.
using ::stereobench::test::CommandResult;
using ::stereobench::test::RunCommand;

// Unsets DISPLAY for the scope of the object, restoring it afterwards.
class ScopedNoDisplay {
 public:
  explicit ScopedNoDisplay(const char* replacement = nullptr) {
    if (const char* display = std::getenv("DISPLAY")) {
      had_ = true;
      previous_ = display;
    }
    if (replacement) {
      ::setenv("DISPLAY", replacement, 1);
    } else {
      ::unsetenv("DISPLAY");
    }
  }
  ~ScopedNoDisplay() {
    if (had_) {
      ::setenv("DISPLAY", previous_.c_str(), 1);
    } else {
      ::unsetenv("DISPLAY");
    }
  }

 private:
  bool had_ = false;
  std::string previous_;
};

}  // namespace stereobench::viewer::testing

#endif  // STEREOBENCH_TESTS_VIEWER_VIEWER_FIXTURE_H_
