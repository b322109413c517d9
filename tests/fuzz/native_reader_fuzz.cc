// NativeReader (datasets/native_format.h) on a sequence folder written from the input: its
// sections (split at kSectionSeparator) are calib.yaml, robot.yaml, metadata.yaml, frames.csv,
// odometry.csv, groundtruth.csv and odometry_pose.csv; files after the last section present, and
// those whose section is exactly kAbsent, are left out (an empty section is an empty file). The
// folder holds two valid 4x3 image pairs (left/00000{0,1}.png, right/...). Every input is read
// twice: failing on the first bad frame with image checks, and skipping bad frames without them; an
// accepted sequence is then queried (ground truth at each frame, odometry between frames).
#include "fuzz_util.h"
#include "stereobench/datasets/native_format.h"
#include "stereobench/error.h"

#include <opencv2/imgcodecs.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace sd = stereobench::datasets;

namespace {

const std::string& SequenceDir() {
  static const std::string dir = [] {
    const std::string d = stereobench::fuzz::ScratchDir() + "/native";
    std::filesystem::create_directories(d + "/left");
    std::filesystem::create_directories(d + "/right");
    const cv::Mat image(3, 4, CV_8UC1, cv::Scalar(100));
    for (const char* name :
         {"/left/000000.png", "/left/000001.png", "/right/000000.png", "/right/000001.png"}) {
      if (!cv::imwrite(d + name, image)) std::abort();
    }
    return d;
  }();
  return dir;
}

void Read(const std::string& dir, const sd::NativeReadOptions& options) {
  try {
    const sd::NativeReader reader(dir, options);
    SB_FUZZ_CHECK(!reader.frames().empty());
    SB_FUZZ_CHECK(reader.calibration().rectified.fx > 0);
    for (const sd::NativeFrameEntry& f : reader.frames()) (void)reader.GroundTruthAt(f.t_ns);
    (void)reader.OdometryBetween(reader.frames().front().t_ns, reader.frames().back().t_ns);
    (void)reader.PoseOdometryBetween(reader.frames().front().t_ns, reader.frames().back().t_ns);
    if (!reader.odometry().empty()) SB_FUZZ_CHECK(reader.robot().has_value());
    stereobench::fuzz::Rejected(("accepted, " + std::to_string(reader.frames().size()) +
                                 " frames, " + std::to_string(reader.odometry().size()) +
                                 " samples, " + std::to_string(reader.pose_odometry().size()) +
                                 " odometry poses, " + std::to_string(reader.groundtruth().size()) +
                                 " poses")
                                    .c_str());
  } catch (const stereobench::Error& e) {
    stereobench::fuzz::Rejected(e.what());
  }
}

}  // namespace

// A section that stands for a missing file, so that a later file can be present without it.
constexpr char kAbsent[] = "@absent";

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const char* kFiles[] = {"calib.yaml",       "robot.yaml",   "metadata.yaml",
                                 "frames.csv",       "odometry.csv", "groundtruth.csv",
                                 "odometry_pose.csv"};
  constexpr size_t kCount = sizeof(kFiles) / sizeof(kFiles[0]);
  size_t present = 0;
  const std::vector<std::string> sections =
      stereobench::fuzz::SplitSections(data, size, kCount, &present);
  const std::string& dir = SequenceDir();
  for (size_t i = 0; i < kCount; ++i) {
    const std::string path = dir + "/" + kFiles[i];
    if (i < present && sections[i] != kAbsent) {
      stereobench::fuzz::WriteFile(path, sections[i]);
    } else {
      std::filesystem::remove(path);
    }
  }
  sd::NativeReadOptions strict;
  strict.on_error = sd::OnError::kFail;
  strict.check_images = true;
  Read(dir, strict);
  sd::NativeReadOptions lenient;
  lenient.on_error = sd::OnError::kSkip;
  lenient.check_images = false;
  Read(dir, lenient);
  return 0;
}
