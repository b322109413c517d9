#include "stereobench/datasets/native_format.h"

#include "number_text.h"
#include "stereobench/datasets/simulated_encoders.h"
#include "stereobench/datasets/synthetic.h"
#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"
#include "stereobench/text_table.h"
#include "stereobench/yaml_reader.h"

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <unistd.h>

namespace stereobench {
namespace datasets {
namespace {

namespace fs = std::filesystem;
using internal::ShortestExact;

// ------------------------------------------------------------------------------------------
// Number formatting: fixed precision so that identical values give identical bytes.

std::string FormatDouble(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

std::string FormatFixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  // "-0.000000000" and "0.000000000" must not differ by the sign of a rounded zero.
  if (buf[0] == '-') {
    bool all_zero = true;
    for (const char* c = buf + 1; *c; ++c) {
      if (*c != '0' && *c != '.') all_zero = false;
    }
    if (all_zero) return std::string(buf + 1);
  }
  return buf;
}

// ------------------------------------------------------------------------------------------
// YAML reading: core's YamlReader, which collects every problem of a file with its line.

RawCamera ParseRawCamera(YamlReader* yaml, const YamlNode& node, const std::string& key) {
  RawCamera cam;
  if (!node.IsMap()) {
    if (node.line > 0) yaml->Report(node, key + ": expected a mapping");
    return cam;
  }
  const std::vector<double> k = yaml->Numbers(yaml->Need(node, "K"), key + ".K", 9, 9);
  for (size_t i = 0; i < k.size() && k.size() == 9; ++i) cam.K.val[i] = k[i];
  if (const YamlNode* d = node.Find("D")) cam.D = yaml->Numbers(*d, key + ".D", 0, 14);
  cam.width = yaml->PositiveInt(node, "width");
  cam.height = yaml->PositiveInt(node, "height");
  if (k.size() == 9 && (!(cam.K(0, 0) > 0) || !(cam.K(1, 1) > 0))) {
    yaml->Report(node, key + ".K: expected positive focal lengths");
  }
  return cam;
}

Eigen::Isometry3d ParsePose(YamlReader* yaml, const YamlNode& node, const std::string& key) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  if (node.IsSequence()) {
    const std::vector<double> m = yaml->Numbers(node, key, 16, 16);
    if (m.size() != 16) return pose;
    Eigen::Matrix4d mat;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) mat(r, c) = m[4 * r + c];
    const Eigen::Matrix3d rot = mat.topLeftCorner<3, 3>();
    if ((rot * rot.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
        rot.determinant() < 0 || mat.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
      yaml->Report(node, key +
                             ": expected a rigid 4x4 matrix (row-major, rotation orthonormal, "
                             "last row 0 0 0 1)");
      return pose;
    }
    pose.linear() = rot;
    pose.translation() = mat.topRightCorner<3, 1>();
    return pose;
  }
  if (node.IsMap()) {
    const std::vector<double> t =
        yaml->Numbers(yaml->Need(node, "translation"), key + ".translation", 3, 3);
    const std::vector<double> q =
        yaml->Numbers(yaml->Need(node, "quaternion"), key + ".quaternion", 4, 4);
    if (t.size() != 3 || q.size() != 4) return pose;
    Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
    if (std::abs(quat.norm() - 1.0) > 1e-3) {
      yaml->Report(node, key +
                             ".quaternion: expected a unit quaternion [qx, qy, qz, qw], norm is " +
                             FormatDouble(quat.norm()));
      return pose;
    }
    pose.linear() = quat.normalized().toRotationMatrix();
    pose.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
    return pose;
  }
  yaml->Report(node, key +
                         ": expected {translation: [x, y, z], quaternion: [qx, qy, qz, qw]} or "
                         "16 numbers (4x4 row-major)");
  return pose;
}

// The document of a native YAML file; invalid YAML or a top level that is not a mapping fails at
// once (nothing else could be checked).
YamlReader OpenYaml(const std::string& text, const std::string& file) {
  YamlReader yaml(file, text);
  yaml.ThrowIfErrors();
  return yaml;
}

// ------------------------------------------------------------------------------------------
// CSV reading.

struct CsvFile {
  std::string path;  // for messages
  std::vector<TextRow> rows;
  bool last_line_unterminated = false;
  int last_line = 0;
};

// The header with the rotation matrix beside the quaternion (NativeWriterOptions::
// groundtruth_full_precision): the exact rotation, which a quaternion does not give back bit for
// bit.
constexpr char kGroundTruthHeader[] = "t_ns,x,y,z,qx,qy,qz,qw";
constexpr char kGroundTruthMatrixHeader[] =
    "t_ns,x,y,z,qx,qy,qz,qw,r00,r01,r02,r10,r11,r12,r20,r21,r22";
// odometry_pose.csv (datasets/README.md): the pose as in the exact ground truth (r00..r22 may be
// left empty: the quaternion's rotation), then three optional groups, each all empty when absent:
// the 6x6 pose covariance (36 numbers row-major, or 21 of the upper triangle, separated by
// spaces), the twist vx..wz and the twist's 6x6 covariance.
constexpr char kPoseOdometryHeader[] =
    "t_ns,x,y,z,qx,qy,qz,qw,r00,r01,r02,r10,r11,r12,r20,r21,r22,pose_covariance,vx,vy,vz,wx,wy,wz,"
    "twist_covariance";
constexpr int kPoseOdometryColumns = 25;

// `expected_header`, or `other_header` when not empty; *which = 1 for the other one.
CsvFile ReadCsv(const std::string& path, const std::string& expected_header,
                const std::string& other_header = "", int* which = nullptr) {
  CsvFile csv;
  csv.path = path;
  const std::string text = ReadFileOrThrow(path);
  csv.last_line_unterminated = !text.empty() && text.back() != '\n';
  TextTableOptions options;
  options.skip_comments = true;
  csv.rows = ParseTextTable(text, path, options);
  if (csv.rows.empty()) {
    throw Error(ErrorCode::kInput,
                path + ":1: expected the header '" + expected_header + "', the file is empty");
  }
  std::string header;
  for (size_t i = 0; i < csv.rows[0].fields.size(); ++i) {
    header += (i ? "," : "") + csv.rows[0].fields[i];
  }
  if (which != nullptr) *which = header == expected_header ? 0 : 1;
  if (header != expected_header && (other_header.empty() || header != other_header)) {
    throw Error(ErrorCode::kInput, path + ":" + std::to_string(csv.rows[0].line) +
                                       ": expected the header '" + expected_header + "'" +
                                       (other_header.empty() ? "" : " or '" + other_header + "'") +
                                       ", got '" + header + "'");
  }
  csv.last_line = csv.rows.back().line;
  csv.rows.erase(csv.rows.begin());
  return csv;
}

// True when `row` is the unterminated last line of the file: a recording killed mid-write.
bool IsTruncatedTail(const CsvFile& csv, const TextRow& row) {
  return csv.last_line_unterminated && row.line == csv.last_line;
}

std::string Where(const std::string& file, int line) { return file + ":" + std::to_string(line); }

// Reads the width and height from a PNG header (the IHDR chunk) without decoding the image.
bool PngSize(const std::string& path, int* width, int* height, std::string* why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *why = std::strerror(errno);
    return false;
  }
  unsigned char h[24];
  in.read(reinterpret_cast<char*>(h), sizeof(h));
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (in.gcount() != 24 || std::memcmp(h, kSig, 8) != 0 || std::memcmp(h + 12, "IHDR", 4) != 0) {
    *why = "not a PNG file";
    return false;
  }
  auto be32 = [](const unsigned char* p) {
    return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | p[3];
  };
  *width = static_cast<int>(be32(h + 16));
  *height = static_cast<int>(be32(h + 20));
  return true;
}

void WriteAll(std::FILE* f, const std::string& text, const std::string& path) {
  if (std::fwrite(text.data(), 1, text.size(), f) != text.size()) {
    throw Error(ErrorCode::kIo, path + ": cannot write: " + std::strerror(errno));
  }
}

std::FILE* OpenCsv(const std::string& path, const char* header) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) throw Error(ErrorCode::kIo, path + ": cannot create: " + std::strerror(errno));
  WriteAll(f, std::string(header) + "\n", path);
  if (std::fflush(f) != 0) {
    throw Error(ErrorCode::kIo, path + ": cannot write: " + std::strerror(errno));
  }
  return f;
}

