// The files of a run folder, written atomically (temporary name, then rename).
#ifndef STEREOBENCH_HOST_RUN_OUTPUTS_H_
#define STEREOBENCH_HOST_RUN_OUTPUTS_H_

#include "stereobench/host/dataset_spec.h"
#include "stereobench/host/pipeline_config.h"
#include "stereobench/host/run_record.h"
#include "stereobench/interfaces.h"

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace stereobench {

// One exported feature-map point in the world frame (map_points.csv).
struct MapPoint {
  Eigen::Vector3d world;
  const char* origin;  // "stereo_matched", "block_matched", "tracked", "detected"
  int64_t frame;
};

struct PluginRecord {
  std::string stage, name, version, path, fingerprint;
};

// A file written into the run folder by RunManifestInputs::before_manifest, with the frame it is
// in (manifest.yaml's result.file_frames).
struct ExtraRunFile {
  std::string name;   // "map.ply"
  std::string frame;  // "robot world (as map_points.csv)"
};

struct RunManifestInputs {
  const PipelineConfig* pipeline = nullptr;
  const DatasetSpec* dataset = nullptr;
  const SequenceInfo* info = nullptr;
  std::string command_line;
  std::string git_revision;
  std::vector<PluginRecord> plugins;
  std::vector<std::string> skipped;  // frames dropped by the source, with reasons
  std::string faults = "none";       // injected faults and their counts
  // Called once every other file is written, just before manifest.yaml, with the folder and the
  // number of map points (`stereobench run` exports map.ply and map.pcd here); returns the files
  // it wrote, which the manifest lists. When it throws, no manifest is written. May be empty.
  std::function<std::vector<ExtraRunFile>(const std::string& dir, size_t map_points)>
      before_manifest;
};

// The files a run owns in its folder, manifest.yaml first: what WriteRunFolder writes and the map
// that `stereobench run` exports beside them (map.ply, map.pcd).
const std::vector<std::string>& RunFolderFiles();
// True for one of RunFolderFiles() and for a temporary of one ("<name>.tmp.<anything>", what a
// killed writer leaves).
bool IsRunFolderFile(const std::string& file_name);
// Removes from `dir` manifest.yaml first (so that the folder never reads as a complete run
// meanwhile), then every other file of RunFolderFiles() and the stale temporaries of them;
// nothing else. A missing `dir` is fine. Throws Error(kIo) naming a file that cannot be removed.
void RemoveRunFolderFiles(const std::string& dir);

// Removes the previous run's files from summary.out_dir (RemoveRunFolderFiles), then writes
// trajectory.tum and trajectory.kitti (in the frame of the dataset's ground truth,
// summary.convention), groundtruth.tum and groundtruth.kitti (the same frame, when known),
// trajectory_robot.tum and groundtruth_robot.tum (world_from_robot, both starting at the identity:
// what the reports and renders use), frames.csv, map_points.csv (the robot world), what
// inputs.before_manifest writes and, last, manifest.yaml (which says which frame each file is in)
// into summary.out_dir. The manifest is written last so that its presence marks a complete run.
void WriteRunFolder(const RunSummary& summary, const std::vector<MapPoint>& map,
                    const RunManifestInputs& inputs);

// The estimate (world_from_robot) in the files' frame: A * world_from_robot * robot_from_body,
// with A making it coincide with the ground truth at the first frame that has one (convention
// groundtruth_world), else making its first pose the identity.
std::vector<TimedPose> EstimateInFileFrame(const RunSummary& summary);
// The ground truth in the same frame (empty without ground truth).
std::vector<TimedPose> GroundtruthInFileFrame(const RunSummary& summary);

// "model name" of the first CPU in /proc/cpuinfo and the number of online CPUs.
std::string CpuDescription();

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_RUN_OUTPUTS_H_
