// `dataset export`: a native sequence in the KITTI odometry layout, the EuRoC ASL layout or a
// ROS 1 bag (dataset_convert.h says what goes where).
#include "number_text.h"
#include "stereobench/datasets/dataset_convert.h"
#include "stereobench/datasets/native_format.h"
#include "stereobench/datasets/rosbag_writer.h"
#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"

#include <opencv2/imgcodecs.hpp>

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace stereobench {
namespace datasets {
namespace {

namespace fs = std::filesystem;
using internal::ShortestExact;

// t_ns as seconds with nine decimals: exact text of the nanoseconds.
std::string Seconds(int64_t t_ns) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%" PRId64 ".%09" PRId64, t_ns / 1000000000, t_ns % 1000000000);
  return buf;
}

void MakeDirs(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(ErrorCode::kIo, dir.string() + ": cannot create: " + ec.message());
}

// The native PNG, copied as it is: the pixels a reader decodes are the native ones.
void CopyImage(const std::string& from, const fs::path& to) {
  WriteFileAtomic(to.string(), ReadFileOrThrow(from));
}

// The camera height when robot_from_cam is the forward-looking mounting at some height (what the
// kitti source and a bag without /tf_static assume), else nothing.
std::optional<double> ForwardLookingHeight(const Eigen::Isometry3d& robot_from_cam) {
  const double h = robot_from_cam.translation().z();
  const Eigen::Isometry3d expected = StereoCalibration::ForwardLookingRobotFromCam(h);
  if (expected.matrix() == robot_from_cam.matrix()) return h;
  return std::nullopt;
}

void NoteDroppedConvention(const NativeReader& reader, const std::string& format,
                           ExportStats* stats) {
  const TrajectoryConvention c =
      TrajectoryConventionFromMetadata(reader.metadata(), reader.dir() + "/metadata.yaml");
  if (c.frame != TrajectoryConvention().frame) {
    stats->notes.push_back("the sequence's trajectory convention (" + c.frame +
                           ") is not kept: the " + format +
                           " source writes trajectory files in its own");
  }
}

void NoteDroppedOdometry(const NativeReader& reader, const std::string& format,
                         ExportStats* stats) {
  if (!reader.pose_odometry().empty()) {
    stats->notes.push_back(std::to_string(reader.pose_odometry().size()) +
                           " odometry poses (odometry_pose.csv) dropped: the " + format +
                           " format has no odometry (--format rosbag keeps them as "
                           "nav_msgs/Odometry)");
  }
  if (reader.odometry().empty()) return;
  stats->notes.push_back(std::to_string(reader.odometry().size()) +
                         " wheel odometry samples dropped: the " + format +
                         " format has no wheel odometry (its source can simulate encoders from "
                         "the ground truth: simulate_encoders=true)");
}

// ---------------------------------------------------------------------------------------------

void ExportKitti(const NativeReader& reader, const fs::path& out, const std::string& final_dir,
                 ExportStats* stats) {
  const fs::path seq = out / "sequences" / "00";
  MakeDirs(seq / "image_0");
  MakeDirs(seq / "image_1");
  const PinholeStereo& r = reader.calibration().rectified;
  const double tx = RightProjectionTx(r.fx, r.baseline_m);
  auto p_row = [&r](const char* name, double p03) {
    return std::string(name) + " " + ShortestExact(r.fx) + " 0 " + ShortestExact(r.cx) + " " +
           ShortestExact(p03) + " 0 " + ShortestExact(r.fy) + " " + ShortestExact(r.cy) +
           " 0 0 0 1 0\n";
  };
  // P2 and P3 are KITTI's colour cameras; this pair is the only one, so they repeat P0 and P1.
  WriteFileAtomic((seq / "calib.txt").string(),
                  p_row("P0:", 0) + p_row("P1:", tx) + p_row("P2:", 0) + p_row("P3:", tx));
  std::string times;
  const auto& frames = reader.frames();
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].t_ns < 0) {
      throw Error(ErrorCode::kInput, reader.dir() +
                                         "/frames.csv:" + std::to_string(frames[i].line) +
                                         ": negative time: KITTI's times.txt starts at 0");
    }
    char name[32];
    std::snprintf(name, sizeof(name), "%06zu.png", i);
    CopyImage(reader.dir() + "/" + frames[i].left, seq / "image_0" / name);
    CopyImage(reader.dir() + "/" + frames[i].right, seq / "image_1" / name);
    times += Seconds(frames[i].t_ns) + "\n";
  }
  WriteFileAtomic((seq / "times.txt").string(), times);
  // The kitti source reads a time as a double of seconds: exact to the nanosecond below about
  // 4.5e6 s, not for epoch stamps (1.4e9 s: a double's step there is 238 ns).
  if (frames.back().t_ns > 4'000'000'000'000'000) {
    stats->notes.push_back(
        "times.txt holds epoch-like times: the kitti source reads them as doubles of seconds, "
        "which come back within 0.25 us, not to the nanosecond");
  }

  // poses/00.txt: camera 0 in the first camera 0's frame, one row per frame.
  const Eigen::Isometry3d robot_from_cam = reader.calibration().robot_from_cam;
  std::vector<Eigen::Isometry3d> world_from_cam;
  for (const NativeFrameEntry& f : frames) {
    const std::optional<Eigen::Isometry3d> gt = reader.GroundTruthAt(f.t_ns);
    if (!gt) break;
    world_from_cam.push_back(*gt * robot_from_cam);
  }
  if (!reader.groundtruth().empty() && world_from_cam.size() == frames.size()) {
    MakeDirs(out / "poses");
    const Eigen::Isometry3d cam0_from_world = world_from_cam.front().inverse();
    std::string poses;
    for (const Eigen::Isometry3d& p : world_from_cam) {
      const Eigen::Matrix4d m = (cam0_from_world * p).matrix();
      for (int k = 0; k < 12; ++k) poses += (k ? " " : "") + ShortestExact(m(k / 4, k % 4));
      poses += "\n";
    }
    WriteFileAtomic((out / "poses" / "00.txt").string(), poses);
  } else if (!reader.groundtruth().empty()) {
    stats->notes.push_back(
        "ground truth dropped: KITTI's poses file needs a pose for every frame, " +
        std::to_string(frames.size() - world_from_cam.size()) + " frames have none");
  }
  NoteDroppedOdometry(reader, "KITTI", stats);
  NoteDroppedConvention(reader, "kitti", stats);
  std::string spec = "kitti:" + (fs::path(final_dir) / "sequences" / "00").string();
  const std::optional<double> height = ForwardLookingHeight(robot_from_cam);
  if (height) {
    spec += "?camera_height_m=" + ShortestExact(*height);
  } else {
    stats->notes.push_back(
        "the camera mounting (robot_from_cam) is not forward-looking: KITTI has no place for it, "
        "the kitti source assumes a forward-looking camera at camera_height_m");
  }
  stats->spec = spec;
}

