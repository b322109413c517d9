// The `live` source plugin: a stereo camera through cv::VideoCapture plus wheel encoders over a
// serial port or UDP, optionally recorded into the native format as the frames are delivered.
// See README.md in this folder for the specs, the protocols and the clock.
#include "camera_capture.h"
#include "odometry_protocol.h"
#include "odometry_reader.h"
#include "stereobench/datasets/native_format.h"
#include "stereobench/datasets/rectification.h"
#include "stereobench/kinematics.h"
#include "stereobench/plugin.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <poll.h>
#include <sstream>
#include <unistd.h>

namespace {

using stereobench::Error;
using stereobench::ErrorCode;
namespace ds = stereobench::datasets;
namespace live = stereobench::live;

std::string ReadText(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw Error(ErrorCode::kInput, path + ": cannot read the " + what + " file (live source '" +
                                       what + "' parameter)");
  }
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The calibration exactly as a recording stores it and a replay reads it back: parsing the text
// the writer produces until it no longer changes makes the live run and its replay use
// bit-identical numbers (robot_from_cam goes through a quaternion in calib.yaml).
stereobench::StereoCalibration Canonical(std::string text) {
  stereobench::StereoCalibration calibration;
  for (int i = 0; i < 4; ++i) {
    calibration = ds::ParseCalibrationYaml(text, "calib.yaml");
    const std::string again = ds::CalibrationToYaml(calibration);
    if (again == text) break;
    text = again;
  }
  return calibration;
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

class LiveSource : public stereobench::Source {
 public:
  LiveSource(const stereobench::ParamValues& p, const stereobench::HostServices& host)
      : host_(host), params_(p) {
    odometry_text_ = p.GetString("odometry");
    calib_path_ = p.GetString("calib");
    robot_path_ = p.GetString("robot");
    record_dir_ = p.GetString("record");
    capture_options_.width_px = static_cast<int>(p.GetInt("width"));
    capture_options_.height_px = static_cast<int>(p.GetInt("height"));
    capture_options_.fps = p.GetDouble("fps");
    capture_options_.exposure = p.GetDouble("exposure");
    capture_options_.max_skew_ns = static_cast<int64_t>(p.GetDouble("max_skew_ms") * 1e6);
    capture_options_.realtime = p.GetBool("realtime");
    capture_options_.now_ns = host.now_ns;
    duration_ns_ = static_cast<int64_t>(p.GetDouble("duration_s") * 1e9);
    frame_timeout_ns_ = static_cast<int64_t>(p.GetDouble("frame_timeout_s") * 1e9);
    stop_fd_ = static_cast<int>(p.GetInt("stop_fd"));
    status_fd_ = static_cast<int>(p.GetInt("status_fd"));
    status_period_ns_ = static_cast<int64_t>(p.GetDouble("status_period_s") * 1e9);
  }

  ~LiveSource() override {
    try {
      Finish();
    } catch (const std::exception& e) {
      host_.Warn(std::string("live: closing: ") + e.what());
    } catch (...) {
    }
  }

  void Open(const std::string& location) override {
    capture_options_.camera = live::ParseCameraSpec(location);
    const live::OdometrySpec odometry = live::ParseOdometrySpec(odometry_text_);
    const bool with_odometry = odometry.transport != live::OdometryTransport::kNone;

    if (calib_path_.empty()) {
      throw Error(ErrorCode::kConfig,
                  "live: the calib parameter is required: a calib.yaml in the native format "
                  "(datasets/README.md), rectified or with a raw model (--calib FILE)");
    }
    stereobench::StereoCalibration calibration =
        ds::ParseCalibrationYaml(ReadText(calib_path_, "calib"), calib_path_);
    std::string rectification = "none: calib.yaml describes rectified images";
    if (calibration.raw) {
      PrepareRectification(&calibration);
      rectification = "cv::stereoRectify (alpha 0, CALIB_ZERO_DISPARITY) of calib.yaml's raw model";
    } else {
      input_width_ = calibration.rectified.width;
      input_height_ = calibration.rectified.height;
    }
    calibration.raw.reset();  // the frames handed out are rectified
    info_.calibration = Canonical(ds::CalibrationToYaml(calibration));

    if (with_odometry) {
      if (robot_path_.empty()) {
        throw Error(ErrorCode::kConfig,
                    "live: odometry '" + odometry_text_ +
                        "' needs the robot model: set robot to a robot.yaml (--robot FILE)");
      }
      const stereobench::RobotModel robot =
          ds::ParseRobotYaml(ReadText(robot_path_, "robot"), robot_path_);
      info_.robot = ds::ParseRobotYaml(ds::RobotToYaml(robot), "robot.yaml");
    }

    info_.name = "live";
    info_.num_frames = -1;
    auto& m = info_.metadata;
    m["camera"] = location;
    m["odometry"] = with_odometry ? odometry_text_ : "none";
    m["calib"] = calib_path_;
    if (with_odometry) m["robot"] = robot_path_;
    m["rectification"] = rectification;
    m["clock"] =
        "host monotonic clock at arrival for the camera" +
        std::string(!with_odometry ? ""
                    : odometry.clock == live::OdometryClock::kHost
                        ? " and the encoders"
                        : "; encoders stamped by the device (clock=device, t_us on the host's "
                          "monotonic clock)");
    if (!record_dir_.empty()) m["record"] = record_dir_;

    // Encoders first, so that the first frame finds the samples that precede it.
    if (with_odometry) odometry_ = std::make_unique<live::OdometryReader>(odometry, host_.now_ns);
    capture_ = std::make_unique<live::StereoCapture>(capture_options_);
    m["realtime"] = capture_->live() ? "true (device or stream)"
                                     : (capture_options_.realtime ? "true" : "false (replay)");
    if (!capture_->live()) m["pacing_fps"] = Fixed(capture_->pacing_fps(), 3);
    m["frame_policy"] =
        capture_->live() || capture_options_.realtime
            ? "newest wins: when the pipeline is slower than the camera, Next() returns the "
              "newest pair and drops the older ones (counted in skipped_frames)"
            : "every frame (replay: the capture waits for the pipeline)";

    if (!record_dir_.empty()) {
      ds::NativeMetadata meta;
      meta.fields = {{"generator", "stereobench-live"},
                     {"generator_version", "1"},
                     {"name", "live"},
                     {"camera", location},
                     {"odometry", m["odometry"]},
                     {"clock", m["clock"]},
                     {"frame_policy", m["frame_policy"]},
                     {"rectification", rectification},
                     {"odometry_simulated", "false"},
                     {"notes",
                      "recorded by the live source: every frame delivered to the pipeline (after "
                      "rectification) and every encoder sample"}};
      for (const auto& [key, value] : params_.values()) {
        meta.parameters.emplace_back(key, stereobench::FormatParamValue(value));
      }
      writer_ =
          std::make_unique<ds::NativeWriter>(record_dir_, info_.calibration, info_.robot, meta);
    }
    open_ns_ = host_.now_ns();
    last_frame_wall_ns_ = open_ns_;
    last_status_ns_ = open_ns_;
  }

  const stereobench::SequenceInfo& Info() const override { return info_; }

  bool Next(stereobench::SourceFrame* out) override {
    if (capture_ == nullptr) throw Error(ErrorCode::kInternal, "live: Open() was not called");
    if (finished_) return false;
    live::RawPair pair;
    while (true) {
      if (StopRequested()) {
        Finish();
        return false;
      }
      const live::StereoCapture::Result r = capture_->Take(50, &pair);
      if (r == live::StereoCapture::Result::kPair) break;
      if (r == live::StereoCapture::Result::kEnd) {
        const std::string failure = capture_->failure();
        if (!failure.empty()) {
          notes_.push_back("live: " + failure);
          host_.Warn("live: " + failure + "; ending the run");
        }
        Finish();
        return false;
      }
      const int64_t now = host_.now_ns();
      if (frame_timeout_ns_ > 0 && now - last_frame_wall_ns_ > frame_timeout_ns_) {
        throw Error(ErrorCode::kInput, "live: camera '" + info_.metadata.at("camera") +
                                           "': no frame for " +
                                           Fixed((now - last_frame_wall_ns_) * 1e-9, 1) +
                                           " s (frame_timeout_s): is it streaming?");
      }
      Status(false);
    }
    last_frame_wall_ns_ = host_.now_ns();

    stereobench::StereoFrame& frame = out->frame;
    frame.index = delivered_;
    frame.t_ns = pair.t_ns;
    frame.calibration = &info_.calibration;
    ToRectifiedGray(pair, &frame.left, &frame.right);
    out->world_from_robot_gt.reset();
    out->odometry.clear();
    if (odometry_) {
      odometry_->TakeUpTo(prev_t_ns_, frame.t_ns, delivered_ == 0, &out->odometry);
    }
    if (writer_) {
      // Samples before the frame line: a killed recording never shows a frame without them.
      for (const stereobench::WheelOdometrySample& s : out->odometry) writer_->AppendOdometry(s);
      writer_->AppendFrame(frame.t_ns, frame.left, frame.right);
    }
    TrackEncoderPose(out->odometry);
    if (delivered_ == 0) first_delivery_ns_ = last_frame_wall_ns_;
    ++delivered_;
    prev_t_ns_ = frame.t_ns;
    Status(false);
    return true;
  }

  std::vector<std::string> Skipped() const override {
    std::vector<std::string> out;
    if (capture_) {
      const live::CaptureStats c = capture_->stats();
      const bool newest_wins = capture_->live() || capture_options_.realtime;
      out.push_back("live camera: " + std::to_string(c.dropped) + " of " +
                    std::to_string(c.captured) + " captured pairs dropped (" +
                    (newest_wins ? "newest wins: dropped while the pipeline was busy"
                                 : "replay: every pair delivered") +
                    "); " + std::to_string(c.unpaired) +
                    " images without a partner within max_skew_ms");
    }
    if (odometry_) {
      const live::OdometryStats o = odometry_->stats();
      out.push_back("live odometry: " + std::to_string(o.parse.good) + " good packets, " +
                    std::to_string(o.dropped()) + " dropped (" + std::to_string(o.parse.malformed) +
                    " malformed, " + std::to_string(o.parse.overlong) + " overlong, " +
                    std::to_string(o.parse.bad_checksum) + " bad checksum, " +
                    std::to_string(o.parse.bad_length) + " bad length, " +
                    std::to_string(o.parse.truncated) + " truncated, " +
                    std::to_string(o.non_monotonic) + " non-monotonic, " + std::to_string(o.late) +
                    " late), " + std::to_string(o.parse.skipped_bytes) + " noise bytes");
      const std::string failure = odometry_->failure();
      if (!failure.empty()) out.push_back("live odometry: " + failure);
    }
    out.insert(out.end(), notes_.begin(), notes_.end());
    return out;
  }

 private:
  void PrepareRectification(stereobench::StereoCalibration* calibration) {
    rectifier_ = ds::StereoRectifier::FromRaw(*calibration->raw, calib_path_ + ": raw");
    calibration->rectified = rectifier_->rectified();
    input_width_ = rectifier_->rectified().width;
    input_height_ = rectifier_->rectified().height;
  }

  static void ToGray(const cv::Mat& in, cv::Mat* out) {
    if (in.type() == CV_8UC1) {
      *out = in;  // shares the capture's buffer: no copy
    } else if (in.type() == CV_8UC3) {
      cv::cvtColor(in, *out, cv::COLOR_BGR2GRAY);
    } else if (in.type() == CV_8UC4) {
      cv::cvtColor(in, *out, cv::COLOR_BGRA2GRAY);
    } else {
      throw Error(ErrorCode::kInput, "live: camera delivers images of OpenCV type " +
                                         std::to_string(in.type()) +
                                         "; expected 8-bit gray, BGR or BGRA");
    }
  }

  void ToRectifiedGray(const live::RawPair& pair, cv::Mat* left, cv::Mat* right) {
    cv::Mat l, r;
    if (capture_options_.camera.side_by_side) {
      if (pair.left.cols % 2 != 0) {
        throw Error(ErrorCode::kInput, "live: side-by-side frame of odd width " +
                                           std::to_string(pair.left.cols) +
                                           ": expected left | right halves of equal width");
      }
      const int half = pair.left.cols / 2;
      ToGray(pair.left.colRange(0, half), &l);
      ToGray(pair.left.colRange(half, 2 * half), &r);
      // A gray ROI is not continuous; the pipeline and the recorder get their own buffers.
      if (!l.isContinuous()) l = l.clone();
      if (!r.isContinuous()) r = r.clone();
    } else {
      ToGray(pair.left, &l);
      ToGray(pair.right, &r);
    }
    for (const cv::Mat* m : {&l, &r}) {
      if (m->cols != input_width_ || m->rows != input_height_) {
        throw Error(ErrorCode::kInput,
                    "live: camera '" + info_.metadata.at("camera") + "' delivers " +
                        std::to_string(m->cols) + "x" + std::to_string(m->rows) +
                        " images (per eye), " + calib_path_ + " is for " +
                        std::to_string(input_width_) + "x" + std::to_string(input_height_) +
                        ": set width/height or use the calibration of this resolution");
      }
    }
    if (rectifier_) {
      // The sizes were checked above; Rectify only fails on a size.
      std::string problem;
      if (!rectifier_->Rectify(0, l, left, &problem) ||
          !rectifier_->Rectify(1, r, right, &problem)) {
        throw Error(ErrorCode::kInternal, "live: rectification: " + problem);
      }
    } else {
      *left = l;
      *right = r;
    }
  }

  bool StopRequested() const {
    if (duration_ns_ > 0 && host_.now_ns() - open_ns_ >= duration_ns_) return true;
    if (stop_fd_ < 0) return false;
    pollfd fd = {stop_fd_, POLLIN, 0};
    return ::poll(&fd, 1, 0) > 0 && (fd.revents & (POLLIN | POLLHUP | POLLERR)) != 0;
  }

  void TrackEncoderPose(const std::vector<stereobench::WheelOdometrySample>& samples) {
    if (!info_.robot || samples.empty()) return;
    if (have_last_sample_) {
      world_from_robot_enc_ = world_from_robot_enc_ *
                              stereobench::IntegrateOdometry(*info_.robot, last_sample_, samples);
    } else if (samples.size() > 1) {
      const std::vector<stereobench::WheelOdometrySample> rest(samples.begin() + 1, samples.end());
      world_from_robot_enc_ = stereobench::IntegrateOdometry(*info_.robot, samples.front(), rest);
    }
    last_sample_ = samples.back();
    have_last_sample_ = true;
  }

  // One status line on status_fd: redrawn in place on a terminal, one line per period otherwise.
  void Status(bool final) {
    if (status_fd_ < 0 || capture_ == nullptr) return;
    const int64_t now = host_.now_ns();
    if (!final && now - last_status_ns_ < status_period_ns_) return;
    last_status_ns_ = now;
    const live::CaptureStats c = capture_->stats();
    const double out_fps = delivered_ > 1 && last_frame_wall_ns_ > first_delivery_ns_
                               ? (delivered_ - 1) * 1e9 / (last_frame_wall_ns_ - first_delivery_ns_)
                               : 0.0;
    char line[512];
    int n = std::snprintf(line, sizeof(line),
                          "live %.1f s  in %.1f fps  out %.1f fps  frames %lld  dropped %lld",
                          (now - open_ns_) * 1e-9, c.capture_fps, out_fps,
                          static_cast<long long>(delivered_), static_cast<long long>(c.dropped));
    if (odometry_ && n > 0 && n < static_cast<int>(sizeof(line))) {
      const live::OdometryStats o = odometry_->stats();
      double x = 0, y = 0, yaw = 0;
      stereobench::PlanarFromPose(world_from_robot_enc_, &x, &y, &yaw);
      n += std::snprintf(line + n, sizeof(line) - n,
                         "  odom %lld ok %lld bad  encoder pose x %.2f m y %.2f m yaw %.1f deg",
                         static_cast<long long>(o.parse.good), static_cast<long long>(o.dropped()),
                         x, y, yaw * 180.0 / M_PI);
    }
    const bool tty = ::isatty(status_fd_) == 1;
    std::string text = (tty ? "\r" : "") + std::string(line) + (tty ? "\033[K" : "");
    if (!tty || final) text += "\n";
    if (::write(status_fd_, text.data(), text.size()) < 0) {
      status_fd_ = -1;  // the status line is best effort: a closed fd just ends it
    }
  }

  // Ends capture and encoder input, records the samples after the last frame and closes the
  // recording. Idempotent.
  void Finish() {
    if (finished_) return;
    finished_ = true;
    if (capture_) capture_->Stop();
    if (odometry_) odometry_->Stop();
    if (writer_) {
      if (odometry_) {
        std::vector<stereobench::WheelOdometrySample> rest;
        odometry_->TakeAll(&rest);
        for (const stereobench::WheelOdometrySample& s : rest) {
          if (delivered_ == 0 || s.t_ns > prev_t_ns_) writer_->AppendOdometry(s);
        }
      }
      writer_->Close();
    }
    Status(true);
  }

  stereobench::HostServices host_;
  stereobench::ParamValues params_;
  std::string odometry_text_, calib_path_, robot_path_, record_dir_;
  live::CaptureOptions capture_options_;
  int64_t duration_ns_ = 0;
  int64_t frame_timeout_ns_ = 0;
  int stop_fd_ = -1;
  int status_fd_ = -1;
  int64_t status_period_ns_ = 500'000'000;

  stereobench::SequenceInfo info_;
  // Set when calib.yaml has a raw model: the frames are rectified before anyone sees them.
  std::optional<ds::StereoRectifier> rectifier_;
  int input_width_ = 0, input_height_ = 0;

  std::unique_ptr<live::OdometryReader> odometry_;
  std::unique_ptr<live::StereoCapture> capture_;
  std::unique_ptr<ds::NativeWriter> writer_;

  bool finished_ = false;
  int64_t delivered_ = 0;
  int64_t prev_t_ns_ = 0;
  int64_t open_ns_ = 0;
  int64_t last_frame_wall_ns_ = 0;
  int64_t first_delivery_ns_ = 0;
  int64_t last_status_ns_ = 0;
  bool have_last_sample_ = false;
  stereobench::WheelOdometrySample last_sample_;
  Eigen::Isometry3d world_from_robot_enc_ = Eigen::Isometry3d::Identity();
  std::vector<std::string> notes_;
};

const StereobenchParamSpec kParams[] = {
    stereobench::StringParam("odometry", "",
                             "encoder input: serial:/dev/ttyUSB0?baud=115200&protocol=line, "
                             "udp:ADDRESS:PORT?protocol=binary, or empty for none (keys: "
                             "protocol line|binary, bits 16|32|64, clock host|device, baud)"),
    stereobench::StringParam("calib", "",
                             "calib.yaml (native format): rectified, or with a raw model that "
                             "the source rectifies (required)"),
    stereobench::StringParam("robot", "",
                             "robot.yaml (native format): wheel model, required with odometry"),
    stereobench::IntParam("width", 0, 0, 16384, "px",
                          "capture width requested from devices (whole frame when side by "
                          "side); 0 = the device's default"),
    stereobench::IntParam("height", 0, 0, 16384, "px",
                          "capture height requested from devices; 0 = the device's default"),
    stereobench::DoubleParam("fps", 0, 0, 1000, "Hz",
                             "frame rate requested from devices, pacing rate of files; 0 = "
                             "their own (30 when a file has none)"),
    stereobench::DoubleParam("exposure", -1, -1, 1e6, "",
                             "manual exposure as CAP_PROP_EXPOSURE in the driver's units (V4L2: "
                             "100 us); -1 = leave the device's setting"),
    stereobench::DoubleParam("max_skew_ms", 10, 0, 1000, "ms",
                             "two devices: largest arrival-time difference of a left/right pair"),
    stereobench::BoolParam("realtime", true,
                           "files: pace at their frame rate, newest pair wins when the pipeline "
                           "is slower; false = every frame as fast as the pipeline takes them "
                           "(replay). Devices and streams are always real time"),
    stereobench::DoubleParam("duration_s", 0, 0, 1e7, "s",
                             "end the sequence this long after opening; 0 = until the stream ends "
                             "or a stop"),
    stereobench::DoubleParam("frame_timeout_s", 5, 0, 3600, "s",
                             "fail when no frame arrives for this long; 0 = wait forever"),
    stereobench::StringParam("record", "",
                             "record the delivered frames and every encoder sample into this "
                             "directory (native format, crash-safe); empty = no recording"),
    stereobench::IntParam("stop_fd", -1, -1, 1 << 20, "",
                          "file descriptor that ends the sequence once readable (stereobench live "
                          "passes one its SIGINT handler writes); -1 = none"),
    stereobench::IntParam("status_fd", -1, -1, 1 << 20, "",
                          "file descriptor for the live status line (2 = stderr); -1 = none"),
    stereobench::DoubleParam("status_period_s", 0.5, 0.05, 3600, "s", "period of the status line"),
};

}  // namespace

STEREOBENCH_REGISTER_PLUGIN(LiveSource, "live", "1.0.0",
                            "live stereo camera (cv::VideoCapture: devices, files, image "
                            "sequences, streams) with wheel encoders over serial or UDP, "
                            "optionally recorded in the native format",
                            kParams, SB_FLAG_NONE)