// The recorder's images: atomic (a killed recording leaves no PNG that looks whole), fsynced only
// with fsync_each_frame.
void WriteImageAtomic(const std::string& path, const cv::Mat& image, int compression,
                      bool huffman_only, FileSync sync) {
  std::vector<uchar> png;
  std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, compression};
  if (huffman_only) {
    params.insert(params.end(), {cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY});
  }
  if (!cv::imencode(".png", image, png, params)) {
    throw Error(ErrorCode::kIo, path + ": cannot encode PNG");
  }
  WriteFileAtomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()),
                  sync);
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

// --------------------------------------------------------------------------------------------
// YAML files.

std::string CalibrationToYaml(const StereoCalibration& calibration) {
  const PinholeStereo& r = calibration.rectified;
  std::ostringstream os;
  os << "# Rectified stereo calibration (stereobench native format).\n";
  os << "fx: " << FormatDouble(r.fx) << "\n";
  os << "fy: " << FormatDouble(r.fy) << "\n";
  os << "cx: " << FormatDouble(r.cx) << "\n";
  os << "cy: " << FormatDouble(r.cy) << "\n";
  os << "baseline_m: " << FormatDouble(r.baseline_m) << "\n";
  os << "width: " << r.width << "\n";
  os << "height: " << r.height << "\n";
  const Eigen::Quaterniond q(calibration.robot_from_cam.linear());
  const Eigen::Vector3d t = calibration.robot_from_cam.translation();
  os << "robot_from_cam:\n";
  os << "  translation: [" << FormatDouble(t.x()) << ", " << FormatDouble(t.y()) << ", "
     << FormatDouble(t.z()) << "]\n";
  os << "  quaternion: [" << FormatDouble(q.x()) << ", " << FormatDouble(q.y()) << ", "
     << FormatDouble(q.z()) << ", " << FormatDouble(q.w()) << "]\n";
  if (calibration.raw) {
    auto list = [](const double* v, size_t n) {
      std::string s = "[";
      for (size_t i = 0; i < n; ++i) s += (i ? ", " : "") + FormatDouble(v[i]);
      return s + "]";
    };
    const RawStereo& raw = *calibration.raw;
    os << "raw:\n";
    for (const auto& [name, cam] : {std::make_pair("left", &raw.left), {"right", &raw.right}}) {
      os << "  " << name << ":\n";
      os << "    K: " << list(cam->K.val, 9) << "\n";
      os << "    D: " << list(cam->D.data(), cam->D.size()) << "\n";
      os << "    width: " << cam->width << "\n";
      os << "    height: " << cam->height << "\n";
    }
    os << "  R: " << list(raw.R.val, 9) << "\n";
    os << "  T: " << list(raw.T.val, 3) << "\n";
  }
  return os.str();
}

std::string RobotToYaml(const RobotModel& robot) {
  std::ostringstream os;
  os << "# Differential-drive wheel model (stereobench native format).\n";
  os << "wheel_radius_m: " << FormatDouble(robot.wheel_radius_m) << "\n";
  os << "wheel_base_m: " << FormatDouble(robot.wheel_base_m) << "\n";
  os << "ticks_per_rev: " << FormatDouble(robot.ticks_per_rev) << "\n";
  return os.str();
}

