// KITTI odometry sequences (Geiger, Lenz, Urtasun, CVPR 2012) in the official layout:
//
//   PATH/sequences/NN/image_0/000000.png   left, rectified 8-bit gray
//   PATH/sequences/NN/image_1/000000.png   right
//   PATH/sequences/NN/calib.txt            "P0: 12 numbers", "P1: ..." (P2, P3, Tr optional)
//   PATH/sequences/NN/times.txt            one time in seconds per frame
//   PATH/poses/NN.txt                      optional: left camera poses, 3x4 row-major, in the
//                                          first camera's frame
//
// The location of a dataset spec is PATH/sequences/NN. Ground truth is turned into the robot frame
// (x forward, y left, z up) of a camera mounted forward-looking at camera_height_m, with the world
// chosen so that frame 0 is the identity; the run's trajectory files are written back in KITTI's
// convention (SequenceInfo::trajectory), so that they compare with poses/NN.txt as they are. KITTI
// has no wheel encoders: they are simulated from the ground truth when simulate_encoders is set
// (see simulated_encoders.h).
#include "plugins/common/source_files.h"
#include "stereobench/datasets/file_sequence.h"
#include "stereobench/datasets/simulated_encoders.h"
#include "stereobench/error.h"
#include "stereobench/plugin.h"
#include "stereobench/text_table.h"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

namespace stereobench {
namespace {

namespace fs = std::filesystem;

const StereobenchParamSpec kParams[] = {
    EnumParam("on_error", "fail", "fail,skip",
              "bad frame (missing/unreadable image, bad times row): fail the run, or skip the "
              "frame and report it"),
    DoubleParam("camera_height_m", 1.65, 0.0, 10.0, "m",
                "height of the left camera above the ground (robot_from_cam)"),
    StringParam("poses_path", "",
                "ground-truth poses file; empty: LOCATION/../../poses/NN.txt when present"),
    STEREOBENCH_SIMULATED_ENCODER_PARAMS(0.3, 1.6),
};

// Bounds of a sane calibration (calib.txt) and ground truth (poses): beyond them the numbers are
// a corrupt file or another unit, and a run would only turn them into garbage or inf.
constexpr double kMaxFocalPerWidth = 100.0;  // focal length, in image widths
constexpr double kMaxBaselineM = 1000.0;
constexpr double kMaxPoseTranslationM = 1e6;

// A number for a message: "%g", exact enough to find it in the file.
std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", v);
  return text;
}

class KittiSource : public Source {
 public:
  KittiSource(const ParamValues& params, const HostServices& host)
      : host_(host),
        camera_height_m_(params.GetDouble("camera_height_m")),
        poses_path_(params.GetString("poses_path")),
        sequence_("kitti", params.GetString("on_error") == "skip", host),
        simulate_encoders_(params.GetBool("simulate_encoders")),
        encoder_options_(SimulatedEncoderOptionsFromParams(params)) {}

  void Open(const std::string& location) override;
  const SequenceInfo& Info() const override { return info_; }
  bool Next(SourceFrame* out) override;
  std::vector<std::string> Skipped() const override { return sequence_.skipped(); }

 private:
  // Both images of one frame, or why they cannot be used.
  struct LoadedPair {
    bool ok = false;
    cv::Mat left, right;
    std::string reason;
  };

  struct Entry {
    int64_t number = 0;  // KITTI frame number (row of times.txt)
    int64_t t_ns = 0;
    int times_line = 0;
    std::optional<Eigen::Isometry3d> world_from_robot_gt;
  };

  std::string ImagePath(int camera, int64_t number) const {
    char name[32];
    std::snprintf(name, sizeof(name), "image_%d/%06lld.png", camera,
                  static_cast<long long>(number));
    return (dir_ / name).string();
  }

  // Problems with one frame: thrown, or with on_error: skip logged and recorded.
  void FrameProblem(const std::string& message) { sequence_.Problem(message); }

