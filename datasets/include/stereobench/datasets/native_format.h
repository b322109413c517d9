// The native recorded format of stereobench (specified in datasets/README.md): a directory with
// calib.yaml, robot.yaml, metadata.yaml, left/ and right/ PNG images, frames.csv, odometry.csv
// (wheel ticks) or odometry_pose.csv (odometry poses, as nav_msgs/Odometry gives them) and
// groundtruth.csv.
//
// NativeWriter records incrementally and crash-safely: a killed recording replays every frame
// but at most the last. NativeReader checks everything on Open and reports each problem as
// "file:line: what was expected, what was found". NativePlayer turns a reader into the frames of
// a stereobench::Source (used by the `native` and `synthetic` source plugins).
#ifndef STEREOBENCH_DATASETS_NATIVE_FORMAT_H_
#define STEREOBENCH_DATASETS_NATIVE_FORMAT_H_

#include "stereobench/interfaces.h"
#include "stereobench/types.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace stereobench {
namespace datasets {

// metadata.yaml: top-level scalars and one `parameters` mapping. Keys are written in this order.
struct NativeMetadata {
  std::vector<std::pair<std::string, std::string>> fields;      // generator, scenario, seed, notes
  std::vector<std::pair<std::string, std::string>> parameters;  // every generator parameter
};

// The text of calib.yaml / robot.yaml / metadata.yaml for the given values (what the writer
// writes; exposed for converters and tests).
std::string CalibrationToYaml(const StereoCalibration& calibration);
std::string RobotToYaml(const RobotModel& robot);
std::string MetadataToYaml(const NativeMetadata& metadata);

// Parsers of the same files; `file` names the file in messages. They throw Error(kInput)
// "file:line: key: expected ..., got ..." (line 1-based).
StereoCalibration ParseCalibrationYaml(const std::string& text, const std::string& file);
RobotModel ParseRobotYaml(const std::string& text, const std::string& file);
// Flattens metadata.yaml: top-level scalars by key, `parameters.x` for the parameters mapping.
std::map<std::string, std::string> ParseMetadataYaml(const std::string& text,
                                                     const std::string& file);

struct NativeWriterOptions {
  int png_compression = 1;  // zlib level for the PNGs, 0..9 (1 = fast)
  // Huffman-only zlib strategy: camera-like (noisy) images gain nothing from LZ matching, so this
  // is about 30% faster and 15% smaller than the default strategy on them.
  bool png_huffman_only = true;
  bool fsync_each_frame = false;  // fsync images and CSV files per frame (slow; power-loss safe)
  // groundtruth.csv with every double in its shortest exact form (%.15g..%.17g) instead of 9
  // decimals for positions and 12 for quaternions, and the rotation matrix r00..r22 after qw
  // (a quaternion does not give a matrix back bit for bit): `dataset import` keeps another
  // dataset's ground truth exactly as the source gave it. The reader takes both forms.
  bool groundtruth_full_precision = false;
};

// Records one sequence. The constructor creates `dir`, left/ and right/, writes calib.yaml,
// robot.yaml (when `robot` is given) and metadata.yaml atomically, and opens the CSV files with
// their headers. Each AppendFrame writes both PNGs to a temporary name, renames them into place
// and only then appends and flushes the frames.csv line naming them. Throws Error(kIo) naming the
// file on any write failure; Error(kInput) when `dir` already holds a frames.csv.
class NativeWriter {
 public:
  NativeWriter(const std::string& dir, const StereoCalibration& calibration,
               const std::optional<RobotModel>& robot, const NativeMetadata& metadata,
               const NativeWriterOptions& options = {});
  ~NativeWriter();  // closes the files (errors at that point are ignored; call Close to see them)
  NativeWriter(const NativeWriter&) = delete;
  NativeWriter& operator=(const NativeWriter&) = delete;