std::string MetadataToYaml(const NativeMetadata& metadata) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (const auto& [key, value] : metadata.fields) {
    out << YAML::Key << key << YAML::Value << YAML::DoubleQuoted << value;
  }
  if (!metadata.parameters.empty()) {
    out << YAML::Key << "parameters" << YAML::Value << YAML::BeginMap;
    for (const auto& [key, value] : metadata.parameters) {
      out << YAML::Key << key << YAML::Value << YAML::DoubleQuoted << value;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  return std::string("# Identity of this sequence (stereobench native format).\n") + out.c_str() +
         "\n";
}

StereoCalibration ParseCalibrationYaml(const std::string& text, const std::string& file) {
  YamlReader yaml = OpenYaml(text, file);
  const YamlNode& root = yaml.root();
  StereoCalibration calib;
  PinholeStereo& r = calib.rectified;
  r.fx = yaml.Positive(root, "fx");
  r.fy = yaml.Positive(root, "fy");
  r.cx = yaml.Number(yaml.Need(root, "cx"), "cx");
  r.cy = yaml.Number(yaml.Need(root, "cy"), "cy");
  r.baseline_m = yaml.Positive(root, "baseline_m");
  r.width = yaml.PositiveInt(root, "width");
  r.height = yaml.PositiveInt(root, "height");
  if (const YamlNode* pose = root.Find("robot_from_cam")) {
    calib.robot_from_cam = ParsePose(&yaml, *pose, "robot_from_cam");
  }
  if (const YamlNode* raw_node = root.Find("raw")) {
    if (!raw_node->IsMap()) {
      yaml.Report(*raw_node, "raw: expected a mapping");
    } else {
      RawStereo raw;
      raw.left = ParseRawCamera(&yaml, yaml.Need(*raw_node, "left"), "raw.left");
      raw.right = ParseRawCamera(&yaml, yaml.Need(*raw_node, "right"), "raw.right");
      const std::vector<double> rot = yaml.Numbers(yaml.Need(*raw_node, "R"), "raw.R", 9, 9);
      const std::vector<double> t = yaml.Numbers(yaml.Need(*raw_node, "T"), "raw.T", 3, 3);
      for (size_t i = 0; i < rot.size() && rot.size() == 9; ++i) raw.R.val[i] = rot[i];
      for (size_t i = 0; i < t.size() && t.size() == 3; ++i) raw.T.val[i] = t[i];
      calib.raw = raw;
    }
  }
  yaml.ThrowIfErrors();
  return calib;
}

RobotModel ParseRobotYaml(const std::string& text, const std::string& file) {
  YamlReader yaml = OpenYaml(text, file);
  RobotModel robot;
  robot.wheel_radius_m = yaml.Positive(yaml.root(), "wheel_radius_m");
  robot.wheel_base_m = yaml.Positive(yaml.root(), "wheel_base_m");
  robot.ticks_per_rev = yaml.Positive(yaml.root(), "ticks_per_rev");
  yaml.ThrowIfErrors();
  return robot;
}

namespace {

// A mapping key as text ("null" for an empty key, as yaml-cpp spelled it). A complex key
// (`? [a, b]`, `? {a: b}`) has none: reported, and false.
bool KeyText(YamlReader* yaml, const YamlNode& key, std::string* text) {
  if (!key.IsScalar() && !key.IsNull()) {
    yaml->Report(
        key, std::string("expected a plain key, got a ") + (key.IsMap() ? "mapping" : "sequence"));
    return false;
  }
  *text = key.IsNull() ? "null" : key.scalar;
  return true;
}

}  // namespace

std::map<std::string, std::string> ParseMetadataYaml(const std::string& text,
                                                     const std::string& file) {
  YamlReader yaml = OpenYaml(text, file);
  std::map<std::string, std::string> out;
  for (const auto& [k, value] : yaml.root().entries) {
    std::string key;
    if (!KeyText(&yaml, k, &key)) continue;
    if (value.IsScalar()) {
      out[key] = value.scalar;
    } else if (value.IsMap()) {
      for (const auto& [sk, sub] : value.entries) {
        std::string sub_key;
        if (!KeyText(&yaml, sk, &sub_key)) continue;
        if (!sub.IsScalar()) {
          yaml.Report(sub, key + "." + sub_key + ": expected a scalar");
          continue;
        }
        out[key + "." + sub_key] = sub.scalar;
      }
    } else if (!value.IsNull()) {
      yaml.Report(value, key + ": expected a scalar or a mapping");
    }
  }
  yaml.ThrowIfErrors();
  return out;
}

namespace {

// --------------------------------------------------------------------------------------------
// Completeness. The writer puts kIncompleteMarker into the directory before anything else and
// removes it as the last step of Close(): a directory that still has it is being written, or its
// writer was killed. A recording (the live source) replays what it holds, as it always did; a
// generated sequence is all or nothing, so the reader refuses it.

constexpr char kIncompleteMarker[] = "INCOMPLETE";
constexpr char kSyntheticGenerator[] = "stereobench-synthetic";

std::string HostName() {
  char name[256] = {0};
  if (::gethostname(name, sizeof(name) - 1) != 0) return "unknown";
  return name;
}

std::string IncompleteMarkerText(const NativeMetadata& metadata) {
  std::string generator;
  for (const auto& [key, value] : metadata.fields) {
    if (key == "generator") generator = value;
  }
  std::string text =
      "# stereobench native format: this sequence is being written, or its writer was killed\n"
      "# before it finished. The writer removes this file when it closes the sequence.\n";
  text += "writer_pid: " + std::to_string(::getpid()) + "\n";
  text += "writer_host: " + HostName() + "\n";
  if (!generator.empty()) text += "generator: " + generator + "\n";
  return text;
}

// The value of `key: value` in the marker's text, or "".
std::string MarkerField(const std::string& text, const std::string& key) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ": ", 0) == 0) return line.substr(key.size() + 2);
  }
  return "";
}

// The command that generates the sequence `metadata` describes again, into `dir`: the scenario
// and seed, and every parameter that differs from the scenario's defaults.
std::string RegenerateCommand(const std::map<std::string, std::string>& metadata,
                              const std::string& dir) {
  const auto get = [&](const std::string& key) {
    const auto it = metadata.find(key);
    return it == metadata.end() ? std::string() : it->second;
  };
  std::string scenario = get("parameters.scenario");
  if (scenario.empty()) scenario = get("scenario");
  std::string seed = get("parameters.seed");
  if (seed.empty()) seed = get("seed");
  if (scenario.empty()) {
    return "stereobench dataset synth --scenario NAME --seed N --out " + dir +
           " with the parameters of its metadata.yaml";
  }
  std::string command =
      "stereobench dataset synth --scenario " + scenario + (seed.empty() ? "" : " --seed " + seed);
  try {
    SyntheticOptions probe;
    if (!seed.empty()) SetSyntheticOption("seed", seed, &probe);
    for (const auto& [key, value] : SyntheticOptionValues(ScenarioDefaults(scenario, probe.seed))) {
      if (key == "scenario" || key == "seed") continue;
      const std::string given = get("parameters." + key);
      if (!given.empty() && given != value) command += " --" + key + " " + given;
    }
  } catch (const Error&) {
    command += " (and the parameters of its metadata.yaml)";
  }
  return command + " --out " + dir;
}

}  // namespace

// --------------------------------------------------------------------------------------------
// Writer.

NativeWriter::NativeWriter(const std::string& dir, const StereoCalibration& calibration,
                           const std::optional<RobotModel>& robot, const NativeMetadata& metadata,
                           const NativeWriterOptions& options)
    : dir_(dir), calibration_(calibration), options_(options) {
  const PinholeStereo& r = calibration.rectified;
  if (!(r.fx > 0) || !(r.fy > 0) || !(r.baseline_m > 0) || r.width <= 0 || r.height <= 0) {
    throw Error(ErrorCode::kInput, dir +
                                       ": calibration: expected fx, fy, baseline_m, width and "
                                       "height > 0");
  }
  EnsureWritableDir(dir);
  if (fs::exists(fs::path(dir) / "frames.csv")) {
    throw Error(ErrorCode::kInput,
                dir + "/frames.csv: exists already: record into an empty directory");
  }
  // First of all: until Close() removes it, the directory is marked incomplete.
  WriteFileAtomic(dir + "/" + kIncompleteMarker, IncompleteMarkerText(metadata));
  EnsureWritableDir(dir + "/left");
  EnsureWritableDir(dir + "/right");
  WriteFileAtomic(dir + "/calib.yaml", CalibrationToYaml(calibration));
  if (robot) WriteFileAtomic(dir + "/robot.yaml", RobotToYaml(*robot));
  WriteFileAtomic(dir + "/metadata.yaml", MetadataToYaml(metadata));
  frames_ = OpenCsv(dir + "/frames.csv", "t_ns,left,right");
  if (robot) odometry_ = OpenCsv(dir + "/odometry.csv", "t_ns,left_ticks,right_ticks");
}

