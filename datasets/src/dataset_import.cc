// `dataset import`: a source's frames into the native format; and the atomic output folder that
// import and export share.
#include "stereobench/datasets/dataset_convert.h"
#include "stereobench/datasets/native_format.h"
#include "stereobench/error.h"

#include <exception>
#include <filesystem>
#include <functional>
#include <string>
#include <system_error>
#include <unistd.h>

namespace stereobench {
namespace datasets {
namespace {

namespace fs = std::filesystem;

}  // namespace

void WriteFolderAtomically(const std::string& dir, bool force,
                           const std::function<void(const std::string& tmp)>& write) {
  fs::path target(dir);
  if (target.filename().empty()) target = target.parent_path();  // trailing '/'
  std::error_code ec;
  const bool exists = fs::exists(target, ec);
  if (exists && !fs::is_directory(target, ec)) {
    throw Error(ErrorCode::kConfig, dir + ": exists and is not a folder: choose another --out");
  }
  const bool empty = exists && fs::is_empty(target, ec);
  if (exists && !empty && !force) {
    throw Error(ErrorCode::kConfig, dir +
                                        ": exists and is not empty: choose a new or empty "
                                        "folder, or pass --force to replace it");
  }
  fs::path parent = target.parent_path();
  if (parent.empty()) parent = ".";
  fs::create_directories(parent, ec);
  if (ec) throw Error(ErrorCode::kIo, parent.string() + ": cannot create: " + ec.message());
  const std::string pid = std::to_string(::getpid());
  const fs::path tmp = parent / ("." + target.filename().string() + ".partial-" + pid);
  const fs::path aside = parent / ("." + target.filename().string() + ".replaced-" + pid);
  fs::remove_all(tmp, ec);
  fs::create_directory(tmp, ec);
  if (ec) throw Error(ErrorCode::kIo, tmp.string() + ": cannot create: " + ec.message());
  try {
    write(tmp.string());
    if (exists && !empty) {
      fs::rename(target, aside, ec);
      if (ec) throw Error(ErrorCode::kIo, dir + ": cannot move aside: " + ec.message());
    }
    fs::rename(tmp, target, ec);  // replaces an empty folder
    if (ec) {
      std::error_code ignored;
      if (exists && !empty) fs::rename(aside, target, ignored);
      throw Error(ErrorCode::kIo, tmp.string() + ": cannot rename to " + dir + ": " + ec.message());
    }
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(tmp, ignored);
    throw;
  }
  if (exists && !empty) fs::remove_all(aside, ec);
}

ImportStats ImportToNative(Source* source, const std::string& dir, const ImportOptions& options) {
  const SequenceInfo info = source->Info();  // a copy: the source may change its own later
  NativeMetadata metadata;
  metadata.fields = {
      {"generator", "stereobench dataset import"},
      {"name", info.name},
      {"source_spec", options.spec},
      {"odometry_simulated", info.odometry_simulated ? "true" : "false"},
      {"odometry_note", info.odometry_note},
      {"odometry", info.robot ? (info.odometry_simulated ? "wheel ticks, simulated by the source"
                                                         : "wheel ticks from the source")
                   : info.has_pose_odometry ? "odometry poses from the source (odometry_pose.csv)"
                                            : "none"},
  };
  TrajectoryConventionToMetadata(info.trajectory, &metadata);
  for (const auto& [key, value] : info.metadata) metadata.parameters.emplace_back(key, value);

  NativeWriterOptions writer_options;
  writer_options.groundtruth_full_precision = true;
  NativeWriter writer(dir, info.calibration, info.robot, metadata, writer_options);
  ImportStats stats;
  bool depth_dropped = false;
  SourceFrame frame;
  while (options.max_frames < 0 || stats.frames < options.max_frames) {
    if (!source->Next(&frame)) break;
    for (const WheelOdometrySample& s : frame.odometry) {
      if (!info.robot) {
        throw Error(ErrorCode::kInput, "frame " + std::to_string(frame.frame.index) +
                                           ": the source gives wheel ticks but no robot model");
      }
      writer.AppendOdometry(s);
      ++stats.odometry_samples;
    }
    for (const PoseOdometrySample& s : frame.pose_odometry) {
      writer.AppendPoseOdometry(s);
      ++stats.pose_odometry_samples;
    }
    if (frame.world_from_robot_gt) {
      writer.AppendGroundTruth({frame.frame.t_ns, *frame.world_from_robot_gt});
      ++stats.groundtruth_poses;
    }
    if (!frame.left_depth_gt.empty()) depth_dropped = true;
    writer.AppendFrame(frame.frame.t_ns, frame.frame.left, frame.frame.right);
    ++stats.frames;
  }
  writer.Close();
  if (stats.frames == 0) {
    throw Error(ErrorCode::kInput, options.spec + ": the source gave no frame: nothing to import");
  }
  if (depth_dropped) {
    stats.notes.push_back(
        "the per-pixel depth truth of the synthetic world is not kept (the native format has "
        "none): a run on the import writes no feature_truth.csv");
  }
  if (stats.pose_odometry_samples > 0) {
    stats.notes.push_back(std::to_string(stats.pose_odometry_samples) +
                          " odometry poses written to odometry_pose.csv");
  }
  for (const std::string& s : source->Skipped())
    stats.notes.push_back("skipped by the source: " + s);
  return stats;
}

}  // namespace datasets
}  // namespace stereobench
