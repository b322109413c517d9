// EuRoC MAV sequences (Burri et al., IJRR 2016) in the ASL layout; the location is PATH/mav0:
//
//   cam0/data.csv, cam0/data/<t_ns>.png    left camera, raw (distorted) 8-bit gray
//   cam0/sensor.yaml                        T_BS (body_from_sensor), resolution, intrinsics
//                                           [fu fv cu cv], radial-tangential distortion
//   cam1/...                                right camera, the same
//   state_groundtruth_estimate0/data.csv    optional: world_from_body (body = IMU), 200 Hz
//
// The pair is rectified with cv::stereoRectify (alpha 0: only valid pixels; datasets'
// StereoRectifier) and the remap tables are computed once at Open; each frame costs two PNG
// decodes and two cv::remap calls, on two threads. Ground truth
// is interpolated to the frame times and expressed for a robot frame attached to the rectified
// left camera (robot_from_cam = ForwardLookingRobotFromCam(0)), the world chosen so that the first
// frame inside the ground truth's time span is the identity.
#include "plugins/common/source_files.h"
#include "stereobench/datasets/file_sequence.h"
#include "stereobench/datasets/rectification.h"
#include "stereobench/datasets/simulated_encoders.h"
#include "stereobench/error.h"
#include "stereobench/plugin.h"
#include "stereobench/text_table.h"
#include "stereobench/yaml_reader.h"

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace stereobench {
namespace {

namespace fs = std::filesystem;

const StereobenchParamSpec kParams[] = {
    EnumParam("on_error", "fail", "fail,skip",
              "bad frame (missing/unreadable image, bad or unpaired data.csv row): fail the run, "
              "or skip the frame and report it"),
    STEREOBENCH_SIMULATED_ENCODER_PARAMS(0.05, 0.3),
};

// ---------------------------------------------------------------------------------------------
// sensor.yaml

struct CameraSensor {
  Eigen::Isometry3d body_from_cam = Eigen::Isometry3d::Identity();
  RawCamera camera;
};

// A sensor.yaml through core's YamlReader (every problem of the file, each with its line), with
// the EuRoC-specific checks on top.
class SensorYaml {
 public:
  explicit SensorYaml(const std::string& path) : yaml_(path, Load(path)) {
    yaml_.ThrowIfErrors();  // not YAML, or not a mapping: nothing else to check
  }

  YamlReader& reader() { return yaml_; }
  const YamlNode& root() const { return yaml_.root(); }

  const YamlNode& Need(const YamlNode& map, const std::string& key, const std::string& what) {
    return yaml_.Need(map, key, what);
  }
  const YamlNode& Need(const std::string& key, const std::string& what) {
    return yaml_.Need(yaml_.root(), key, what);
  }

  // The scalar text of a top-level key; "" (reported) when it is not one.
  std::string Text(const std::string& key, const std::string& what) {
    const YamlNode& node = Need(key, what);
    if (node.IsScalar()) return node.scalar;
    if (node.line > 0) yaml_.Report(node, key + ": expected " + what);
    return "";
  }

  // A flow or block sequence of exactly `count` numbers; empty (reported) otherwise.
  std::vector<double> Numbers(const YamlNode& node, const std::string& key, size_t count,
                              const std::string& what) {
    if (node.IsNull() && node.line == 0) return {};  // a missing key, reported by Need
    if (!node.IsSequence() || node.items.size() != count) {
      yaml_.Report(node, key + ": expected " + what + ", got " +
                             (node.IsSequence() ? std::to_string(node.items.size()) + " values"
                                                : std::string("no list")));
      return {};
    }
    const size_t before = yaml_.errors().size();
    std::vector<double> out;
    for (const YamlNode& v : node.items) out.push_back(yaml_.Number(v, key));
    if (yaml_.errors().size() != before) return {};
    return out;
  }

 private:
  static std::string Load(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(ErrorCode::kInput, path + ": cannot open (missing or unreadable)");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // OpenCV writes "%YAML:1.0", which is not a YAML directive yaml-cpp accepts; blank it out and
    // keep the line count so that marks still point at the right lines.
    if (text.rfind("%YAML:", 0) == 0) text.replace(0, text.find('\n'), "");
    return text;
  }

  YamlReader yaml_;
};

CameraSensor ReadCameraSensor(const std::string& path) {
  SensorYaml yaml(path);
  YamlReader& r = yaml.reader();
  CameraSensor out;

  const YamlNode& t_bs = yaml.Need("T_BS", "the 4x4 body_from_sensor matrix {rows, cols, data}");
  if (t_bs.IsMap()) {
    const YamlNode& data = yaml.Need(t_bs, "data", "T_BS.data: 16 numbers, row-major");
    for (const char* dim : {"rows", "cols"}) {
      const YamlNode& n = yaml.Need(t_bs, dim, std::string("T_BS.") + dim + ": 4");
      if (n.line > 0 && (!n.IsScalar() || n.scalar != "4")) {
        r.Report(n, std::string("T_BS.") + dim + ": expected 4, got '" +
                        (n.IsScalar() ? n.scalar : "a list") + "'");
      }
    }
    const std::vector<double> m =
        yaml.Numbers(data, "T_BS.data", 16, "16 numbers (4x4, row-major)");
    if (m.size() == 16) {
      Eigen::Matrix4d t;
      for (int i = 0; i < 16; ++i) t(i / 4, i % 4) = m[i];
      const Eigen::Matrix3d rot = t.topLeftCorner<3, 3>();
      if (!(rot.transpose() * rot).isApprox(Eigen::Matrix3d::Identity(), 1e-4) ||
          !t.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-9)) {
        r.Report(data,
                 "T_BS.data: not a rigid transform (rotation not orthonormal or last row not 0 0 "
                 "0 1)");
      } else {
        out.body_from_cam.linear() = Eigen::Quaterniond(rot).normalized().toRotationMatrix();
        out.body_from_cam.translation() = t.topRightCorner<3, 1>();
      }
    }
  } else if (t_bs.line > 0) {
    r.Report(t_bs, "expected a mapping holding 'data' (T_BS.data: 16 numbers, row-major)");
  }

  const std::string model = yaml.Text("camera_model", "pinhole");
  if (!model.empty() && model != "pinhole") {
    r.Report(*yaml.root().Find("camera_model"),
             "camera_model: only 'pinhole' is supported, got '" + model + "'");
  }
  const YamlNode& res_node = yaml.Need("resolution", "[width, height] in pixels");
  const std::vector<double> res = yaml.Numbers(res_node, "resolution", 2, "[width, height]");
  if (res.size() == 2) {
    if (!(res[0] >= 1) || !(res[1] >= 1) || !(res[0] <= 16384) || !(res[1] <= 16384) ||
        res[0] != std::floor(res[0]) || res[1] != std::floor(res[1])) {
      r.Report(res_node, "resolution: expected two integers from 1 to 16384");
    } else {
      out.camera.width = static_cast<int>(res[0]);
      out.camera.height = static_cast<int>(res[1]);
    }
  }

  const YamlNode& k_node = yaml.Need("intrinsics", "[fu, fv, cu, cv] in pixels");
  const std::vector<double> k = yaml.Numbers(k_node, "intrinsics", 4, "[fu, fv, cu, cv]");
  if (k.size() == 4) {
    if (!(k[0] > 0) || !(k[1] > 0)) {
      r.Report(k_node, "intrinsics: focal lengths fu = " + std::to_string(k[0]) +
                           ", fv = " + std::to_string(k[1]) + ", both must be > 0");
    }
    out.camera.K = cv::Matx33d(k[0], 0, k[2], 0, k[1], k[3], 0, 0, 1);
  }

  const std::string distortion = yaml.Text("distortion_model", "radial-tangential");
  if (!distortion.empty() && distortion != "radial-tangential") {
    r.Report(*yaml.root().Find("distortion_model"),
             "distortion_model: only 'radial-tangential' is supported, got '" + distortion + "'");
  }
  const YamlNode& d_node = yaml.Need("distortion_coefficients", "[k1, k2, p1, p2]");
  const size_t nd = d_node.IsSequence() && d_node.items.size() == 5 ? 5 : 4;
  out.camera.D = yaml.Numbers(d_node, "distortion_coefficients", nd, "[k1, k2, p1, p2] or 5");
  r.ThrowIfErrors();
  return out;
}

// ---------------------------------------------------------------------------------------------
// data.csv

struct CsvImage {
  int64_t t_ns = 0;
  int line = 0;
  std::string path;
};

class EurocSource : public Source {
 public:
  EurocSource(const ParamValues& params, const HostServices& host)
      : host_(host),
        sequence_("euroc", params.GetString("on_error") == "skip", host),
        simulate_encoders_(params.GetBool("simulate_encoders")),
        encoder_options_(SimulatedEncoderOptionsFromParams(params)) {}

  void Open(const std::string& location) override;
  const SequenceInfo& Info() const override { return info_; }
  bool Next(SourceFrame* out) override;
  std::vector<std::string> Skipped() const override { return sequence_.skipped(); }

 private:
  struct Entry {
    CsvImage left, right;
    std::optional<Eigen::Isometry3d> world_from_robot_gt;
  };

  void FrameProblem(const std::string& message) { sequence_.Problem(message); }
  std::vector<CsvImage> ReadImageList(const std::string& camera);
  std::vector<Entry> Pair(const std::vector<CsvImage>& left, const std::vector<CsvImage>& right);
  std::vector<TimedPose> ReadGroundTruth(const std::string& path);
  bool ReadRectified(const std::string& path, int camera, cv::Mat* out, std::string* reason) const;
  // Both images of frame `index`, left and right on two threads.
  bool Load(size_t index, cv::Mat* left, cv::Mat* right, std::string* reason) const;

  HostServices host_;
  datasets::FileSequence sequence_;
  bool simulate_encoders_;
  SimulatedEncoderOptions encoder_options_;

  fs::path dir_;
  SequenceInfo info_;
  std::optional<datasets::StereoRectifier> rectifier_;
  int64_t unpaired_ = 0;
  int64_t without_gt_ = 0;
};

std::vector<CsvImage> EurocSource::ReadImageList(const std::string& camera) {
  const std::string csv = (dir_ / camera / "data.csv").string();
  const std::vector<TextRow> rows = ReadTextTable(csv);
  std::vector<CsvImage> out;
  for (const TextRow& row : rows) {
    try {
      ExpectColumns(csv, row, 2, "#timestamp [ns],filename");
      CsvImage image;
      image.t_ns = ParseIntField(csv, row, 0, "timestamp [ns]");
      image.line = row.line;
      if (row.fields[1].empty()) {
        throw Error(ErrorCode::kInput, Where(csv, row.line) + ": column 2 (filename) is empty");
      }
      image.path = (dir_ / camera / "data" / row.fields[1]).string();
      if (!out.empty() && image.t_ns <= out.back().t_ns) {
        throw Error(ErrorCode::kInput,
                    Where(csv, row.line) + ": timestamp " + row.fields[0] +
                        (image.t_ns == out.back().t_ns ? " repeats" : " is before") +
                        " the previous row's (line " + std::to_string(out.back().line) +
                        "): timestamps must increase strictly");
      }
      out.push_back(image);
    } catch (const Error& e) {
      FrameProblem(e.what());
    }
  }
  return out;
}

std::string Unpaired(const std::string& csv, const CsvImage& row, const std::string& other_csv,
                     const CsvImage* other_next) {
  return Where(csv, row.line) + ": timestamp " + std::to_string(row.t_ns) +
         " has no identical timestamp in " + other_csv +
         (other_next ? " (next there: line " + std::to_string(other_next->line) + ", " +
                           std::to_string(other_next->t_ns) + ")"
                     : std::string()) +
         ": cam0 and cam1 are paired by identical timestamps";
}

std::vector<EurocSource::Entry> EurocSource::Pair(const std::vector<CsvImage>& left,
                                                  const std::vector<CsvImage>& right) {
  std::vector<Entry> out;
  if (left.empty() || right.empty()) return out;
  const std::string csv0 = (dir_ / "cam0" / "data.csv").string();
  const std::string csv1 = (dir_ / "cam1" / "data.csv").string();
  // Rows before or after the other camera's recording (an extract cut at different lengths) have
  // nothing to pair with and are left out; inside the common span every timestamp must be in both.
  const int64_t begin = std::max(left.front().t_ns, right.front().t_ns);
  const int64_t end = std::min(left.back().t_ns, right.back().t_ns);
  size_t i = 0, j = 0;
  while (i < left.size() || j < right.size()) {
    const bool left_in = i < left.size() && left[i].t_ns >= begin && left[i].t_ns <= end;
    const bool right_in = j < right.size() && right[j].t_ns >= begin && right[j].t_ns <= end;
    if (i < left.size() && !left_in) {
      ++unpaired_;
      ++i;
      continue;
    }
    if (j < right.size() && !right_in) {
      ++unpaired_;
      ++j;
      continue;
    }
    // Both rows are inside the common span (or one list is used up): pair or report.
    if (i < left.size() && j < right.size() && left[i].t_ns == right[j].t_ns) {
      Entry e;
      e.left = left[i++];
      e.right = right[j++];
      out.push_back(e);
    } else if (j == right.size() || (i < left.size() && left[i].t_ns < right[j].t_ns)) {
      FrameProblem(Unpaired(csv0, left[i], csv1, j < right.size() ? &right[j] : nullptr));
      ++i;
    } else {
      FrameProblem(Unpaired(csv1, right[j], csv0, i < left.size() ? &left[i] : nullptr));
      ++j;
    }
  }
  return out;
}

std::vector<TimedPose> EurocSource::ReadGroundTruth(const std::string& path) {
  const std::vector<TextRow> rows = ReadTextTable(path);
  std::vector<TimedPose> out;
  out.reserve(rows.size());
  size_t columns = 0;
  int prev_line = 0;
  for (const TextRow& row : rows) {
    ExpectColumns(path, row, 8, "#timestamp, p_RS_R_x, y, z, q_RS_w, x, y, z, ...", true);
    if (columns == 0) columns = row.fields.size();
    ExpectColumns(path, row, columns, "the same columns as the first row");
    TimedPose p;
    p.t_ns = ParseIntField(path, row, 0, "timestamp [ns]");
    if (!out.empty() && p.t_ns <= out.back().t_ns) {
      throw Error(ErrorCode::kInput, Where(path, row.line) + ": timestamp " + row.fields[0] +
                                         (p.t_ns == out.back().t_ns ? " repeats" : " is before") +
                                         " the previous row's (line " + std::to_string(prev_line) +
                                         "): timestamps must increase strictly");
    }
    const Eigen::Vector3d position(ParseDoubleField(path, row, 1, "p_RS_R_x [m]"),
                                   ParseDoubleField(path, row, 2, "p_RS_R_y [m]"),
                                   ParseDoubleField(path, row, 3, "p_RS_R_z [m]"));
    Eigen::Quaterniond q(
        ParseDoubleField(path, row, 4, "q_RS_w"), ParseDoubleField(path, row, 5, "q_RS_x"),
        ParseDoubleField(path, row, 6, "q_RS_y"), ParseDoubleField(path, row, 7, "q_RS_z"));
    if (std::abs(q.norm() - 1.0) > 1e-2) {
      throw Error(ErrorCode::kInput, Where(path, row.line) + ": quaternion (w x y z) has norm " +
                                         std::to_string(q.norm()) + ", expected 1");
    }
    p.pose.linear() = q.normalized().toRotationMatrix();
    p.pose.translation() = position;
    out.push_back(p);
    prev_line = row.line;
  }
  return out;
}

bool EurocSource::ReadRectified(const std::string& path, int camera, cv::Mat* out,
                                std::string* reason) const {
  const cv::Mat raw = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (raw.empty()) {
    *reason = path + ": cannot read or decode the image (unreadable or truncated PNG?)";
    return false;
  }
  std::string problem;
  if (!rectifier_->Rectify(camera, raw, out, &problem)) {
    *reason = path + ": size " + problem + " (resolution in cam" + std::to_string(camera) +
              "/sensor.yaml)";
    return false;
  }
  return true;
}

bool EurocSource::Load(size_t index, cv::Mat* left, cv::Mat* right, std::string* reason) const {
  const datasets::FileSequence::Frame& f = sequence_.frames()[index];
  return datasets::LoadPairInParallel(
      [&](int camera, cv::Mat* image, std::string* why) {
        return ReadRectified(camera == 0 ? f.left_path : f.right_path, camera, image, why);
      },
      left, right, reason);
}

void EurocSource::Open(const std::string& location) {
  dir_ = fs::path(location);
  if (dir_.filename().empty()) dir_ = dir_.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir_, ec)) {
    throw Error(ErrorCode::kInput, location +
                                       ": no such directory (expected PATH/mav0 holding cam0/, "
                                       "cam1/ and optionally state_groundtruth_estimate0/)");
  }
  info_ = SequenceInfo();
  sequence_.Clear();
  unpaired_ = 0;
  without_gt_ = 0;
  const std::string sequence = dir_.parent_path().filename().string();
  info_.name = "euroc-" + (sequence.empty() ? dir_.filename().string() : sequence);

  // Calibration and rectification.
  const std::string yaml0 = (dir_ / "cam0" / "sensor.yaml").string();
  const std::string yaml1 = (dir_ / "cam1" / "sensor.yaml").string();
  const CameraSensor cam0 = ReadCameraSensor(yaml0);
  const CameraSensor cam1 = ReadCameraSensor(yaml1);
  if (cam0.camera.width != cam1.camera.width || cam0.camera.height != cam1.camera.height) {
    throw Error(ErrorCode::kInput, yaml1 + ": resolution " + std::to_string(cam1.camera.width) +
                                       "x" + std::to_string(cam1.camera.height) +
                                       " differs from cam0's " + std::to_string(cam0.camera.width) +
                                       "x" + std::to_string(cam0.camera.height) +
                                       ": both cameras must have the same size");
  }
  RawStereo raw;
  raw.left = cam0.camera;
  raw.right = cam1.camera;
  // R, T map left camera points into the right camera: cam1_from_cam0.
  const Eigen::Isometry3d cam1_from_cam0 = cam1.body_from_cam.inverse() * cam0.body_from_cam;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) raw.R(r, c) = cam1_from_cam0.linear()(r, c);
    raw.T[r] = cam1_from_cam0.translation()[r];
  }
  const double baseline = cam1_from_cam0.translation().norm();
  if (!std::isfinite(baseline) || baseline < 1e-6 || !cam1_from_cam0.linear().allFinite()) {
    throw Error(ErrorCode::kInput,
                yaml1 + ": T_BS: cam1 is " + std::to_string(baseline) +
                    " m from cam0 (cam0/sensor.yaml's T_BS); expected two cameras a baseline "
                    "apart");
  }
  rectifier_ = datasets::StereoRectifier::FromRaw(raw, yaml0 + ", " + yaml1 + ": T_BS");
  const PinholeStereo& rect = rectifier_->rectified();
  info_.calibration.rectified = rect;
  info_.calibration.raw = raw;
  info_.calibration.robot_from_cam = StereoCalibration::ForwardLookingRobotFromCam(0.0);
  // body_from_rect: R1 maps unrectified cam0 coordinates into the rectified left camera's.
  Eigen::Matrix3d rect_from_cam0;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rect_from_cam0(r, c) = rectifier_->rect_from_raw_left()(r, c);
  }
  Eigen::Isometry3d cam0_from_rect = Eigen::Isometry3d::Identity();
  cam0_from_rect.linear() = rect_from_cam0.transpose();
  const Eigen::Isometry3d body_from_robot =
      cam0.body_from_cam * cam0_from_rect * info_.calibration.robot_from_cam.inverse();
  // Trajectory files in the ground truth's convention: the body (IMU) frame in the
  // motion-capture world of state_groundtruth_estimate0.
  info_.trajectory.frame = "euroc_body";
  info_.trajectory.description =
      "EuRoC body (IMU) frame in the world of state_groundtruth_estimate0 (without ground truth: "
      "relative to the first frame)";
  info_.trajectory.robot_from_body = body_from_robot.inverse();

  // Frames.
  const std::vector<CsvImage> left = ReadImageList("cam0");
  const std::vector<CsvImage> right = ReadImageList("cam1");
  std::vector<Entry> paired = Pair(left, right);
  std::vector<Entry> entries;
  for (Entry& e : paired) {
    bool ok = true;
    for (const CsvImage* image : {&e.left, &e.right}) {
      if (ok && !fs::is_regular_file(image->path, ec)) {
        const std::string csv = (dir_ / (image == &e.left ? "cam0" : "cam1") / "data.csv").string();
        FrameProblem(Where(csv, image->line) + ": image file " + image->path + " is missing");
        ok = false;
      }
    }
    if (ok) entries.push_back(e);
  }
  if (entries.empty()) {
    throw Error(ErrorCode::kInput, (dir_ / "cam0" / "data.csv").string() +
                                       ": no stereo pairs (empty sequence; " +
                                       std::to_string(sequence_.skipped().size()) + " skipped, " +
                                       std::to_string(unpaired_) + " unpaired)");
  }
  info_.num_frames = static_cast<int64_t>(entries.size());

  // Ground truth, in the robot frame of the rectified left camera.
  const std::string gt_path = (dir_ / "state_groundtruth_estimate0" / "data.csv").string();
  std::vector<TimedPose> world_from_robot;
  std::vector<int64_t> covered_t_ns;
  if (fs::is_regular_file(gt_path, ec)) {
    const std::vector<TimedPose> world_from_body = ReadGroundTruth(gt_path);
    world_from_robot.reserve(world_from_body.size());
    for (const TimedPose& p : world_from_body) {
      world_from_robot.push_back({p.t_ns, p.pose * body_from_robot});
    }
    std::optional<Eigen::Isometry3d> robot0_from_world;
    // A frame's ground truth is the row at its time when there is one (within 1 us: some camera
    // stamps are 256 ns off the 200 Hz rows), so that groundtruth.tum holds the official rows;
    // otherwise interpolated.
    auto at_frame = [&world_from_robot](int64_t t_ns) -> std::optional<Eigen::Isometry3d> {
      const auto it =
          std::lower_bound(world_from_robot.begin(), world_from_robot.end(), t_ns - 1000,
                           [](const TimedPose& p, int64_t t) { return p.t_ns < t; });
      if (it != world_from_robot.end() && std::llabs(it->t_ns - t_ns) <= 1000) return it->pose;
      return InterpolateTrajectory(world_from_robot, t_ns);
    };
    for (Entry& e : entries) {
      const std::optional<Eigen::Isometry3d> pose = at_frame(e.left.t_ns);
      if (!pose) {
        ++without_gt_;
        continue;
      }
      if (!robot0_from_world) robot0_from_world = pose->inverse();
      e.world_from_robot_gt = *robot0_from_world * *pose;
      covered_t_ns.push_back(e.left.t_ns);
    }
    if (robot0_from_world) {
      for (TimedPose& p : world_from_robot) p.pose = *robot0_from_world * p.pose;
      info_.has_groundtruth = true;
      info_.trajectory.groundtruth_world = true;
      info_.trajectory.file_world_from_source_world = robot0_from_world->inverse();
    } else {
      host_.Warn("euroc: " + gt_path + ": no frame falls inside the ground truth's time span");
    }
  }

  std::vector<WheelOdometrySample> odometry;
  info_.metadata["dataset"] = "euroc mav (Burri et al., IJRR 2016)";
  info_.metadata["location"] = dir_.string();
  info_.metadata["cam0_sensor_fnv1a"] = HashFile(yaml0);
  info_.metadata["cam1_sensor_fnv1a"] = HashFile(yaml1);
  info_.metadata["cam0_csv_fnv1a"] = HashFile((dir_ / "cam0" / "data.csv").string());
  info_.metadata["cam1_csv_fnv1a"] = HashFile((dir_ / "cam1" / "data.csv").string());
  info_.metadata["rectification"] = "cv::stereoRectify alpha 0, CALIB_ZERO_DISPARITY";
  info_.metadata["unpaired_rows"] = std::to_string(unpaired_);
  info_.metadata["groundtruth"] = info_.has_groundtruth ? gt_path : "none";
  info_.metadata["frames_without_groundtruth"] =
      std::to_string(info_.has_groundtruth ? without_gt_ : info_.num_frames);
  if (info_.has_groundtruth) info_.metadata["groundtruth_fnv1a"] = HashFile(gt_path);
  if (simulate_encoders_ && info_.has_groundtruth) {
    odometry = SimulateEncoders(world_from_robot,
                                EncoderSampleTimes(covered_t_ns, encoder_options_.rate_hz),
                                encoder_options_);
    info_.robot = encoder_options_.robot;
    info_.odometry_simulated = true;
    info_.odometry_note = DescribeSimulatedEncoders(encoder_options_) +
                          "; only frames inside the ground truth's time span have samples";
    info_.metadata["odometry"] = info_.odometry_note;
  } else if (simulate_encoders_) {
    host_.Warn("euroc: " + dir_.string() +
               ": no ground truth covers the frames, so no encoders can be simulated");
    info_.metadata["odometry"] = "none (no ground truth to simulate encoders from)";
  } else {
    info_.metadata["odometry"] = "none (simulate_encoders: false)";
  }
  std::vector<datasets::FileSequence::Frame> frames;
  frames.reserve(entries.size());
  for (const Entry& e : entries) {
    frames.push_back({e.left.t_ns, e.left.path, e.right.path, e.world_from_robot_gt});
  }
  sequence_.SetFrames(std::move(frames));
  sequence_.SetOdometry(std::move(odometry));
  host_.Info("euroc: " + dir_.string() + ": " + std::to_string(entries.size()) + " stereo pairs (" +
             std::to_string(unpaired_) + " unpaired rows left out), " +
             (info_.has_groundtruth
                  ? std::to_string(entries.size() - without_gt_) + " inside the ground truth"
                  : std::string("no ground truth")) +
             ", rectified " + std::to_string(rect.width) + "x" + std::to_string(rect.height) +
             " fx " + std::to_string(rect.fx) + " baseline " + std::to_string(rect.baseline_m) +
             " m");
}

bool EurocSource::Next(SourceFrame* out) {
  return sequence_.Next([this](size_t index, cv::Mat* left, cv::Mat* right,
                               std::string* reason) { return Load(index, left, right, reason); },
                        &info_.calibration, out);
}

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::EurocSource, "euroc", "1.0.0",
                            "EuRoC MAV sequence (PATH/mav0), rectified on load, encoders simulated "
                            "from ground truth",
                            stereobench::kParams, SB_FLAG_NONE)