NativeWriter::~NativeWriter() {
  for (std::FILE* f : {frames_, odometry_, groundtruth_, pose_odometry_}) {
    if (f != nullptr) std::fclose(f);
  }
}

void NativeWriter::AppendFrame(int64_t t_ns, const cv::Mat& left, const cv::Mat& right) {
  if (frames_ == nullptr) throw Error(ErrorCode::kInternal, dir_ + ": writer is closed");
  const PinholeStereo& r = calibration_.rectified;
  for (const cv::Mat* m : {&left, &right}) {
    if (m->type() != CV_8UC1 || m->cols != r.width || m->rows != r.height) {
      throw Error(ErrorCode::kInput, dir_ + ": frame " + std::to_string(frames_written_) +
                                         ": expected 8-bit gray images of " +
                                         std::to_string(r.width) + "x" + std::to_string(r.height) +
                                         ", got " + std::to_string(m->cols) + "x" +
                                         std::to_string(m->rows));
    }
  }
  if (frames_written_ > 0 && t_ns <= last_frame_t_ns_) {
    throw Error(ErrorCode::kInput, dir_ + ": frame " + std::to_string(frames_written_) + ": t_ns " +
                                       std::to_string(t_ns) +
                                       " is not after the previous frame's " +
                                       std::to_string(last_frame_t_ns_));
  }
  char name[32];
  std::snprintf(name, sizeof(name), "%06" PRId64 ".png", frames_written_);
  const std::string left_rel = std::string("left/") + name;
  const std::string right_rel = std::string("right/") + name;
  const FileSync sync = options_.fsync_each_frame ? FileSync::kSync : FileSync::kNone;
  WriteImageAtomic(dir_ + "/" + left_rel, left, options_.png_compression, options_.png_huffman_only,
                   sync);
  WriteImageAtomic(dir_ + "/" + right_rel, right, options_.png_compression,
                   options_.png_huffman_only, sync);
  // Odometry and ground truth up to this frame go out before the line that makes it visible, so
  // a reader of a killed recording never sees a frame without its samples.
  Flush();
  WriteAll(frames_, std::to_string(t_ns) + "," + left_rel + "," + right_rel + "\n",
           dir_ + "/frames.csv");
  if (std::fflush(frames_) != 0) {
    throw Error(ErrorCode::kIo, dir_ + "/frames.csv: cannot write: " + std::strerror(errno));
  }
  if (options_.fsync_each_frame) ::fsync(fileno(frames_));
  last_frame_t_ns_ = t_ns;
  ++frames_written_;
}

void NativeWriter::AppendOdometry(const WheelOdometrySample& s) {
  if (odometry_ == nullptr) {
    throw Error(ErrorCode::kInternal, dir_ +
                                          ": no robot model given or writer closed: cannot "
                                          "record odometry");
  }
  if (any_odometry_ && s.t_ns <= last_odometry_t_ns_) {
    throw Error(ErrorCode::kInput, dir_ + "/odometry.csv: t_ns " + std::to_string(s.t_ns) +
                                       " is not after the previous sample's " +
                                       std::to_string(last_odometry_t_ns_));
  }
  WriteAll(odometry_,
           std::to_string(s.t_ns) + "," + std::to_string(s.left_ticks) + "," +
               std::to_string(s.right_ticks) + "\n",
           dir_ + "/odometry.csv");
  any_odometry_ = true;
  last_odometry_t_ns_ = s.t_ns;
}

