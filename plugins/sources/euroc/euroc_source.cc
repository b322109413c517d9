// EuRoC MAV sequences (Burri et al., IJRR 2016) in the ASL layout; the location is PATH/mav0:
//
//   cam0/data.csv, cam0/data/<t_ns>.png    left camera, raw (distorted) 8-bit gray
//   cam0/sensor.yaml                        T_BS (body_from_sensor), resolution, intrinsics
//                                           [fu fv cu cv], radial-tangential distortion
//   cam1/...                                right camera, the same
//   state_groundtruth_estimate0/data.csv    optional: world_from_body (body = IMU), 200 Hz
//
// The pair is rectified with cv::stereoRectify (alpha 0: only valid pixels) and the remap tables
// are computed once at Open; each frame costs two PNG decodes and two cv::remap calls. Ground truth
// is interpolated to the frame times and expressed for a robot frame attached to the rectified
// left camera (robot_from_cam = ForwardLookingRobotFromCam(0)), the world chosen so that the first
// frame inside the ground truth's time span is the identity.
#include "plugins/common/source_files.h"
#include "stereobench/datasets/simulated_encoders.h"
#include "stereobench/error.h"
#include "stereobench/plugin.h"
#include "stereobench/text_table.h"

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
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
    BoolParam("prefetch", false,
              "decode and rectify the next frame in a background thread while the caller works "
              "on this one; off by default: the host's prefetch (run/bench --prefetch N) decodes "
              "ahead already, and with both the host would time the wait for this thread, not the "
              "decoding"),
    STEREOBENCH_SIMULATED_ENCODER_PARAMS(0.05, 0.3),
};

// ---------------------------------------------------------------------------------------------
// sensor.yaml

struct CameraSensor {
  Eigen::Isometry3d body_from_cam = Eigen::Isometry3d::Identity();
  RawCamera camera;
};

// A key of a sensor.yaml, with errors naming file:line (yaml-cpp marks are 0-based).
class SensorYaml {
 public:
  explicit SensorYaml(std::string path) : path_(std::move(path)) {
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw Error(ErrorCode::kInput, path_ + ": cannot open (missing or unreadable)");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // OpenCV writes "%YAML:1.0", which is not a YAML directive yaml-cpp accepts; blank it out and
    // keep the line count so that marks still point at the right lines.
    if (text.rfind("%YAML:", 0) == 0) text.replace(0, text.find('\n'), "");
    try {
      root_ = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw Error(ErrorCode::kInput, Where(path_, e.mark.line + 1) + ": not valid YAML: " + e.msg);
    }
    if (!root_.IsMap()) throw Error(ErrorCode::kInput, path_ + ": expected a YAML mapping");
  }

  const std::string& path() const { return path_; }

  YAML::Node Need(const YAML::Node& map, const std::string& key, const std::string& what) const {
    // yaml-cpp throws its own exception (without the file) for a key looked up in a scalar.
    if (!map.IsMap()) {
      throw Error(ErrorCode::kInput,
                  Line(map) + ": expected a mapping holding '" + key + "' (" + what + ")");
    }
    YAML::Node node = map[key];
    if (!node) {
      throw Error(ErrorCode::kInput, path_ + ": missing key '" + key + "' (expected " + what + ")");
    }
    return node;
  }
  YAML::Node Need(const std::string& key, const std::string& what) const {
    return Need(root_, key, what);
  }

  std::string Line(const YAML::Node& node) const { return Where(path_, node.Mark().line + 1); }

  std::string Text(const std::string& key, const std::string& what) const {
    const YAML::Node node = Need(key, what);
    if (!node.IsScalar()) {
      throw Error(ErrorCode::kInput, Line(node) + ": " + key + ": expected " + what);
    }
    return node.Scalar();
  }

  // A flow or block sequence of exactly `count` numbers.
  std::vector<double> Numbers(const YAML::Node& node, const std::string& key, size_t count,
                              const std::string& what) const {
    if (!node.IsSequence() || node.size() != count) {
      throw Error(ErrorCode::kInput,
                  Line(node) + ": " + key + ": expected " + what + ", got " +
                      (node.IsSequence() ? std::to_string(node.size()) + " values"
                                         : std::string("no list")));
    }
    std::vector<double> out;
    for (const YAML::Node& v : node) {
      double d = 0;
      if (!v.IsScalar() || !YAML::convert<double>::decode(v, d) || !std::isfinite(d)) {
        throw Error(ErrorCode::kInput, Line(v) + ": " + key + ": expected a number, got '" +
                                           (v.IsScalar() ? v.Scalar() : std::string("a list")) +
                                           "'");
      }
      out.push_back(d);
    }
    return out;
  }

 private:
  std::string path_;
  YAML::Node root_;
};

