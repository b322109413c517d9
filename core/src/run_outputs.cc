#include "stereobench/host/run_outputs.h"

#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"
#include "stereobench/host/run_metrics.h"
#include "stereobench/host/trajectory_io.h"
#include "stereobench/plugin.h"
#include "strings.h"
#include "yaml_diagnostics.h"

#include <opencv2/core/version.hpp>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <unistd.h>

#ifndef STEREOBENCH_VERSION
#define STEREOBENCH_VERSION "unknown"
#endif

namespace stereobench {
namespace {

using internal::Fixed;

namespace fs = std::filesystem;

// The names of a run folder's files: the writer below, the manifest's file list and
// RunFolderFiles() (the cleanup before a run, `run --out`'s check of the folder) use these.
constexpr char kManifest[] = "manifest.yaml";
constexpr char kTrajectoryTum[] = "trajectory.tum";
constexpr char kTrajectoryKitti[] = "trajectory.kitti";
constexpr char kTrajectoryRobot[] = "trajectory_robot.tum";
constexpr char kGroundtruthTum[] = "groundtruth.tum";
constexpr char kGroundtruthKitti[] = "groundtruth.kitti";
constexpr char kGroundtruthRobot[] = "groundtruth_robot.tum";
constexpr const char* kFramesCsv = kFramesCsvFile;
constexpr char kMapPointsCsv[] = "map_points.csv";
constexpr char kEstimatorMapCsv[] = "estimator_map.csv";
// Only when the source knows the true depth (RunSummary::feature_truth).
constexpr const char* kFeatureTruthCsv = kFeatureTruthCsvFile;
// Exported by `stereobench run` through RunManifestInputs::before_manifest (the viewer's PCL).
constexpr char kMapPly[] = "map.ply";
constexpr char kMapPcd[] = "map.pcd";
// Every figure `eval` gives for the files above, the counts and timings (run_metrics.h).
constexpr const char* kMetricsJson = kRunMetricsFile;

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

}  // namespace

const std::vector<std::string>& RunFolderFiles() {
  static const std::vector<std::string> files = {
      kManifest,         kTrajectoryTum,    kTrajectoryKitti, kTrajectoryRobot, kGroundtruthTum,
      kGroundtruthKitti, kGroundtruthRobot, kFramesCsv,       kMapPointsCsv,    kMapPly,
      kMapPcd,           kFeatureTruthCsv,  kMetricsJson,     kEstimatorMapCsv};
  return files;
}

bool IsRunFolderFile(const std::string& file_name) {
  for (const std::string& f : RunFolderFiles()) {
    if (file_name == f) return true;
    // WriteFileAtomic's and the map export's "<name>.tmp.<pid>".
    const std::string tmp = f + ".tmp.";
    if (file_name.size() > tmp.size() && file_name.compare(0, tmp.size(), tmp) == 0) return true;
  }
  return false;
}

void RemoveRunFolderFiles(const std::string& dir) {
  const auto remove = [&](const fs::path& path) {
    if (::unlink(path.c_str()) != 0 && errno != ENOENT) {
      throw Error(ErrorCode::kIo, path.string() + ": cannot remove the previous run's file: " +
                                      std::strerror(errno));
    }
  };
  // The manifest first: from here on the folder does not read as a complete run.
  remove(fs::path(dir) / kManifest);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  std::vector<fs::path> owned;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code type_ec;
    if (IsRunFolderFile(it->path().filename().string()) && !it->is_directory(type_ec)) {
      owned.push_back(it->path());
    }
  }
  if (ec) throw Error(ErrorCode::kIo, dir + ": cannot list the folder: " + ec.message());
  for (const fs::path& path : owned) remove(path);
}

std::string CpuDescription() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  std::string model = "unknown";
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const size_t colon = line.find(':');
      if (colon != std::string::npos) model = line.substr(colon + 2);
      break;
    }
  }
  return model + " (" + std::to_string(std::thread::hardware_concurrency()) + " CPUs)";
}

namespace {

// The files' world from the robot world of the estimate and of the re-based ground truth.
struct FileFrameMaps {
  Eigen::Isometry3d est_world = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d gt_world = Eigen::Isometry3d::Identity();
};

FileFrameMaps FileFrame(const RunSummary& summary) {
  const TrajectoryConvention& c = summary.convention;
  FileFrameMaps m;
  if (c.groundtruth_world && summary.groundtruth_anchor &&
      summary.groundtruth_anchor_index < summary.estimate.size()) {
    m.gt_world = c.file_world_from_source_world * *summary.groundtruth_anchor;
    m.est_world = m.gt_world * summary.estimate[summary.groundtruth_anchor_index].pose.inverse();
  } else {
    m.gt_world = m.est_world = c.robot_from_body.inverse();
  }
  return m;
}

std::vector<TimedPose> Mapped(const std::vector<TimedPose>& in, const Eigen::Isometry3d& world,
                              const Eigen::Isometry3d& robot_from_body) {
  std::vector<TimedPose> out;
  out.reserve(in.size());
  for (const TimedPose& p : in) out.push_back({p.t_ns, world * p.pose * robot_from_body});
  return out;
}

}  // namespace

