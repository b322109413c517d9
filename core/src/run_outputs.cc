#include "stereobench/host/run_outputs.h"

#include "stereobench/host/atomic_file.h"
#include "stereobench/host/runner.h"
#include "stereobench/host/trajectory_io.h"
#include "stereobench/plugin.h"

#include <opencv2/core/version.hpp>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>
#include <thread>
#include <unistd.h>

#ifndef STEREOBENCH_VERSION
#define STEREOBENCH_VERSION "unknown"
#endif

namespace stereobench {
namespace {

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

}  // namespace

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

std::string FormatFramesCsv(const RunSummary& summary) {
  std::ostringstream os;
  os << "frame,t_ns,detected,tracked,replaced,matched";
  for (size_t s = 0; s < summary.stage_names.size(); ++s) {
    os << ",matched_" << s << "_" << summary.stage_names[s];
  }
  os << ",points,estimate_valid,estimate_rejected,estimate_used,estimate_inliers,estimate_fitness,"
        "vision_used,"
        "vision_rejected,fusion_fallback,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,decode_ms,wait_ms,"
        "detect_ms,track_ms,"
        "stereo_ms,estimate_"
        "ms,"
        "fusion_ms,total_ms\n";
  for (const FrameRecord& r : summary.records) {
    os << r.index << ',' << r.t_ns << ',' << r.detected << ',' << r.tracked << ',' << r.replaced
       << ',' << r.matched;
    for (size_t s = 0; s < summary.stage_names.size(); ++s) {
      os << ',' << (s < r.matched_by_stage.size() ? r.matched_by_stage[s] : 0);
    }
    os << ',' << r.points << ',' << (r.estimate_valid ? 1 : 0) << ','
       << (r.estimate_rejected ? 1 : 0) << ',' << r.estimate_used << ',' << r.estimate_inliers
       << ',' << (std::isfinite(r.estimate_fitness) ? Fixed(r.estimate_fitness, 6) : "nan") << ','
       << (r.vision_used ? 1 : 0) << ',' << (r.vision_rejected ? 1 : 0) << ','
       << (r.fusion_fallback ? 1 : 0) << ',' << Fixed(r.x_m, 6) << ',' << Fixed(r.y_m, 6) << ','
       << Fixed(r.z_m, 6) << ',' << Fixed(r.roll_rad, 6) << ',' << Fixed(r.pitch_rad, 6) << ','
       << Fixed(r.yaw_rad, 6) << ',' << Fixed(r.decode_ms, 3) << ',' << Fixed(r.wait_ms, 3) << ','
       << Fixed(r.detect_ms, 3) << ',' << Fixed(r.track_ms, 3) << ',' << Fixed(r.stereo_ms, 3)
       << ',' << Fixed(r.estimate_ms, 3) << ',' << Fixed(r.fusion_ms, 3) << ','
       << Fixed(r.total_ms, 3) << '\n';
  }
  return os.str();
}

void WriteRunFolder(const RunSummary& summary, const std::vector<MapPoint>& map,
                    const RunManifestInputs& inputs) {
  const std::string& dir = summary.out_dir;
  const std::vector<TimedPose> estimate = EstimateInFileFrame(summary);
  WriteFileAtomic(dir + "/trajectory.tum", FormatTum(estimate));
  WriteFileAtomic(dir + "/trajectory.kitti", FormatKitti(estimate));
  WriteFileAtomic(dir + "/trajectory_robot.tum", FormatTum(summary.estimate));
  if (!summary.groundtruth.empty()) {
    const std::vector<TimedPose> groundtruth = GroundtruthInFileFrame(summary);
    WriteFileAtomic(dir + "/groundtruth.tum", FormatTum(groundtruth));
    WriteFileAtomic(dir + "/groundtruth.kitti", FormatKitti(groundtruth));
    WriteFileAtomic(dir + "/groundtruth_robot.tum", FormatTum(summary.groundtruth));
  }
  WriteFileAtomic(dir + "/frames.csv", FormatFramesCsv(summary));
  {
    std::ostringstream os;
    os << "x_m,y_m,z_m,origin,frame\n";
    for (const MapPoint& p : map) {
      os << Fixed(p.world.x(), 4) << ',' << Fixed(p.world.y(), 4) << ',' << Fixed(p.world.z(), 4)
         << ',' << p.origin << ',' << p.frame << '\n';
    }
    WriteFileAtomic(dir + "/map_points.csv", os.str());
  }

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
  y << YAML::Key << "files" << YAML::Value << YAML::Flow << YAML::BeginSeq << "trajectory.tum"
    << "trajectory.kitti"
    << "trajectory_robot.tum"
    << "frames.csv"
    << "map_points.csv";
  if (!summary.groundtruth.empty()) {
    y << "groundtruth.tum"
      << "groundtruth.kitti"
      << "groundtruth_robot.tum";
  }
  y << YAML::EndSeq;
  // Which frame each file is in.
  const std::string file_frame = summary.convention.frame + ": " + summary.convention.description;
  const std::string robot_frame =
      "robot: world_from_robot (x forward, y left, z up), the world at the first frame's robot";
  y << YAML::Key << "file_frames" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "trajectory.tum" << YAML::Value << file_frame;
  y << YAML::Key << "trajectory.kitti" << YAML::Value << file_frame;
  y << YAML::Key << "trajectory_robot.tum" << YAML::Value << robot_frame;
  if (!summary.groundtruth.empty()) {
    y << YAML::Key << "groundtruth.tum" << YAML::Value << file_frame;
    y << YAML::Key << "groundtruth.kitti" << YAML::Value << file_frame;
    y << YAML::Key << "groundtruth_robot.tum" << YAML::Value << robot_frame;
  }
  y << YAML::Key << "frames.csv" << YAML::Value << robot_frame;
  y << YAML::Key << "map_points.csv" << YAML::Value << "robot world (as trajectory_robot.tum)";
  y << YAML::EndMap;
  y << YAML::EndMap;
  y << YAML::EndMap;
  WriteFileAtomic(dir + "/manifest.yaml", std::string(y.c_str()) + "\n");
}

}  // namespace stereobench