CameraSensor ReadCameraSensor(const std::string& path) {
  const SensorYaml yaml(path);
  CameraSensor out;

  const YAML::Node t_bs = yaml.Need("T_BS", "the 4x4 body_from_sensor matrix {rows, cols, data}");
  const YAML::Node data = yaml.Need(t_bs, "data", "T_BS.data: 16 numbers, row-major");
  for (const char* dim : {"rows", "cols"}) {
    const YAML::Node n = yaml.Need(t_bs, dim, std::string("T_BS.") + dim + ": 4");
    if (!n.IsScalar() || n.Scalar() != "4") {
      throw Error(ErrorCode::kInput, yaml.Line(n) + ": T_BS." + dim + ": expected 4, got '" +
                                         (n.IsScalar() ? n.Scalar() : "a list") + "'");
    }
  }
  const std::vector<double> m = yaml.Numbers(data, "T_BS.data", 16, "16 numbers (4x4, row-major)");
  Eigen::Matrix4d t;
  for (int i = 0; i < 16; ++i) t(i / 4, i % 4) = m[i];
  const Eigen::Matrix3d r = t.topLeftCorner<3, 3>();
  if (!(r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-4) ||
      !t.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-9)) {
    throw Error(ErrorCode::kInput, yaml.Line(data) +
                                       ": T_BS.data: not a rigid transform (rotation not "
                                       "orthonormal or last row not 0 0 0 1)");
  }
  out.body_from_cam.linear() = Eigen::Quaterniond(r).normalized().toRotationMatrix();
  out.body_from_cam.translation() = t.topRightCorner<3, 1>();

  const std::string model = yaml.Text("camera_model", "pinhole");
  if (model != "pinhole") {
    throw Error(ErrorCode::kInput, yaml.Line(yaml.Need("camera_model", "")) +
                                       ": camera_model: only 'pinhole' is supported, got '" +
                                       model + "'");
  }
  const YAML::Node res_node = yaml.Need("resolution", "[width, height] in pixels");
  const std::vector<double> res = yaml.Numbers(res_node, "resolution", 2, "[width, height]");
  if (!(res[0] >= 1) || !(res[1] >= 1) || !(res[0] <= 16384) || !(res[1] <= 16384) ||
      res[0] != std::floor(res[0]) || res[1] != std::floor(res[1])) {
    throw Error(ErrorCode::kInput,
                yaml.Line(res_node) + ": resolution: expected two integers from 1 to 16384");
  }
  out.camera.width = static_cast<int>(res[0]);
  out.camera.height = static_cast<int>(res[1]);

  const YAML::Node k_node = yaml.Need("intrinsics", "[fu, fv, cu, cv] in pixels");
  const std::vector<double> k = yaml.Numbers(k_node, "intrinsics", 4, "[fu, fv, cu, cv]");
  if (!(k[0] > 0) || !(k[1] > 0)) {
    throw Error(ErrorCode::kInput, yaml.Line(k_node) +
                                       ": intrinsics: focal lengths fu = " + std::to_string(k[0]) +
                                       ", fv = " + std::to_string(k[1]) + ", both must be > 0");
  }
  out.camera.K = cv::Matx33d(k[0], 0, k[2], 0, k[1], k[3], 0, 0, 1);

  const std::string distortion = yaml.Text("distortion_model", "radial-tangential");
  if (distortion != "radial-tangential") {
    throw Error(ErrorCode::kInput, yaml.Line(yaml.Need("distortion_model", "")) +
                                       ": distortion_model: only 'radial-tangential' is "
                                       "supported, got '" +
                                       distortion + "'");
  }
  const YAML::Node d_node = yaml.Need("distortion_coefficients", "[k1, k2, p1, p2]");
  const size_t nd = d_node.IsSequence() && d_node.size() == 5 ? 5 : 4;
  out.camera.D = yaml.Numbers(d_node, "distortion_coefficients", nd, "[k1, k2, p1, p2] or 5");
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
        skip_errors_(params.GetString("on_error") == "skip"),
        prefetch_(params.GetBool("prefetch")),
        simulate_encoders_(params.GetBool("simulate_encoders")),
        encoder_options_(SimulatedEncoderOptionsFromParams(params)) {}

  ~EurocSource() override { WaitPending(); }

  void Open(const std::string& location) override;
  const SequenceInfo& Info() const override { return info_; }
  bool Next(SourceFrame* out) override;
  std::vector<std::string> Skipped() const override { return skipped_; }

 private:
  struct Entry {
    CsvImage left, right;
    std::optional<Eigen::Isometry3d> world_from_robot_gt;
  };
  // Both rectified images of one frame, or why they cannot be used.
  struct LoadedPair {
    bool ok = false;
    cv::Mat left, right;
    std::string reason;
  };

  void FrameProblem(const std::string& message) {
    if (!skip_errors_) throw Error(ErrorCode::kInput, message);
    host_.Warn("euroc: skipping frame: " + message);
    skipped_.push_back(message);
  }
  std::vector<CsvImage> ReadImageList(const std::string& camera);
  std::vector<Entry> Pair(const std::vector<CsvImage>& left, const std::vector<CsvImage>& right);
  std::vector<TimedPose> ReadGroundTruth(const std::string& path);
  bool ReadRectified(const CsvImage& image, int camera, cv::Mat* out, std::string* reason) const;
  // Both images of entries_[index], left and right on two threads; never throws, as it may run
  // on the prefetch thread.
  LoadedPair Load(size_t index) const;
  void WaitPending() {
    if (pending_.valid()) pending_.wait();
    pending_ = std::future<LoadedPair>();
  }

  HostServices host_;
  bool skip_errors_;
  bool prefetch_;
  bool simulate_encoders_;
  SimulatedEncoderOptions encoder_options_;

  fs::path dir_;
  SequenceInfo info_;
  std::vector<Entry> entries_;
  size_t next_entry_ = 0;
  int64_t delivered_ = 0;
  std::vector<WheelOdometrySample> odometry_;
  size_t next_sample_ = 0;
  std::vector<std::string> skipped_;
  cv::Mat map1_[2], map2_[2];  // remap tables, left and right
  int64_t unpaired_ = 0;
  int64_t without_gt_ = 0;
  // The frame being loaded in the background (prefetch), and its index in entries_. Declared
  // last so that it is waited for before anything it reads is destroyed.
  std::future<LoadedPair> pending_;
  size_t pending_index_ = 0;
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