std::vector<TimedPose> EstimateInFileFrame(const RunSummary& summary) {
  return Mapped(summary.estimate, FileFrame(summary).est_world, summary.convention.robot_from_body);
}

std::vector<TimedPose> GroundtruthInFileFrame(const RunSummary& summary) {
  return Mapped(summary.groundtruth, FileFrame(summary).gt_world,
                summary.convention.robot_from_body);
}

void WriteRunFolder(const RunSummary& summary, const std::vector<MapPoint>& map,
                    const RunManifestInputs& inputs) {
  const std::string& dir = summary.out_dir;
  const auto path = [&dir](const char* name) { return dir + "/" + name; };
  // Nothing of a previous run in this folder may stay beside this one's files: its manifest goes
  // first, then every file a run writes (a run without ground truth after one with it, a run
  // without a map after one with it), then the temporaries of a killed writer.
  RemoveRunFolderFiles(dir);
  const std::vector<TimedPose> estimate = EstimateInFileFrame(summary);
  WriteFileAtomic(path(kTrajectoryTum), FormatTum(estimate));
  WriteFileAtomic(path(kTrajectoryKitti), FormatKitti(estimate));
  WriteFileAtomic(path(kTrajectoryRobot), FormatTum(summary.estimate));
  if (!summary.groundtruth.empty()) {
    const std::vector<TimedPose> groundtruth = GroundtruthInFileFrame(summary);
    WriteFileAtomic(path(kGroundtruthTum), FormatTum(groundtruth));
    WriteFileAtomic(path(kGroundtruthKitti), FormatKitti(groundtruth));
    WriteFileAtomic(path(kGroundtruthRobot), FormatTum(summary.groundtruth));
  }
  WriteFileAtomic(path(kFramesCsv), FormatFramesCsv(summary));
  {
    std::ostringstream os;
    os << "x_m,y_m,z_m,origin,frame\n";
    for (const MapPoint& p : map) {
      os << Fixed(p.world.x(), 4) << ',' << Fixed(p.world.y(), 4) << ',' << Fixed(p.world.z(), 4)
         << ',' << p.origin << ',' << p.frame << '\n';
    }
    WriteFileAtomic(path(kMapPointsCsv), os.str());
  }
  if (!summary.estimator_map.empty()) {
    std::ostringstream os;
    os << "x_m,y_m,z_m\n";
    for (const Eigen::Vector3d& p : summary.estimator_map) {
      os << Fixed(p.x(), 4) << ',' << Fixed(p.y(), 4) << ',' << Fixed(p.z(), 4) << '\n';
    }
    WriteFileAtomic(path(kEstimatorMapCsv), os.str());
  }
  if (!summary.feature_truth.empty()) {
    WriteFileAtomic(path(kFeatureTruthCsv), FormatFeatureTruthCsv(summary));
  }
  // Computed from the files just written, so that it holds what `eval` gives on them.
  WriteFileAtomic(path(kMetricsJson), ComputeRunMetricsJson(dir));
  // What the caller writes beside them (the map export) comes before the manifest too.
  const std::vector<ExtraRunFile> extra = inputs.before_manifest
                                              ? inputs.before_manifest(dir, map.size())
                                              : std::vector<ExtraRunFile>{};

  YAML::Emitter y;
  y << YAML::BeginMap;
  y << YAML::Key << "stereobench" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "version" << YAML::Value << STEREOBENCH_VERSION;
  y << YAML::Key << "git_revision" << YAML::Value << inputs.git_revision;
  y << YAML::Key << "build_fingerprint" << YAML::Value << HostBuildFingerprint();
  y << YAML::Key << "opencv" << YAML::Value << CV_VERSION;
  y << YAML::Key << "eigen" << YAML::Value
    << (std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
        std::to_string(EIGEN_MINOR_VERSION));
  y << YAML::EndMap;
  y << YAML::Key << "command_line" << YAML::Value << inputs.command_line;
  y << YAML::Key << "started_utc" << YAML::Value << UtcNow();
  y << YAML::Key << "cpu" << YAML::Value << CpuDescription();
  y << YAML::Key << "pipeline_file" << YAML::Value << inputs.pipeline->file;
  y << YAML::Key << "pipeline" << YAML::Value << YAML::Load(PipelineToYaml(*inputs.pipeline));
  y << YAML::Key << "plugins" << YAML::Value << YAML::BeginSeq;
  for (const PluginRecord& p : inputs.plugins) {
    y << YAML::BeginMap << YAML::Key << "stage" << YAML::Value << p.stage << YAML::Key << "name"
      << YAML::Value << p.name << YAML::Key << "version" << YAML::Value << p.version << YAML::Key
      << "path" << YAML::Value << p.path << YAML::Key << "fingerprint" << YAML::Value
      << p.fingerprint << YAML::EndMap;
  }
  y << YAML::EndSeq;
  y << YAML::Key << "dataset" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "spec" << YAML::Value << CanonicalDatasetSpec(*inputs.dataset);
  y << YAML::Key << "source" << YAML::Value << inputs.dataset->source_plugin;
  y << YAML::Key << "location" << YAML::Value << inputs.dataset->location;
  y << YAML::Key << "name" << YAML::Value << inputs.info->name;
  y << YAML::Key << "source_parameters" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, v] : inputs.dataset->params.values()) {
    y << YAML::Key << k << YAML::Value << FormatParamValue(v);
  }
  y << YAML::EndMap;
  y << YAML::Key << "has_groundtruth" << YAML::Value << inputs.info->has_groundtruth;
  y << YAML::Key << "odometry" << YAML::Value
    << (!inputs.info->robot ? "none"
                            : (inputs.info->odometry_simulated ? "simulated" : "measured"));
  if (inputs.info->odometry_simulated) {
    y << YAML::Key << "odometry_note" << YAML::Value << inputs.info->odometry_note;
  }
  y << YAML::Key << "metadata" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, v] : inputs.info->metadata) y << YAML::Key << k << YAML::Value << v;
  y << YAML::EndMap;
  y << YAML::Key << "injected_faults" << YAML::Value << inputs.faults;
  y << YAML::Key << "skipped_frames" << YAML::Value << YAML::BeginSeq;
  for (const std::string& s : inputs.skipped) y << s;
  y << YAML::EndSeq;
  y << YAML::EndMap;
  y << YAML::Key << "result" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "frames" << YAML::Value << summary.frames;
  y << YAML::Key << "wall_s" << YAML::Value << summary.wall_s;
  y << YAML::Key << "fps" << YAML::Value << summary.fps;
  y << YAML::Key << "peak_rss_kb" << YAML::Value << summary.peak_rss_kb;
  y << YAML::Key << "map_points" << YAML::Value << map.size();
  y << YAML::Key << "motion_prior" << YAML::Value << summary.motion_prior;
  y << YAML::Key << "files" << YAML::Value << YAML::Flow << YAML::BeginSeq << kTrajectoryTum
    << kTrajectoryKitti << kTrajectoryRobot << kFramesCsv << kMapPointsCsv << kMetricsJson;
  if (!summary.groundtruth.empty()) y << kGroundtruthTum << kGroundtruthKitti << kGroundtruthRobot;
  if (!summary.feature_truth.empty()) y << kFeatureTruthCsv;
  if (!summary.estimator_map.empty()) y << kEstimatorMapCsv;
  for (const ExtraRunFile& f : extra) y << f.name;
  y << YAML::EndSeq;
  // Which frame each file is in.
  const std::string file_frame = summary.convention.frame + ": " + summary.convention.description;
  const std::string robot_frame =
      "robot: world_from_robot (x forward, y left, z up), the world at the first frame's robot";
  y << YAML::Key << "file_frames" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << kTrajectoryTum << YAML::Value << file_frame;
  y << YAML::Key << kTrajectoryKitti << YAML::Value << file_frame;
  y << YAML::Key << kTrajectoryRobot << YAML::Value << robot_frame;
  if (!summary.groundtruth.empty()) {
    y << YAML::Key << kGroundtruthTum << YAML::Value << file_frame;
    y << YAML::Key << kGroundtruthKitti << YAML::Value << file_frame;
    y << YAML::Key << kGroundtruthRobot << YAML::Value << robot_frame;
  }
  y << YAML::Key << kFramesCsv << YAML::Value << robot_frame;
  y << YAML::Key << kMapPointsCsv << YAML::Value << "robot world (as trajectory_robot.tum)";
  if (!summary.estimator_map.empty()) {
    y << YAML::Key << kEstimatorMapCsv << YAML::Value
      << "robot world (as trajectory_robot.tum): the estimator's own map (Estimator::MapPoints) "
         "at the end of the run";
  }
  y << YAML::Key << kMetricsJson << YAML::Value
    << "ATE, RPE, KITTI drift on trajectory.tum and groundtruth.tum; per-axis errors on the robot "
       "files";
  if (!summary.feature_truth.empty()) {
    y << YAML::Key << kFeatureTruthCsv << YAML::Value
      << "robot frame of each row's frame (x forward, y left, z up): measured (x_m..z_m) and the "
         "source's ground-truth depth at the feature's left pixel (true_x_m..true_z_m)";
  }
  for (const ExtraRunFile& f : extra) y << YAML::Key << f.name << YAML::Value << f.frame;
  y << YAML::EndMap;
  y << YAML::EndMap;
  y << YAML::EndMap;
  // Free text (description, command line, paths, metadata) as valid UTF-8.
  WriteFileAtomic(path(kManifest), internal::ValidUtf8(y.c_str()) + "\n");
}

}  // namespace stereobench