  // Appends frame number frames_written() at t_ns (strictly increasing). Both images CV_8UC1 of
  // the calibration's size. Throws Error(kInput) on a wrong image or timestamp.
  void AppendFrame(int64_t t_ns, const cv::Mat& left, const cv::Mat& right);
  // Appends encoder samples / ground-truth poses (t_ns strictly increasing within each file).
  // Written through the same flush as the next AppendFrame (or Close).
  void AppendOdometry(const WheelOdometrySample& sample);
  void AppendGroundTruth(const TimedPose& world_from_robot);
  // Appends an odometry pose (odometry_pose.csv, created at the first sample: a sequence without
  // pose odometry has no such file). Every double in its shortest exact form, the rotation
  // matrix beside the quaternion, so the reader gives the sample back bit for bit. Throws
  // Error(kInput) on a t_ns not after the previous sample's or a value that is not finite.
  void AppendPoseOdometry(const PoseOdometrySample& sample);
  // Flushes and closes every file. Further appends throw.
  void Close();

  int64_t frames_written() const { return frames_written_; }
  const std::string& dir() const { return dir_; }

 private:
  void Flush();

  std::string dir_;
  StereoCalibration calibration_;
  NativeWriterOptions options_;
  std::FILE* frames_ = nullptr;
  std::FILE* odometry_ = nullptr;
  std::FILE* groundtruth_ = nullptr;
  std::FILE* pose_odometry_ = nullptr;
  int64_t frames_written_ = 0;
  int64_t last_frame_t_ns_ = 0;
  int64_t last_odometry_t_ns_ = 0;
  int64_t last_groundtruth_t_ns_ = 0;
  int64_t last_pose_odometry_t_ns_ = 0;
  bool any_pose_odometry_ = false;
  bool any_odometry_ = false;
  bool any_groundtruth_ = false;
};

enum class OnError {
  kFail,  // throw on the first bad frame (default)
  kSkip,  // drop the bad frame, record the reason (NativeReader::skipped())
};

struct NativeReadOptions {
  OnError on_error = OnError::kFail;
  // Check at Open that every listed image exists and has the calibration's size (reads the PNG
  // header only). Decoding errors are found when a frame is read.
  bool check_images = true;
};

// One line of frames.csv.
struct NativeFrameEntry {
  int64_t t_ns = 0;
  std::string left;   // path relative to the sequence directory
  std::string right;  // path relative to the sequence directory
  int line = 0;       // line in frames.csv, for messages
};

// Reads a native sequence. Open (the constructor) reads and checks every text file and, unless
// disabled, every image header. Problems are reported as Error(kInput) naming file and line:
// missing or unreadable image, left/right size mismatch or a size different from calib.yaml,
// non-monotonic or duplicate timestamps, a CSV row with the wrong column count or a non-number,
// a listed frame whose file is missing, non-positive focal length or baseline, an empty sequence;
// in odometry_pose.csv a quaternion that is not a unit one, a rotation matrix that is not the
// quaternion's, a covariance of the wrong size, a twist with some components
// only, wheel ticks and odometry poses in the same sequence.
// With OnError::kSkip, bad frames are dropped and their reasons kept instead. A last line of a CSV
// file that is cut short (no final newline and not parseable) is ignored: it is the trace of a
// killed recording.
class NativeReader {
 public:
  explicit NativeReader(const std::string& dir, const NativeReadOptions& options = {});

  const std::string& dir() const { return dir_; }
  const NativeReadOptions& options() const { return options_; }
  const StereoCalibration& calibration() const { return calibration_; }
  const std::optional<RobotModel>& robot() const { return robot_; }
  const std::map<std::string, std::string>& metadata() const { return metadata_; }
  const std::vector<NativeFrameEntry>& frames() const { return frames_; }
  const std::vector<WheelOdometrySample>& odometry() const { return odometry_; }
  const std::vector<TimedPose>& groundtruth() const { return groundtruth_; }
  const std::vector<PoseOdometrySample>& pose_odometry() const { return pose_odometry_; }
  // "file:line: reason" of each dropped frame (kSkip) and each ignored truncated line.
  const std::vector<std::string>& skipped() const { return skipped_; }