// ---------------------------------------------------------------------------------------------

std::string Matrix4Yaml(const Eigen::Isometry3d& pose) {
  std::string out = "T_BS:\n  cols: 4\n  rows: 4\n  data: [";
  for (int k = 0; k < 16; ++k) out += (k ? ", " : "") + ShortestExact(pose.matrix()(k / 4, k % 4));
  return out + "]\n";
}

void ExportEuroc(const NativeReader& reader, const fs::path& out, const std::string& final_dir,
                 ExportStats* stats) {
  const fs::path mav = out / "mav0";
  const PinholeStereo& r = reader.calibration().rectified;
  const auto& frames = reader.frames();
  // Body = the native robot frame; cam1 a baseline to the right of cam0 (rectified pair).
  const Eigen::Isometry3d body_from_cam0 = reader.calibration().robot_from_cam;
  Eigen::Isometry3d cam0_from_cam1 = Eigen::Isometry3d::Identity();
  cam0_from_cam1.translation() = Eigen::Vector3d(r.baseline_m, 0, 0);
  double rate_hz = 0;
  if (frames.size() > 1) {
    rate_hz = (frames.size() - 1) * 1e9 / double(frames.back().t_ns - frames.front().t_ns);
  }
  for (int cam = 0; cam < 2; ++cam) {
    const std::string name = "cam" + std::to_string(cam);
    MakeDirs(mav / name / "data");
    std::string yaml =
        "# Written by stereobench dataset export: the rectified camera of a native sequence\n"
        "# (zero distortion; T_BS: the native robot frame as the body).\n"
        "sensor_type: camera\ncomment: " +
        name + " of " + reader.dir() + "\n" +
        Matrix4Yaml(cam == 0 ? body_from_cam0 : body_from_cam0 * cam0_from_cam1) +
        "rate_hz: " + ShortestExact(rate_hz) + "\nresolution: [" + std::to_string(r.width) + ", " +
        std::to_string(r.height) + "]\ncamera_model: pinhole\nintrinsics: [" + ShortestExact(r.fx) +
        ", " + ShortestExact(r.fy) + ", " + ShortestExact(r.cx) + ", " + ShortestExact(r.cy) +
        "]\ndistortion_model: radial-tangential\ndistortion_coefficients: [0, 0, 0, 0]\n";
    WriteFileAtomic((mav / name / "sensor.yaml").string(), yaml);
    std::string csv = "#timestamp [ns],filename\n";
    for (const NativeFrameEntry& f : frames) {
      const std::string file = std::to_string(f.t_ns) + ".png";
      CopyImage(reader.dir() + "/" + (cam == 0 ? f.left : f.right), mav / name / "data" / file);
      csv += std::to_string(f.t_ns) + "," + file + "\n";
    }
    WriteFileAtomic((mav / name / "data.csv").string(), csv);
  }
  if (!reader.groundtruth().empty()) {
    const fs::path gt_dir = mav / "state_groundtruth_estimate0";
    MakeDirs(gt_dir);
    // Position and orientation only: the native format has no velocity or IMU biases, and zeros
    // there would be false values.
    std::string csv =
        "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
        "q_RS_z []\n";
    for (const TimedPose& p : reader.groundtruth()) {
      Eigen::Quaterniond q(p.pose.linear());
      q.normalize();
      const Eigen::Vector3d t = p.pose.translation();
      csv += std::to_string(p.t_ns);
      for (double v : {t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z()})
        csv += "," + ShortestExact(v);
      csv += "\n";
    }
    WriteFileAtomic((gt_dir / "data.csv").string(), csv);
  }
  NoteDroppedOdometry(reader, "EuRoC", stats);
  NoteDroppedConvention(reader, "euroc", stats);
  stats->spec = "euroc:" + (fs::path(final_dir) / "mav0").string();
}