  // Decodes both images; returns false with `reason` when they cannot be used.
  bool ReadPair(const std::string& left_path, const std::string& right_path, cv::Mat* left,
                cv::Mat* right, std::string* reason) const;
  // ReadPair of `e` that never throws: an exception becomes the reason.
  LoadedPair Load(const Entry& e) const {
    LoadedPair pair;
    try {
      pair.ok = ReadPair(ImagePath(0, e.number), ImagePath(1, e.number), &pair.left, &pair.right,
                         &pair.reason);
    } catch (const std::exception& ex) {
      pair.ok = false;
      pair.reason = ImagePath(0, e.number) + ": " + ex.what();
    }
    return pair;
  }
  void ReadCalibration(const std::string& path);
  // The calibration against the image size, once the first frame is decoded.
  void CheckCalibrationAgainstImage(const std::string& path, int width, int height) const;
  std::vector<TimedPose> ReadPoses(const std::string& path, size_t expected);

  HostServices host_;
  double camera_height_m_;
  std::string poses_path_;
  datasets::FileSequence sequence_;
  bool simulate_encoders_;
  SimulatedEncoderOptions encoder_options_;

  fs::path dir_;
  int p0_line_ = 0, p1_line_ = 0;  // of calib.txt, for messages
  double p1_fx_ = 0;               // P1[0][0], the right camera's focal length
  SequenceInfo info_;
  // The first frame, decoded at Open to learn the image size, handed out by the first Next.
  std::optional<LoadedPair> first_;
};

bool KittiSource::ReadPair(const std::string& left_path, const std::string& right_path,
                           cv::Mat* left, cv::Mat* right, std::string* reason) const {
  // The two decodes are independent: the right one runs on another thread.
  const bool decoded = datasets::LoadPairInParallel(
      [&](int camera, cv::Mat* image, std::string* why) {
        const std::string& path = camera == 0 ? left_path : right_path;
        *image = cv::imread(path, cv::IMREAD_GRAYSCALE);
        if (image->empty()) {
          *why = path + ": cannot read or decode the image (unreadable or truncated PNG?)";
          return false;
        }
        return true;
      },
      left, right, reason);
  if (!decoded) return false;
  if (left->size() != right->size()) {
    *reason = right_path + ": size " + std::to_string(right->cols) + "x" +
              std::to_string(right->rows) + " differs from the left image's " +
              std::to_string(left->cols) + "x" + std::to_string(left->rows) + " (" + left_path +
              ")";
    return false;
  }
  const PinholeStereo& rect = info_.calibration.rectified;
  if (rect.width > 0 && (left->cols != rect.width || left->rows != rect.height)) {
    *reason = left_path + ": size " + std::to_string(left->cols) + "x" +
              std::to_string(left->rows) + ", expected " + std::to_string(rect.width) + "x" +
              std::to_string(rect.height) + " (the size of the sequence's first frame)";
    return false;
  }
  return true;
}

void KittiSource::ReadCalibration(const std::string& path) {
  TextTableOptions options;
  options.separator = ' ';
  const std::vector<TextRow> rows = ReadTextTable(path, options);
  std::map<std::string, const TextRow*> by_key;
  for (const TextRow& row : rows) {
    // Keys other than P0 and P1 (P2, P3, Tr, Tr_velo_to_cam ...) are tolerated and ignored.
    if (!row.fields.empty()) by_key.emplace(row.fields[0], &row);
  }
  double p[2][12];
  for (int cam = 0; cam < 2; ++cam) {
    const std::string key = "P" + std::to_string(cam) + ":";
    auto it = by_key.find(key);
    if (it == by_key.end()) {
      throw Error(ErrorCode::kInput, path + ": missing key '" + key + "' (expected a line '" + key +
                                         " followed by 12 numbers, the 3x4 projection matrix)");
    }
    const TextRow& row = *it->second;
    ExpectColumns(path, row, 13, (key + " p00 ... p23").c_str());
    for (int i = 0; i < 12; ++i) p[cam][i] = ParseDoubleField(path, row, i + 1, key.c_str());
  }
  const int p0_line = by_key["P0:"]->line, p1_line = by_key["P1:"]->line;
  p0_line_ = p0_line;
  p1_line_ = p1_line;
  p1_fx_ = p[1][0];
  PinholeStereo& rect = info_.calibration.rectified;
  rect.fx = p[0][0];
  rect.fy = p[0][5];
  rect.cx = p[0][2];
  rect.cy = p[0][6];
  if (!(rect.fx > 0) || !(rect.fy > 0)) {
    throw Error(ErrorCode::kInput, Where(path, p0_line) +
                                       ": P0: focal length fx = " + std::to_string(rect.fx) +
                                       ", fy = " + std::to_string(rect.fy) + ", both must be > 0");
  }
  if (!(p[1][0] > 0)) {
    throw Error(ErrorCode::kInput, Where(path, p1_line) + ": P1: focal length P1[0][0] = " +
                                       std::to_string(p[1][0]) + ", must be > 0");
  }
  rect.baseline_m = -p[1][3] / p[1][0];
  if (!(rect.baseline_m > 0)) {
    throw Error(ErrorCode::kInput,
                Where(path, p1_line) +
                    ": P1: baseline -P1[0][3]/P1[0][0] = " + std::to_string(rect.baseline_m) +
                    " m, must be > 0 (is image_1 the right camera and P1 its projection?)");
  }
  if (!std::isfinite(rect.baseline_m) || rect.baseline_m > kMaxBaselineM) {
    throw Error(ErrorCode::kInput, Where(path, p1_line) + ": P1: baseline -P1[0][3]/P1[0][0] = " +
                                       Number(rect.baseline_m) + " m, expected at most " +
                                       Number(kMaxBaselineM) + " m (a stereo rig, not " +
                                       "a number from another unit or a corrupt file)");
  }
}

void KittiSource::CheckCalibrationAgainstImage(const std::string& path, int width,
                                               int height) const {
  const PinholeStereo& rect = info_.calibration.rectified;
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  const double max_focal = kMaxFocalPerWidth * width;
  for (const auto& [name, value, line] :
       {std::make_tuple("P0: fx", rect.fx, p0_line_), std::make_tuple("P0: fy", rect.fy, p0_line_),
        std::make_tuple("P1: fx (P1[0][0])", p1_fx_, p1_line_)}) {
    if (!(value <= max_focal)) {
      throw Error(ErrorCode::kInput, Where(path, line) + ": " + name + " = " + Number(value) +
                                         " px, expected at most " + Number(kMaxFocalPerWidth) +
                                         " times the image width (" + Number(max_focal) +
                                         " px for the " + size + " images of image_0/)");
    }
  }
  if (!(rect.cx >= 0 && rect.cx <= width) || !(rect.cy >= 0 && rect.cy <= height)) {
    throw Error(ErrorCode::kInput,
                Where(path, p0_line_) + ": P0: principal point (cx, cy) = (" + Number(rect.cx) +
                    ", " + Number(rect.cy) + ") px lies outside the " + size +
                    " images of image_0/: expected 0 <= cx <= " + std::to_string(width) +
                    " and 0 <= cy <= " + std::to_string(height));
  }
}

std::vector<TimedPose> KittiSource::ReadPoses(const std::string& path, size_t expected) {
  TextTableOptions options;
  options.separator = ' ';
  const std::vector<TextRow> rows = ReadTextTable(path, options);
  ExpectConsecutiveLines(path, rows, "one pose (12 numbers)");
  if (rows.size() != expected) {
    throw Error(ErrorCode::kInput, path + ": " + std::to_string(rows.size()) + " poses for the " +
                                       std::to_string(expected) +
                                       " frames of times.txt: expected one pose per frame");
  }
  std::vector<TimedPose> poses(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    ExpectColumns(path, rows[i], 12, "r00 r01 r02 tx r10 r11 r12 ty r20 r21 r22 tz");
    Eigen::Matrix<double, 3, 4> m;
    for (int k = 0; k < 12; ++k) m(k / 4, k % 4) = ParseDoubleField(path, rows[i], k, "pose");
    if (!(m.col(3).cwiseAbs().maxCoeff() <= kMaxPoseTranslationM)) {
      throw Error(ErrorCode::kInput,
                  Where(path, rows[i].line) + ": translation (" + Number(m(0, 3)) + ", " +
                      Number(m(1, 3)) + ", " + Number(m(2, 3)) +
                      ") m, expected each |t| <= " + Number(kMaxPoseTranslationM) + " m");
    }
    const Eigen::Matrix3d r = m.leftCols<3>();
    if (!(r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-3)) {
      throw Error(ErrorCode::kInput,
                  Where(path, rows[i].line) + ": the rotation part is not orthonormal");
    }
    // Re-orthonormalise: the file's 7 significant digits are not quite a rotation.
    poses[i].pose.linear() = Eigen::Quaterniond(r).normalized().toRotationMatrix();
    poses[i].pose.translation() = m.col(3);
  }
  return poses;
}

void KittiSource::Open(const std::string& location) {
  first_.reset();
  sequence_.Clear();
  dir_ = fs::path(location);
  if (dir_.filename().empty()) dir_ = dir_.parent_path();  // trailing '/'
  std::error_code ec;
  if (!fs::is_directory(dir_, ec)) {
    throw Error(ErrorCode::kInput,
                location +
                    ": no such directory (expected PATH/sequences/NN holding image_0/, "
                    "image_1/, calib.txt and times.txt)");
  }
  const std::string sequence = dir_.filename().string();
  const std::string calib_path = (dir_ / "calib.txt").string();
  const std::string times_path = (dir_ / "times.txt").string();

  info_ = SequenceInfo();
  info_.name = "kitti-" + sequence;
  ReadCalibration(calib_path);
  info_.calibration.robot_from_cam =
      StereoCalibration::ForwardLookingRobotFromCam(camera_height_m_);
  // Trajectory files in KITTI's convention: camera 0 relative to the first camera 0, as
  // poses/NN.txt.
  info_.trajectory.frame = "kitti_camera0";
  info_.trajectory.description =
      "KITTI camera 0 (x right, y down, z forward) relative to the first camera 0, as "
      "poses/" +
      sequence + ".txt";
  info_.trajectory.robot_from_body = info_.calibration.robot_from_cam;

  // times.txt: the frame number is the row's position.
  TextTableOptions options;
  options.separator = ' ';
  const std::vector<TextRow> rows = ReadTextTable(times_path, options);
  if (rows.empty()) {
    throw Error(ErrorCode::kInput, times_path + ": no frames (empty sequence)");
  }
  // Not a frame problem that on_error: skip could drop: which frame the rows after it are is lost.
  ExpectConsecutiveLines(times_path, rows, "one time in seconds");
  std::vector<Entry> entries;
  std::vector<int64_t> row_t_ns(rows.size(), 0);
  std::vector<bool> row_ok(rows.size(), false);
  for (size_t i = 0; i < rows.size(); ++i) {
    try {
      ExpectColumns(times_path, rows[i], 1, "time in seconds");
      const double t_s = ParseDoubleField(times_path, rows[i], 0, "time in seconds");
      const int64_t t_ns = SecondsToNs(t_s, Where(times_path, rows[i].line), rows[i].fields[0]);
      if (!entries.empty() && t_ns <= entries.back().t_ns) {
        throw Error(ErrorCode::kInput, Where(times_path, rows[i].line) + ": time " +
                                           rows[i].fields[0] +
                                           " s is not after the previous frame's (line " +
                                           std::to_string(entries.back().times_line) +
                                           "): timestamps must increase strictly");
      }
      Entry e;
      e.number = static_cast<int64_t>(i);
      e.t_ns = t_ns;
      e.times_line = rows[i].line;
      for (int cam = 0; cam < 2; ++cam) {
        const std::string image = ImagePath(cam, e.number);
        if (!fs::is_regular_file(image, ec)) {
          throw Error(ErrorCode::kInput, Where(times_path, e.times_line) + ": frame " +
                                             std::to_string(e.number) + ": image file " + image +
                                             " is missing");
        }
      }
      row_t_ns[i] = t_ns;
      row_ok[i] = true;
      entries.push_back(e);
    } catch (const Error& error) {
      FrameProblem(error.what());
    }
  }

  // Ground truth: left camera poses in the first camera's frame, one row per times.txt row.
  std::string poses_path = poses_path_;
  if (poses_path.empty()) {
    const fs::path guess = dir_.parent_path().parent_path() / "poses" / (sequence + ".txt");
    if (fs::is_regular_file(guess, ec)) poses_path = guess.string();
  }
  std::vector<TimedPose> world_from_robot;  // every pose with a valid time, for the encoders
  if (!poses_path.empty()) {
    const std::vector<TimedPose> world_from_cam = ReadPoses(poses_path, rows.size());
    const Eigen::Isometry3d robot_from_cam = info_.calibration.robot_from_cam;
    const Eigen::Isometry3d cam_from_robot = robot_from_cam.inverse();
    // world_from_robot(0) = I: anchor * world_from_cam(0) * cam_from_robot = I.
    const Eigen::Isometry3d anchor = (world_from_cam[0].pose * cam_from_robot).inverse();
    for (size_t i = 0; i < rows.size(); ++i) {
      if (!row_ok[i]) continue;
      world_from_robot.push_back({row_t_ns[i], anchor * world_from_cam[i].pose * cam_from_robot});
    }
    for (Entry& e : entries) {
      e.world_from_robot_gt = anchor * world_from_cam[e.number].pose * cam_from_robot;
    }
    info_.has_groundtruth = true;
    info_.trajectory.groundtruth_world = true;
    info_.trajectory.file_world_from_source_world = anchor.inverse();
  }

  // The image size comes from the first readable frame.
  while (!entries.empty()) {
    first_ = Load(entries.front());
    if (first_->ok) break;
    FrameProblem(first_->reason);
    first_.reset();
    entries.erase(entries.begin());
  }
  if (entries.empty()) {
    throw Error(ErrorCode::kInput, times_path + ": no usable frames (empty sequence; " +
                                       std::to_string(sequence_.skipped().size()) + " skipped)");
  }
  CheckCalibrationAgainstImage(calib_path, first_->left.cols, first_->left.rows);
  info_.calibration.rectified.width = first_->left.cols;
  info_.calibration.rectified.height = first_->left.rows;
  info_.num_frames = static_cast<int64_t>(entries.size());

  std::vector<WheelOdometrySample> odometry;
  info_.metadata["dataset"] = "kitti odometry (Geiger, Lenz, Urtasun, CVPR 2012)";
  info_.metadata["location"] = dir_.string();
  info_.metadata["calib"] = calib_path;
  info_.metadata["calib_fnv1a"] = HashFile(calib_path);
  info_.metadata["times_fnv1a"] = HashFile(times_path);
  info_.metadata["listed_frames"] = std::to_string(rows.size());
  info_.metadata["camera_height_m"] = std::to_string(camera_height_m_);
  info_.metadata["groundtruth"] = poses_path.empty() ? "none" : poses_path;
  if (!poses_path.empty()) info_.metadata["groundtruth_fnv1a"] = HashFile(poses_path);
  if (simulate_encoders_ && info_.has_groundtruth) {
    std::vector<int64_t> frame_t_ns;
    for (const Entry& e : entries) frame_t_ns.push_back(e.t_ns);
    odometry =
        SimulateEncoders(world_from_robot, EncoderSampleTimes(frame_t_ns, encoder_options_.rate_hz),
                         encoder_options_);
    info_.robot = encoder_options_.robot;
    info_.odometry_simulated = true;
    info_.odometry_note = DescribeSimulatedEncoders(encoder_options_);
    info_.metadata["odometry"] = info_.odometry_note;
  } else if (simulate_encoders_) {
    host_.Warn("kitti: " + dir_.string() +
               ": no ground-truth poses, so no encoders can be simulated; the sequence has no "
               "wheel odometry");
    info_.metadata["odometry"] = "none (no ground truth to simulate encoders from)";
  } else {
    info_.metadata["odometry"] = "none (simulate_encoders: false)";
  }
  std::vector<datasets::FileSequence::Frame> frames;
  frames.reserve(entries.size());
  for (const Entry& e : entries) {
    frames.push_back(
        {e.t_ns, ImagePath(0, e.number), ImagePath(1, e.number), e.world_from_robot_gt});
  }
  sequence_.SetFrames(std::move(frames));
  sequence_.SetOdometry(std::move(odometry));
  host_.Info("kitti: " + dir_.string() + ": " + std::to_string(entries.size()) + " frames, " +
             std::to_string(first_->left.cols) + "x" + std::to_string(first_->left.rows) +
             (info_.has_groundtruth ? ", ground truth " + poses_path : ", no ground truth"));
}

bool KittiSource::Next(SourceFrame* out) {
  return sequence_.Next(
      [this](size_t index, cv::Mat* left, cv::Mat* right, std::string* reason) {
        if (index == 0 && first_) {
          const bool ok = first_->ok;
          *left = first_->left;
          *right = first_->right;
          first_.reset();
          return ok;
        }
        const datasets::FileSequence::Frame& f = sequence_.frames()[index];
        return ReadPair(f.left_path, f.right_path, left, right, reason);
      },
      &info_.calibration, out);
}

}  // namespace
}  // namespace stereobench

STEREOBENCH_REGISTER_PLUGIN(stereobench::KittiSource, "kitti", "1.0.0",
                            "KITTI odometry sequence (PATH/sequences/NN), encoders simulated from "
                            "ground truth",
                            stereobench::kParams, SB_FLAG_NONE)