  // Decodes the images of frame `i` into `left` and `right` (CV_8UC1). Throws Error(kInput)
  // "path: cannot decode" or a size error naming the file.
  void LoadImages(size_t i, cv::Mat* left, cv::Mat* right) const;
  // Encoder samples with after_t_ns < t_ns <= upto_t_ns.
  std::vector<WheelOdometrySample> OdometryBetween(int64_t after_t_ns, int64_t upto_t_ns) const;
  // Odometry poses with after_t_ns < t_ns <= upto_t_ns.
  std::vector<PoseOdometrySample> PoseOdometryBetween(int64_t after_t_ns, int64_t upto_t_ns) const;
  // Ground truth at t_ns: the exact sample, else interpolated between its neighbours (linear in
  // translation, slerp in rotation); nullopt outside the ground truth's time span or without one.
  std::optional<Eigen::Isometry3d> GroundTruthAt(int64_t t_ns) const;

 private:
  std::string dir_;
  NativeReadOptions options_;
  StereoCalibration calibration_;
  std::optional<RobotModel> robot_;
  std::map<std::string, std::string> metadata_;
  std::vector<NativeFrameEntry> frames_;
  std::vector<WheelOdometrySample> odometry_;
  std::vector<TimedPose> groundtruth_;
  std::vector<PoseOdometrySample> pose_odometry_;
  std::vector<std::string> skipped_;
};

// Replays a NativeReader as Source frames: SourceFrame::odometry (and pose_odometry) gets the
// samples in (previous frame t, this frame t] (the first frame every sample up to its time), and
// world_from_robot_gt the ground truth at frame time. In kSkip mode a frame whose images fail to
// decode is dropped (and recorded) and the next one is returned.
class NativePlayer {
 public:
  NativePlayer(const std::string& dir, const NativeReadOptions& options);

  // Fills name, calibration, robot, has_pose_odometry, has_groundtruth, odometry_simulated/note
  // (from metadata.yaml keys `odometry_simulated` and `odometry_note`), num_frames, trajectory (the
  // trajectory_* keys, TrajectoryConventionFromMetadata) and metadata (every metadata.yaml entry
  // plus `path`).
  const SequenceInfo& Info() const { return info_; }
  bool Next(SourceFrame* out);
  std::vector<std::string> Skipped() const;

  SequenceInfo* mutable_info() { return &info_; }
  const NativeReader& reader() const { return reader_; }

 private:
  NativeReader reader_;
  SequenceInfo info_;
  size_t next_ = 0;
  int64_t emitted_ = 0;
  bool have_prev_ = false;
  int64_t prev_t_ns_ = 0;
  std::vector<std::string> decode_skipped_;
};

// The frame of a sequence's trajectory files (SequenceInfo::trajectory) as metadata.yaml keys:
// trajectory_frame, trajectory_description, trajectory_robot_from_body and
// trajectory_file_world_from_source_world (16 numbers each, a 4x4 row-major matrix in shortest
// exact form), trajectory_groundtruth_world (true | false). `dataset import` writes them so that
// a run on the imported folder writes its files in the original dataset's convention.
void TrajectoryConventionToMetadata(const TrajectoryConvention& convention,
                                    NativeMetadata* metadata);
// The convention those keys give; without trajectory_frame the default (robot frame, relative to
// the first frame). Throws Error(kInput) "FILE: KEY: expected ..." on a malformed value.
TrajectoryConvention TrajectoryConventionFromMetadata(
    const std::map<std::string, std::string>& metadata, const std::string& file);

// "on_error" parameter text ("fail" | "skip", any case) to OnError; throws Error(kConfig).
OnError ParseOnError(const std::string& text);

}  // namespace datasets
}  // namespace stereobench

#endif  // STEREOBENCH_DATASETS_NATIVE_FORMAT_H_