void NativeWriter::AppendGroundTruth(const TimedPose& p) {
  if (groundtruth_ == nullptr) {
    if (frames_ == nullptr) throw Error(ErrorCode::kInternal, dir_ + ": writer is closed");
    groundtruth_ = OpenCsv(dir_ + "/groundtruth.csv", options_.groundtruth_full_precision
                                                          ? kGroundTruthMatrixHeader
                                                          : kGroundTruthHeader);
  }
  if (any_groundtruth_ && p.t_ns <= last_groundtruth_t_ns_) {
    throw Error(ErrorCode::kInput, dir_ + "/groundtruth.csv: t_ns " + std::to_string(p.t_ns) +
                                       " is not after the previous pose's " +
                                       std::to_string(last_groundtruth_t_ns_));
  }
  Eigen::Quaterniond q(p.pose.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // one canonical sign
  const Eigen::Vector3d t = p.pose.translation();
  std::string line = std::to_string(p.t_ns);
  if (options_.groundtruth_full_precision) {
    for (double v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) {
      line += "," + FormatDouble(v);
    }
    for (int k = 0; k < 9; ++k) line += "," + FormatDouble(p.pose.linear()(k / 3, k % 3));
  } else {
    for (double v : {t.x(), t.y(), t.z()}) line += "," + FormatFixed(v, 9);
    for (double v : {q.x(), q.y(), q.z(), q.w()}) line += "," + FormatFixed(v, 12);
  }
  WriteAll(groundtruth_, line + "\n", dir_ + "/groundtruth.csv");
  any_groundtruth_ = true;
  last_groundtruth_t_ns_ = p.t_ns;
}

namespace {

std::string CovarianceText(const Eigen::Matrix<double, 6, 6>& c) {
  std::string out;
  for (int i = 0; i < 36; ++i) out += (i ? " " : "") + ShortestExact(c(i / 6, i % 6));
  return out;
}

}  // namespace

void NativeWriter::AppendPoseOdometry(const PoseOdometrySample& s) {
  const std::string path = dir_ + "/odometry_pose.csv";
  if (pose_odometry_ == nullptr) {
    if (frames_ == nullptr) throw Error(ErrorCode::kInternal, dir_ + ": writer is closed");
    pose_odometry_ = OpenCsv(path, kPoseOdometryHeader);
  }
  if (any_pose_odometry_ && s.t_ns <= last_pose_odometry_t_ns_) {
    throw Error(ErrorCode::kInput, path + ": t_ns " + std::to_string(s.t_ns) +
                                       " is not after the previous sample's " +
                                       std::to_string(last_pose_odometry_t_ns_));
  }
  if (!s.odom_from_robot.matrix().allFinite() ||
      (s.has_pose_covariance && !s.pose_covariance.allFinite()) ||
      (s.has_twist &&
       (!s.linear_velocity_mps.allFinite() || !s.angular_velocity_radps.allFinite())) ||
      (s.has_twist && s.has_twist_covariance && !s.twist_covariance.allFinite())) {
    throw Error(ErrorCode::kInput, path + ": t_ns " + std::to_string(s.t_ns) +
                                       ": a pose, twist or covariance that is not finite");
  }
  Eigen::Quaterniond q(s.odom_from_robot.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // one canonical sign
  const Eigen::Vector3d t = s.odom_from_robot.translation();
  std::string line = std::to_string(s.t_ns);
  for (double v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) {
    line += "," + ShortestExact(v);
  }
  // The exact rotation: a quaternion does not give the matrix back bit for bit.
  for (int k = 0; k < 9; ++k) line += "," + ShortestExact(s.odom_from_robot.linear()(k / 3, k % 3));
  line += "," + (s.has_pose_covariance ? CovarianceText(s.pose_covariance) : std::string());
  if (s.has_twist) {
    const Eigen::Vector3d& v = s.linear_velocity_mps;
    const Eigen::Vector3d& w = s.angular_velocity_radps;
    for (double x : {v.x(), v.y(), v.z(), w.x(), w.y(), w.z()}) line += "," + ShortestExact(x);
    line += "," + (s.has_twist_covariance ? CovarianceText(s.twist_covariance) : std::string());
  } else {
    line += ",,,,,,,";
  }
  WriteAll(pose_odometry_, line + "\n", path);
  any_pose_odometry_ = true;
  last_pose_odometry_t_ns_ = s.t_ns;
}

void NativeWriter::Flush() {
  for (std::FILE* f : {odometry_, groundtruth_, pose_odometry_}) {
    if (f == nullptr) continue;
    if (std::fflush(f) != 0) {
      throw Error(ErrorCode::kIo, dir_ + ": cannot write: " + std::strerror(errno));
    }
    if (options_.fsync_each_frame) ::fsync(fileno(f));
  }
}

void NativeWriter::Close() {
  if (frames_ == nullptr) return;
  Flush();
  bool ok = true;
  for (std::FILE** f : {&frames_, &odometry_, &groundtruth_, &pose_odometry_}) {
    if (*f == nullptr) continue;
    ok = (std::fclose(*f) == 0) && ok;
    *f = nullptr;
  }
  if (!ok) throw Error(ErrorCode::kIo, dir_ + ": cannot close: " + std::strerror(errno));
  // Last: the sequence is complete.
  const std::string marker = dir_ + "/" + kIncompleteMarker;
  if (std::remove(marker.c_str()) != 0 && errno != ENOENT) {
    throw Error(ErrorCode::kIo, marker + ": cannot remove: " + std::strerror(errno));
  }
}

// --------------------------------------------------------------------------------------------
// Reader.

namespace {

// A covariance field of odometry_pose.csv: empty (none, false), 36 numbers (row-major) or 21 (the
// upper triangle, row by row), separated by spaces.
bool ParseCovarianceField(const std::string& path, const TextRow& row, size_t column,
                          const char* name, Eigen::Matrix<double, 6, 6>* out) {
  const std::string& text = row.fields[column];
  if (text.empty()) return false;
  std::vector<double> v;
  std::istringstream in(text);
  std::string word;
  while (in >> word) {
    char* end = nullptr;
    const double x = std::strtod(word.c_str(), &end);
    if (end == word.c_str() || *end != '\0' || !std::isfinite(x)) {
      throw Error(ErrorCode::kInput, Where(path, row.line) + ": column " +
                                         std::to_string(column + 1) + " (" + name +
                                         "): expected a finite number, got '" + word + "'");
    }
    v.push_back(x);
  }
  if (v.size() == 36) {
    for (int i = 0; i < 36; ++i) (*out)(i / 6, i % 6) = v[i];
  } else if (v.size() == 21) {
    int k = 0;
    for (int r = 0; r < 6; ++r) {
      for (int c = r; c < 6; ++c, ++k) (*out)(r, c) = (*out)(c, r) = v[k];
    }
  } else {
    throw Error(ErrorCode::kInput,
                Where(path, row.line) + ": column " + std::to_string(column + 1) + " (" + name +
                    "): expected 36 numbers (6x6 row-major) or 21 (upper triangle) separated by "
                    "spaces, or nothing, got " +
                    std::to_string(v.size()));
  }
  return true;
}

PoseOdometrySample ParsePoseOdometryRow(const std::string& path, const TextRow& row) {
  static const char* kNames[] = {"t_ns",
                                 "x",
                                 "y",
                                 "z",
                                 "qx",
                                 "qy",
                                 "qz",
                                 "qw",
                                 "r00",
                                 "r01",
                                 "r02",
                                 "r10",
                                 "r11",
                                 "r12",
                                 "r20",
                                 "r21",
                                 "r22",
                                 "pose_covariance",
                                 "vx",
                                 "vy",
                                 "vz",
                                 "wx",
                                 "wy",
                                 "wz",
                                 "twist_covariance"};
  ExpectColumns(path, row, kPoseOdometryColumns, kPoseOdometryHeader);
  PoseOdometrySample s;
  s.t_ns = ParseIntField(path, row, 0, "t_ns");
  double v[7];
  for (int i = 0; i < 7; ++i) v[i] = ParseDoubleField(path, row, i + 1, kNames[i + 1]);
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (!(std::abs(q.norm() - 1.0) <= 1e-3)) {
    throw Error(ErrorCode::kInput, Where(path, row.line) +
                                       ": qx..qw: expected a unit quaternion, norm is " +
                                       FormatDouble(q.norm()));
  }
  s.odom_from_robot.linear() = q.normalized().toRotationMatrix();
  s.odom_from_robot.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  // r00..r22: all empty (the quaternion's rotation) or the exact matrix, which must be the
  // quaternion's.
  int matrix_given = 0;
  for (int k = 0; k < 9; ++k) matrix_given += !row.fields[8 + k].empty();
  if (matrix_given == 9) {
    Eigen::Matrix3d r;
    for (int k = 0; k < 9; ++k) r(k / 3, k % 3) = ParseDoubleField(path, row, 8 + k, kNames[8 + k]);
    if (!r.allFinite() || (r * r.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
        r.determinant() < 0 || (r - s.odom_from_robot.linear()).norm() > 1e-6) {
      throw Error(ErrorCode::kInput, Where(path, row.line) +
                                         ": r00..r22: expected the rotation matrix of the "
                                         "row's quaternion (orthonormal, within 1e-6)");
    }
    s.odom_from_robot.linear() = r;
  } else if (matrix_given != 0) {
    throw Error(ErrorCode::kInput, Where(path, row.line) +
                                       ": r00..r22: expected all nine or none (the quaternion's "
                                       "rotation), got " +
                                       std::to_string(matrix_given));
  }
  if (!s.odom_from_robot.matrix().allFinite()) {
    throw Error(ErrorCode::kInput, Where(path, row.line) + ": a pose that is not finite");
  }
  s.has_pose_covariance = ParseCovarianceField(path, row, 17, kNames[17], &s.pose_covariance);
  int twist_given = 0;
  for (int k = 0; k < 6; ++k) twist_given += !row.fields[18 + k].empty();
  if (twist_given == 6) {
    double w[6];
    for (int k = 0; k < 6; ++k) {
      w[k] = ParseDoubleField(path, row, 18 + k, kNames[18 + k]);
      if (!std::isfinite(w[k])) {
        throw Error(ErrorCode::kInput, Where(path, row.line) + ": column " +
                                           std::to_string(19 + k) + " (" + kNames[18 + k] +
                                           "): expected a finite number");
      }
    }
    s.has_twist = true;
    s.linear_velocity_mps = Eigen::Vector3d(w[0], w[1], w[2]);
    s.angular_velocity_radps = Eigen::Vector3d(w[3], w[4], w[5]);
    s.has_twist_covariance = ParseCovarianceField(path, row, 24, kNames[24], &s.twist_covariance);
  } else if (twist_given != 0) {
    throw Error(ErrorCode::kInput, Where(path, row.line) +
                                       ": vx..wz: expected all six twist components or none, "
                                       "got " +
                                       std::to_string(twist_given));
  } else if (!row.fields[24].empty()) {
    throw Error(ErrorCode::kInput,
                Where(path, row.line) + ": twist_covariance without a twist (vx..wz are empty)");
  }
  return s;
}

}  // namespace

NativeReader::NativeReader(const std::string& dir, const NativeReadOptions& options)
    : dir_(dir), options_(options) {
  if (!fs::is_directory(dir)) {
    throw Error(ErrorCode::kInput, dir +
                                       ": not a directory (expected a native sequence with "
                                       "calib.yaml and frames.csv)");
  }
  const std::string calib_path = dir + "/calib.yaml";
  calibration_ = ParseCalibrationYaml(ReadFileOrThrow(calib_path), calib_path);
  const std::string robot_path = dir + "/robot.yaml";
  if (fs::exists(robot_path)) robot_ = ParseRobotYaml(ReadFileOrThrow(robot_path), robot_path);
  const std::string meta_path = dir + "/metadata.yaml";
  if (fs::exists(meta_path)) metadata_ = ParseMetadataYaml(ReadFileOrThrow(meta_path), meta_path);

  // A generated sequence whose writer did not finish.
  const std::string marker_path = dir + "/" + kIncompleteMarker;
  if (fs::exists(marker_path)) {
    std::string generator = MarkerField(ReadFileOrThrow(marker_path), "generator");
    if (generator.empty() && metadata_.count("generator")) generator = metadata_.at("generator");
    if (generator == kSyntheticGenerator) {
      size_t listed = 0;
      try {
        listed = ReadCsv(dir + "/frames.csv", "t_ns,left,right").rows.size();
      } catch (const Error&) {
        // No readable frames.csv: killed before the first frame.
      }
      throw Error(ErrorCode::kInput,
                  dir + ": incomplete sequence: its generation was interrupted after " +
                      std::to_string(listed) + " frame" + (listed == 1 ? "" : "s") + " (" +
                      marker_path +
                      " is still there; the generator removes it once it has written the last "
                      "frame). Regenerate it: remove " +
                      dir + ", then run " + RegenerateCommand(metadata_, dir));
    }
  }

  // frames.csv
  const std::string frames_path = dir + "/frames.csv";
  const CsvFile frames_csv = ReadCsv(frames_path, "t_ns,left,right");
  const PinholeStereo& r = calibration_.rectified;
  for (const TextRow& row : frames_csv.rows) {
    try {
      ExpectColumns(frames_path, row, 3, "t_ns,left,right");
      NativeFrameEntry e;
      e.t_ns = ParseIntField(frames_path, row, 0, "t_ns");
      e.left = row.fields[1];
      e.right = row.fields[2];
      e.line = row.line;
      const std::string where = Where(frames_path, row.line);
      if (!frames_.empty() && e.t_ns <= frames_.back().t_ns) {
        throw Error(ErrorCode::kInput,
                    where + ": t_ns " + std::to_string(e.t_ns) +
                        (e.t_ns == frames_.back().t_ns ? " duplicates" : " is before") +
                        " the previous frame's " + std::to_string(frames_.back().t_ns) + " (line " +
                        std::to_string(frames_.back().line) + "): timestamps must increase");
      }
      int size[2][2] = {{0, 0}, {0, 0}};
      for (int side = 0; side < 2; ++side) {
        const std::string& rel = side == 0 ? e.left : e.right;
        const std::string path = dir + "/" + rel;
        if (rel.empty() || !fs::is_regular_file(path)) {
          throw Error(ErrorCode::kInput, where + ": " + (side == 0 ? "left" : "right") +
                                             " image '" + rel + "' is missing (" + path + ")");
        }
        if (options.check_images) {
          std::string why;
          if (!PngSize(path, &size[side][0], &size[side][1], &why)) {
            throw Error(ErrorCode::kInput, where + ": " + path + ": cannot read image: " + why);
          }
        }
      }
      if (options.check_images) {
        if (size[0][0] != size[1][0] || size[0][1] != size[1][1]) {
          throw Error(ErrorCode::kInput, where + ": left image is " + std::to_string(size[0][0]) +
                                             "x" + std::to_string(size[0][1]) +
                                             " but right image is " + std::to_string(size[1][0]) +
                                             "x" + std::to_string(size[1][1]));
        }
        if (size[0][0] != r.width || size[0][1] != r.height) {
          throw Error(ErrorCode::kInput, where + ": images are " + std::to_string(size[0][0]) +
                                             "x" + std::to_string(size[0][1]) +
                                             " but calib.yaml says " + std::to_string(r.width) +
                                             "x" + std::to_string(r.height));
        }
      }
      frames_.push_back(std::move(e));
    } catch (const Error& error) {
      if (IsTruncatedTail(frames_csv, row)) {
        skipped_.push_back(Where(frames_path, row.line) +
                           ": truncated last line ignored (killed recording?): " + error.what());
        continue;
      }
      if (options.on_error == OnError::kSkip) {
        skipped_.push_back(error.what());
        continue;
      }
      throw;
    }
  }
  if (frames_.empty()) {
    throw Error(ErrorCode::kInput, frames_path + ": the sequence is empty (no usable frame)");
  }

  // odometry.csv: the samples are not frames, so a bad row fails in both modes.
  const std::string odo_path = dir + "/odometry.csv";
  if (fs::exists(odo_path)) {
    if (!robot_) {
      throw Error(ErrorCode::kInput, odo_path +
                                         ": odometry without robot.yaml (wheel_radius_m, "
                                         "wheel_base_m, ticks_per_rev)");
    }
    const CsvFile csv = ReadCsv(odo_path, "t_ns,left_ticks,right_ticks");
    for (const TextRow& row : csv.rows) {
      try {
        ExpectColumns(odo_path, row, 3, "t_ns,left_ticks,right_ticks");
        WheelOdometrySample s;
        s.t_ns = ParseIntField(odo_path, row, 0, "t_ns");
        s.left_ticks = ParseIntField(odo_path, row, 1, "left_ticks");
        s.right_ticks = ParseIntField(odo_path, row, 2, "right_ticks");
        if (!odometry_.empty() && s.t_ns <= odometry_.back().t_ns) {
          throw Error(ErrorCode::kInput,
                      Where(odo_path, row.line) + ": t_ns " + std::to_string(s.t_ns) +
                          (s.t_ns == odometry_.back().t_ns ? " duplicates" : " is before") +
                          " the previous sample's " + std::to_string(odometry_.back().t_ns) +
                          ": timestamps must increase");
        }
        odometry_.push_back(s);
      } catch (const Error& error) {
        if (IsTruncatedTail(csv, row)) {
          skipped_.push_back(Where(odo_path, row.line) +
                             ": truncated last line ignored (killed recording?)");
          continue;
        }
        throw;
      }
    }
  }

  // groundtruth.csv
  const std::string gt_path = dir + "/groundtruth.csv";
  if (fs::exists(gt_path)) {
    int with_matrix = 0;
    const CsvFile csv =
        ReadCsv(gt_path, kGroundTruthHeader, kGroundTruthMatrixHeader, &with_matrix);
    static const char* kNames[] = {"t_ns", "x",   "y",   "z",   "qx",  "qy",  "qz",  "qw", "r00",
                                   "r01",  "r02", "r10", "r11", "r12", "r20", "r21", "r22"};
    const char* header = with_matrix ? kGroundTruthMatrixHeader : kGroundTruthHeader;
    for (const TextRow& row : csv.rows) {
      try {
        ExpectColumns(gt_path, row, with_matrix ? 17 : 8, header);
        TimedPose p;
        p.t_ns = ParseIntField(gt_path, row, 0, "t_ns");
        double v[7];
        for (int i = 0; i < 7; ++i) v[i] = ParseDoubleField(gt_path, row, i + 1, kNames[i + 1]);
        Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
        if (std::abs(q.norm() - 1.0) > 1e-3) {
          throw Error(ErrorCode::kInput, Where(gt_path, row.line) +
                                             ": expected a unit quaternion, norm is " +
                                             FormatDouble(q.norm()));
        }
        p.pose.linear() = q.normalized().toRotationMatrix();
        if (with_matrix) {
          // The exact rotation; it must be one, and the quaternion's.
          Eigen::Matrix3d r;
          for (int k = 0; k < 9; ++k) {
            r(k / 3, k % 3) = ParseDoubleField(gt_path, row, 8 + k, kNames[8 + k]);
          }
          if ((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
              r.determinant() < 0 || (r - p.pose.linear()).norm() > 1e-6) {
            throw Error(ErrorCode::kInput, Where(gt_path, row.line) +
                                               ": r00..r22: expected the rotation matrix of the "
                                               "row's quaternion (orthonormal, within 1e-6)");
          }
          p.pose.linear() = r;
        }
        p.pose.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
        if (!groundtruth_.empty() && p.t_ns <= groundtruth_.back().t_ns) {
          throw Error(ErrorCode::kInput,
                      Where(gt_path, row.line) + ": t_ns " + std::to_string(p.t_ns) +
                          (p.t_ns == groundtruth_.back().t_ns ? " duplicates" : " is before") +
                          " the previous pose's " + std::to_string(groundtruth_.back().t_ns) +
                          ": timestamps must increase");
        }
        groundtruth_.push_back(p);
      } catch (const Error& error) {
        if (IsTruncatedTail(csv, row)) {
          skipped_.push_back(Where(gt_path, row.line) +
                             ": truncated last line ignored (killed recording?)");
          continue;
        }
        throw;
      }
    }
  }
  // odometry_pose.csv: odometry poses (nav_msgs/Odometry); like the ticks, a bad row fails in both
  // modes.
  const std::string pose_path = dir + "/odometry_pose.csv";
  if (fs::exists(pose_path)) {
    const CsvFile csv = ReadCsv(pose_path, kPoseOdometryHeader);
    for (const TextRow& row : csv.rows) {
      try {
        PoseOdometrySample s = ParsePoseOdometryRow(pose_path, row);
        if (!pose_odometry_.empty() && s.t_ns <= pose_odometry_.back().t_ns) {
          throw Error(ErrorCode::kInput,
                      Where(pose_path, row.line) + ": t_ns " + std::to_string(s.t_ns) +
                          (s.t_ns == pose_odometry_.back().t_ns ? " duplicates" : " is before") +
                          " the previous sample's " + std::to_string(pose_odometry_.back().t_ns) +
                          ": timestamps must increase");
        }
        pose_odometry_.push_back(std::move(s));
      } catch (const Error& error) {
        if (IsTruncatedTail(csv, row)) {
          skipped_.push_back(Where(pose_path, row.line) +
                             ": truncated last line ignored (killed recording?)");
          continue;
        }
        throw;
      }
    }
    if (!pose_odometry_.empty() && !odometry_.empty()) {
      throw Error(ErrorCode::kInput,
                  pose_path +
                      ": the sequence has wheel ticks (odometry.csv) too: a sequence "
                      "has one odometry, keep either file");
    }
  }
}

void NativeReader::LoadImages(size_t i, cv::Mat* left, cv::Mat* right) const {
  SB_CHECK(i < frames_.size());
  const NativeFrameEntry& e = frames_[i];
  const PinholeStereo& r = calibration_.rectified;
  for (int side = 0; side < 2; ++side) {
    const std::string path = dir_ + "/" + (side == 0 ? e.left : e.right);
    cv::Mat& out = side == 0 ? *left : *right;
    out = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (out.empty()) {
      throw Error(ErrorCode::kInput, Where(dir_ + "/frames.csv", e.line) + ": " + path +
                                         ": cannot decode (truncated or not a PNG?)");
    }
    if (out.type() != CV_8UC1) {
      throw Error(ErrorCode::kInput, Where(dir_ + "/frames.csv", e.line) + ": " + path +
                                         ": expected an 8-bit gray image, got " +
                                         std::to_string(out.channels()) + " channel(s) of depth " +
                                         std::to_string(out.depth()));
    }
    if (out.cols != r.width || out.rows != r.height) {
      throw Error(ErrorCode::kInput, Where(dir_ + "/frames.csv", e.line) + ": " + path +
                                         ": image is " + std::to_string(out.cols) + "x" +
                                         std::to_string(out.rows) + " but calib.yaml says " +
                                         std::to_string(r.width) + "x" + std::to_string(r.height));
    }
  }
}

std::vector<WheelOdometrySample> NativeReader::OdometryBetween(int64_t after_t_ns,
                                                               int64_t upto_t_ns) const {
  auto lo = std::upper_bound(odometry_.begin(), odometry_.end(), after_t_ns,
                             [](int64_t t, const WheelOdometrySample& s) { return t < s.t_ns; });
  auto hi = std::upper_bound(lo, odometry_.end(), upto_t_ns,
                             [](int64_t t, const WheelOdometrySample& s) { return t < s.t_ns; });
  return std::vector<WheelOdometrySample>(lo, hi);
}

std::vector<PoseOdometrySample> NativeReader::PoseOdometryBetween(int64_t after_t_ns,
                                                                  int64_t upto_t_ns) const {
  auto lo = std::upper_bound(pose_odometry_.begin(), pose_odometry_.end(), after_t_ns,
                             [](int64_t t, const PoseOdometrySample& s) { return t < s.t_ns; });
  auto hi = std::upper_bound(lo, pose_odometry_.end(), upto_t_ns,
                             [](int64_t t, const PoseOdometrySample& s) { return t < s.t_ns; });
  return std::vector<PoseOdometrySample>(lo, hi);
}

std::optional<Eigen::Isometry3d> NativeReader::GroundTruthAt(int64_t t_ns) const {
  return InterpolateTrajectory(groundtruth_, t_ns);
}

// --------------------------------------------------------------------------------------------
// Player.

NativePlayer::NativePlayer(const std::string& dir, const NativeReadOptions& options)
    : reader_(dir, options) {
  info_.name = fs::path(dir).filename().string();
  if (info_.name.empty()) info_.name = fs::path(dir).parent_path().filename().string();
  info_.calibration = reader_.calibration();
  if (reader_.robot() && !reader_.odometry().empty()) info_.robot = reader_.robot();
  info_.has_pose_odometry = !reader_.pose_odometry().empty();
  info_.has_groundtruth = !reader_.groundtruth().empty();
  const auto& meta = reader_.metadata();
  auto sim = meta.find("odometry_simulated");
  info_.odometry_simulated = sim != meta.end() && Lower(sim->second) == "true";
  auto note = meta.find("odometry_note");
  if (note != meta.end()) info_.odometry_note = note->second;
  auto name = meta.find("name");
  if (name != meta.end() && !name->second.empty()) info_.name = name->second;
  info_.num_frames = static_cast<int64_t>(reader_.frames().size());
  info_.trajectory = TrajectoryConventionFromMetadata(meta, dir + "/metadata.yaml");
  info_.metadata = meta;
  info_.metadata["path"] = fs::absolute(dir).lexically_normal().string();
  info_.metadata["format"] = "stereobench-native";
}

bool NativePlayer::Next(SourceFrame* out) {
  const auto& frames = reader_.frames();
  while (next_ < frames.size()) {
    const size_t i = next_++;
    try {
      reader_.LoadImages(i, &out->frame.left, &out->frame.right);
    } catch (const Error& e) {
      if (reader_.options().on_error != OnError::kSkip) throw;
      decode_skipped_.push_back(e.what());
      continue;
    }
    const NativeFrameEntry& e = frames[i];
    out->frame.index = emitted_++;
    out->frame.t_ns = e.t_ns;
    out->frame.calibration = &info_.calibration;
    // The window starts after the previous *returned* frame, so the samples of a dropped frame
    // still reach the next one.
    const int64_t after = have_prev_ ? prev_t_ns_ : std::numeric_limits<int64_t>::min();
    out->odometry = reader_.OdometryBetween(after, e.t_ns);
    out->pose_odometry = reader_.PoseOdometryBetween(after, e.t_ns);
    out->world_from_robot_gt = reader_.GroundTruthAt(e.t_ns);
    have_prev_ = true;
    prev_t_ns_ = e.t_ns;
    return true;
  }
  return false;
}

std::vector<std::string> NativePlayer::Skipped() const {
  std::vector<std::string> all = reader_.skipped();
  all.insert(all.end(), decode_skipped_.begin(), decode_skipped_.end());
  return all;
}

namespace {

std::string MatrixText(const Eigen::Isometry3d& pose) {
  std::string out;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out += (out.empty() ? "" : " ") + FormatDouble(pose.matrix()(r, c));
  }
  return out;
}

Eigen::Isometry3d MatrixFromText(const std::string& text, const std::string& where) {
  std::istringstream in(text);
  Eigen::Matrix4d m;
  std::string word;
  int n = 0;
  while (in >> word) {
    char* end = nullptr;
    const double v = std::strtod(word.c_str(), &end);
    if (n >= 16 || end == word.c_str() || *end != '\0' || !std::isfinite(v)) {
      n = -1;
      break;
    }
    m(n / 4, n % 4) = v;
    ++n;
  }
  const Eigen::Matrix3d rot =
      n == 16 ? Eigen::Matrix3d(m.topLeftCorner<3, 3>()) : Eigen::Matrix3d::Zero();
  if (n != 16 || (rot * rot.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      rot.determinant() < 0 || m.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
    throw Error(ErrorCode::kInput, where +
                                       ": expected 16 numbers, a rigid 4x4 matrix row-major "
                                       "(rotation orthonormal, last row 0 0 0 1), got '" +
                                       text + "'");
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = rot;
  pose.translation() = m.topRightCorner<3, 1>();
  return pose;
}

}  // namespace

void TrajectoryConventionToMetadata(const TrajectoryConvention& convention,
                                    NativeMetadata* metadata) {
  metadata->fields.emplace_back("trajectory_frame", convention.frame);
  metadata->fields.emplace_back("trajectory_description", convention.description);
  metadata->fields.emplace_back("trajectory_robot_from_body",
                                MatrixText(convention.robot_from_body));
  metadata->fields.emplace_back("trajectory_groundtruth_world",
                                convention.groundtruth_world ? "true" : "false");
  metadata->fields.emplace_back("trajectory_file_world_from_source_world",
                                MatrixText(convention.file_world_from_source_world));
}

TrajectoryConvention TrajectoryConventionFromMetadata(
    const std::map<std::string, std::string>& metadata, const std::string& file) {
  TrajectoryConvention c;
  const auto get = [&metadata](const char* key) -> const std::string* {
    const auto it = metadata.find(key);
    return it == metadata.end() ? nullptr : &it->second;
  };
  const std::string* frame = get("trajectory_frame");
  if (frame == nullptr) return c;  // the robot frame, relative to the first frame
  c.frame = *frame;
  if (const std::string* d = get("trajectory_description")) c.description = *d;
  if (const std::string* m = get("trajectory_robot_from_body")) {
    c.robot_from_body = MatrixFromText(*m, file + ": trajectory_robot_from_body");
  }
  if (const std::string* g = get("trajectory_groundtruth_world")) {
    const std::string v = Lower(*g);
    if (v != "true" && v != "false") {
      throw Error(
          ErrorCode::kInput,
          file + ": trajectory_groundtruth_world: expected true or false, got '" + *g + "'");
    }
    c.groundtruth_world = v == "true";
  }
  if (const std::string* m = get("trajectory_file_world_from_source_world")) {
    c.file_world_from_source_world =
        MatrixFromText(*m, file + ": trajectory_file_world_from_source_world");
  }
  return c;
}

OnError ParseOnError(const std::string& text) {
  const std::string t = Lower(text);
  if (t == "fail") return OnError::kFail;
  if (t == "skip") return OnError::kSkip;
  throw Error(ErrorCode::kConfig, "on_error: expected one of fail, skip, got '" + text + "'");
}

}  // namespace datasets
}  // namespace stereobench