// ---------------------------------------------------------------------------------------------

void ExportRosbag(const NativeReader& reader, const fs::path& out, const std::string& final_dir,
                  ExportStats* stats) {
  const PinholeStereo& r = reader.calibration().rectified;
  const double tx = RightProjectionTx(r.fx, r.baseline_m);
  Ros1BagWriter bag((out / "sequence.bag").string());
  const uint32_t tf = bag.AddConnection("/tf_static", RosTfMessageType(), true);
  const uint32_t info[2] = {bag.AddConnection("/stereo/left/camera_info", RosCameraInfoType()),
                            bag.AddConnection("/stereo/right/camera_info", RosCameraInfoType())};
  const uint32_t image[2] = {bag.AddConnection("/stereo/left/image_raw", RosImageType()),
                             bag.AddConnection("/stereo/right/image_raw", RosImageType())};
  const char* frame_id[2] = {"cam0", "cam1"};
  const bool has_odometry = !reader.odometry().empty();
  const bool has_gt = !reader.groundtruth().empty();
  const uint32_t ticks =
      has_odometry ? bag.AddConnection("/wheel_ticks", RosInt64MultiArrayType()) : 0;
  const uint32_t gt = has_gt ? bag.AddConnection("/groundtruth", RosPoseStampedType()) : 0;
  const bool has_pose_odometry = !reader.pose_odometry().empty();
  const uint32_t odom = has_pose_odometry ? bag.AddConnection("/odom", RosOdometryType()) : 0;
  const auto& frames = reader.frames();
  const auto& odometry = reader.odometry();
  const auto& pose_odometry = reader.pose_odometry();
  const auto& groundtruth = reader.groundtruth();
  for (const NativeFrameEntry& f : frames) {
    if (f.t_ns < 0) {
      throw Error(ErrorCode::kInput, reader.dir() + "/frames.csv:" + std::to_string(f.line) +
                                         ": negative time: a ROS 1 time starts at 0");
    }
  }
  const int64_t first_t = frames.front().t_ns;
  bag.Write(tf, first_t,
            SerializeTfMessage(first_t, "base_link", "cam0", reader.calibration().robot_from_cam));
  size_t next_odometry = 0, next_gt = 0, next_pose = 0;
  // Odometry and ground truth up to each frame go first, as a recorder would have received them.
  auto samples_upto = [&](int64_t t_ns) {
    while (next_odometry < odometry.size() && odometry[next_odometry].t_ns <= t_ns) {
      const WheelOdometrySample& s = odometry[next_odometry++];
      if (s.t_ns < 0) {
        throw Error(ErrorCode::kInput, reader.dir() +
                                           "/odometry.csv: negative time: a ROS 1 time starts "
                                           "at 0");
      }
      bag.Write(ticks, s.t_ns, SerializeInt64MultiArray({s.left_ticks, s.right_ticks}));
    }
    while (next_pose < pose_odometry.size() && pose_odometry[next_pose].t_ns <= t_ns) {
      const PoseOdometrySample& s = pose_odometry[next_pose++];
      if (s.t_ns < 0) {
        throw Error(ErrorCode::kInput, reader.dir() +
                                           "/odometry_pose.csv: negative time: a ROS 1 time "
                                           "starts at 0");
      }
      bag.Write(odom, s.t_ns, SerializeOdometry(s.t_ns, "odom", "base_link", s));
    }
    while (next_gt < groundtruth.size() && groundtruth[next_gt].t_ns <= t_ns) {
      const TimedPose& p = groundtruth[next_gt++];
      if (p.t_ns < 0) {
        throw Error(ErrorCode::kInput, reader.dir() +
                                           "/groundtruth.csv: negative time: a ROS 1 time "
                                           "starts at 0");
      }
      bag.Write(gt, p.t_ns, SerializePoseStamped(p.t_ns, "world", p.pose));
    }
  };
  cv::Mat left, right;
  for (size_t i = 0; i < frames.size(); ++i) {
    const int64_t t = frames[i].t_ns;
    samples_upto(t);
    reader.LoadImages(i, &left, &right);
    for (int side = 0; side < 2; ++side) {
      bag.Write(info[side], t, SerializeCameraInfo(t, frame_id[side], r, side == 0 ? 0.0 : tx));
      bag.Write(image[side], t, SerializeMono8Image(t, frame_id[side], side == 0 ? left : right));
    }
  }
  samples_upto(std::numeric_limits<int64_t>::max());
  bag.Close();
  if (reader.robot()) {
    WriteFileAtomic((out / "robot.yaml").string(), RobotToYaml(*reader.robot()));
  }
  if (has_pose_odometry) {
    int64_t without_twist = 0;
    for (const PoseOdometrySample& s : pose_odometry) without_twist += !s.has_twist;
    if (without_twist > 0) {
      stats->notes.push_back(std::to_string(without_twist) +
                             " odometry poses have no twist: /odom carries a zero twist with a "
                             "zero (unknown) covariance for them");
    }
  }
  NoteDroppedConvention(reader, "rosbag", stats);
  stats->spec = "rosbag:" + (fs::path(final_dir) / "sequence.bag").string();
}

}  // namespace

ExportFormat ParseExportFormat(const std::string& text) {
  if (text == "kitti") return ExportFormat::kKitti;
  if (text == "euroc") return ExportFormat::kEuroc;
  if (text == "rosbag") return ExportFormat::kRosbag;
  throw Error(ErrorCode::kConfig,
              "--format: expected one of kitti, euroc, rosbag, got '" + text + "'");
}

ExportStats ExportNative(const std::string& native_dir, ExportFormat format, const std::string& dir,
                         const std::string& final_dir) {
  const NativeReader reader(native_dir);
  ExportStats stats;
  stats.frames = static_cast<int64_t>(reader.frames().size());
  switch (format) {
    case ExportFormat::kKitti:
      ExportKitti(reader, dir, final_dir, &stats);
      break;
    case ExportFormat::kEuroc:
      ExportEuroc(reader, dir, final_dir, &stats);
      break;
    case ExportFormat::kRosbag:
      ExportRosbag(reader, dir, final_dir, &stats);
      break;
  }
  return stats;
}

}  // namespace datasets
}  // namespace stereobench