bool EurocSource::ReadRectified(const CsvImage& image, int camera, cv::Mat* out,
                                std::string* reason) const {
  const cv::Mat raw = cv::imread(image.path, cv::IMREAD_GRAYSCALE);
  if (raw.empty()) {
    *reason = image.path + ": cannot read or decode the image (unreadable or truncated PNG?)";
    return false;
  }
  const RawCamera& cam = camera == 0 ? info_.calibration.raw->left : info_.calibration.raw->right;
  if (raw.cols != cam.width || raw.rows != cam.height) {
    *reason = image.path + ": size " + std::to_string(raw.cols) + "x" + std::to_string(raw.rows) +
              ", expected " + std::to_string(cam.width) + "x" + std::to_string(cam.height) +
              " (resolution in cam" + std::to_string(camera) + "/sensor.yaml)";
    return false;
  }
  // A fresh buffer every frame: the caller may still hold the previous frame's image.
  *out = cv::Mat();
  cv::remap(raw, *out, map1_[camera], map2_[camera], cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return true;
}

EurocSource::LoadedPair EurocSource::Load(size_t index) const {
  const Entry& e = entries_[index];
  LoadedPair pair;
  std::string right_reason;
  try {
    std::future<bool> right = std::async(
        std::launch::async, [&] { return ReadRectified(e.right, 1, &pair.right, &right_reason); });
    const bool left_ok = ReadRectified(e.left, 0, &pair.left, &pair.reason);
    const bool right_ok = right.get();
    pair.ok = left_ok && right_ok;
    if (left_ok && !right_ok) pair.reason = right_reason;
  } catch (const std::exception& ex) {
    pair.ok = false;
    pair.reason = e.left.path + ": " + ex.what();
  }
  return pair;
}

void EurocSource::Open(const std::string& location) {
  WaitPending();
  dir_ = fs::path(location);
  if (dir_.filename().empty()) dir_ = dir_.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir_, ec)) {
    throw Error(ErrorCode::kInput, location +
                                       ": no such directory (expected PATH/mav0 holding cam0/, "
                                       "cam1/ and optionally state_groundtruth_estimate0/)");
  }
  info_ = SequenceInfo();
  skipped_.clear();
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
  const cv::Size size(cam0.camera.width, cam0.camera.height);
  cv::Mat r1, r2, p1, p2, q;
  try {
    cv::stereoRectify(cv::Mat(raw.left.K), raw.left.D, cv::Mat(raw.right.K), raw.right.D, size,
                      cv::Mat(raw.R), cv::Mat(raw.T), r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY,
                      0.0, size);
  } catch (const cv::Exception& e) {
    // OpenCV asserts on what the checks above do not cover (a rotation that is not one, ...).
    throw Error(ErrorCode::kInput,
                yaml0 + ", " + yaml1 + ": these calibrations cannot be rectified: " + e.what());
  }
  PinholeStereo& rect = info_.calibration.rectified;
  rect.fx = p1.at<double>(0, 0);
  rect.fy = p1.at<double>(1, 1);
  rect.cx = p1.at<double>(0, 2);
  rect.cy = p1.at<double>(1, 2);
  rect.baseline_m = -p2.at<double>(0, 3) / p2.at<double>(0, 0);
  rect.width = size.width;
  rect.height = size.height;
  if (!(rect.fx > 0) || !(rect.fy > 0) || !(rect.baseline_m > 0) ||
      std::abs(p2.at<double>(1, 3)) > 1e-6 * std::abs(p2.at<double>(0, 3))) {
    throw Error(ErrorCode::kInput,
                yaml1 + ": T_BS: the rectified pair has fx = " + std::to_string(rect.fx) +
                    ", baseline = " + std::to_string(rect.baseline_m) +
                    " m; expected fx > 0 and cam1 to the right of cam0 (horizontal stereo)");
  }
  info_.calibration.raw = raw;
  info_.calibration.robot_from_cam = StereoCalibration::ForwardLookingRobotFromCam(0.0);
  try {
    cv::initUndistortRectifyMap(cv::Mat(raw.left.K), raw.left.D, r1, p1, size, CV_16SC2, map1_[0],
                                map2_[0]);
    cv::initUndistortRectifyMap(cv::Mat(raw.right.K), raw.right.D, r2, p2, size, CV_16SC2, map1_[1],
                                map2_[1]);
  } catch (const cv::Exception& e) {
    throw Error(ErrorCode::kInput,
                yaml0 + ", " + yaml1 + ": cannot build the rectification maps: " + e.what());
  }
  // body_from_rect: R1 maps unrectified cam0 coordinates into the rectified left camera's.
  Eigen::Matrix3d rect_from_cam0;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rect_from_cam0(r, c) = r1.at<double>(r, c);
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
  entries_.clear();
  for (Entry& e : paired) {
    bool ok = true;
    for (const CsvImage* image : {&e.left, &e.right}) {
      if (ok && !fs::is_regular_file(image->path, ec)) {
        const std::string csv = (dir_ / (image == &e.left ? "cam0" : "cam1") / "data.csv").string();
        FrameProblem(Where(csv, image->line) + ": image file " + image->path + " is missing");
        ok = false;
      }
    }
    if (ok) entries_.push_back(e);
  }
  if (entries_.empty()) {
    throw Error(ErrorCode::kInput, (dir_ / "cam0" / "data.csv").string() +
                                       ": no stereo pairs (empty sequence; " +
                                       std::to_string(skipped_.size()) + " skipped, " +
                                       std::to_string(unpaired_) + " unpaired)");
  }
  info_.num_frames = static_cast<int64_t>(entries_.size());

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
    for (Entry& e : entries_) {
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

  odometry_.clear();
  next_sample_ = 0;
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
    odometry_ = SimulateEncoders(world_from_robot,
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
  next_entry_ = 0;
  delivered_ = 0;
  host_.Info("euroc: " + dir_.string() + ": " + std::to_string(entries_.size()) +
             " stereo pairs (" + std::to_string(unpaired_) + " unpaired rows left out), " +
             (info_.has_groundtruth
                  ? std::to_string(entries_.size() - without_gt_) + " inside the ground truth"
                  : std::string("no ground truth")) +
             ", rectified " + std::to_string(rect.width) + "x" + std::to_string(rect.height) +
             " fx " + std::to_string(rect.fx) + " baseline " + std::to_string(rect.baseline_m) +
             " m");
}

bool EurocSource::Next(SourceFrame* out) {
  while (next_entry_ < entries_.size()) {
    const size_t index = next_entry_++;
    const Entry& e = entries_[index];
    LoadedPair pair = pending_.valid() && pending_index_ == index ? pending_.get() : Load(index);
    if (prefetch_ && next_entry_ < entries_.size()) {
      pending_index_ = next_entry_;
      pending_ = std::async(std::launch::async, &EurocSource::Load, this, next_entry_);
    }
    if (!pair.ok) {
      FrameProblem(pair.reason);
      continue;
    }
    out->frame.left = pair.left;
    out->frame.right = pair.right;
    out->frame.index = delivered_++;
    out->frame.t_ns = e.left.t_ns;
    out->frame.calibration = &info_.calibration;
    out->world_from_robot_gt = e.world_from_robot_gt;
    out->odometry.clear();
    while (next_sample_ < odometry_.size() && odometry_[next_sample_].t_ns <= e.left.t_ns) {
      out->odometry.push_back(odometry_[next_sample_++]);
    }
    return true;
  }
  return false;
}

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::EurocSource, "euroc", "1.0.0",
                            "EuRoC MAV sequence (PATH/mav0), rectified on load, encoders simulated "
                            "from ground truth",
                            stereobench::kParams, SB_FLAG_NONE)
