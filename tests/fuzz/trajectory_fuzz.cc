// Trajectory text (host/trajectory_io.h): TUM, KITTI poses, EuRoC ground truth, auto-detected.
// The first byte picks the format. Properties: an accepted trajectory has strictly increasing
// timestamps and unit quaternions, and its TUM text parses back to the same timestamps.
#include "fuzz_util.h"
#include "stereobench/error.h"
#include "stereobench/host/trajectory_io.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  using stereobench::TrajectoryFormat;
  const TrajectoryFormat formats[] = {TrajectoryFormat::kAuto, TrajectoryFormat::kTum,
                                      TrajectoryFormat::kKitti, TrajectoryFormat::kEuroc};
  const TrajectoryFormat format = formats[data[0] % 4];
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  std::vector<stereobench::TimedPose> poses;
  try {
    poses = stereobench::ParseTrajectory(text, "fuzz.txt", format);
  } catch (const stereobench::Error&) {
    return 0;
  }
  SB_FUZZ_CHECK(!poses.empty());
  for (size_t i = 0; i < poses.size(); ++i) {
    if (i > 0) SB_FUZZ_CHECK(poses[i].t_ns > poses[i - 1].t_ns);
    const Eigen::Matrix3d r = poses[i].pose.linear();
    SB_FUZZ_CHECK((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-6);
    SB_FUZZ_CHECK(poses[i].pose.translation().allFinite());
  }
  const std::string tum = stereobench::FormatTum(poses);
  try {
    const std::vector<stereobench::TimedPose> again =
        stereobench::ParseTrajectory(tum, "fuzz.tum", TrajectoryFormat::kTum);
    SB_FUZZ_CHECK(again.size() == poses.size());
    for (size_t i = 0; i < poses.size(); ++i) SB_FUZZ_CHECK(again[i].t_ns == poses[i].t_ns);
  } catch (const stereobench::Error& e) {
    std::fprintf(stderr, "FormatTum output does not parse back: %s\n", e.what());
    std::abort();
  }
  (void)stereobench::FormatKitti(poses);
  return 0;
}
