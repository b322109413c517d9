// A ROS bag as a stereobench sequence: topic choice, calibration, pairing, odometry, ground truth
// and the `dataset info` listing.
#include "rosbag_internal.h"
#include "stereobench/datasets/rosbag.h"
#include "stereobench/datasets/simulated_encoders.h"
#include "stereobench/error.h"
#include "stereobench/kinematics.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace stereobench {
namespace datasets {
namespace {

namespace fs = std::filesystem;
using internal::Num;
using internal::Printable;

constexpr char kImage[] = "sensor_msgs/Image";
constexpr char kCompressed[] = "sensor_msgs/CompressedImage";
constexpr char kCameraInfo[] = "sensor_msgs/CameraInfo";
constexpr char kJointState[] = "sensor_msgs/JointState";
constexpr char kOdometry[] = "nav_msgs/Odometry";
constexpr char kPoseStamped[] = "geometry_msgs/PoseStamped";
constexpr char kTfMessage[] = "tf2_msgs/TFMessage";
constexpr char kTicks32[] = "std_msgs/Int32MultiArray";
constexpr char kTicks64[] = "std_msgs/Int64MultiArray";

// JointState positions are rounded to this many ticks per revolution when no encoder resolution
// is given: 2^20 per turn is 6 microradians, far below any wheel encoder's.
constexpr double kJointStateTicksPerRev = 1 << 20;

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool Contains(const std::string& text, const char* part) {
  return Lower(text).find(part) != std::string::npos;
}

bool IsImageType(const std::string& t) { return t == kImage || t == kCompressed; }
bool IsTicksType(const std::string& t) { return t == kTicks32 || t == kTicks64; }

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out.empty() ? "none" : out;
}

// The topics of `bag` whose type passes `keep`, as "name (type)".
std::vector<std::string> TopicsWhere(const BagFile& bag, bool (*keep)(const std::string&)) {
  std::vector<std::string> out;
  for (const BagTopic& t : bag.topics()) {
    if (keep(t.type)) out.push_back(t.name);
  }
  return out;
}

// Checks a topic named by a spec key: present, of one of `types`.
void CheckTopic(const BagFile& bag, const char* key, const std::string& name,
                const std::vector<std::string>& types) {
  const int i = bag.FindTopic(name);
  if (i < 0) {
    std::vector<std::string> all;
    for (const BagTopic& t : bag.topics()) all.push_back(t.name);
    throw Error(ErrorCode::kConfig, bag.path() + ": " + key + "=" + Printable(name) +
                                        ": no such topic (topics: " + Join(all) + ")");
  }
  const std::string& type = bag.topics()[i].type;
  if (std::find(types.begin(), types.end(), type) == types.end()) {
    throw Error(ErrorCode::kConfig, bag.path() + ": " + key + "=" + name + ": topic of type " +
                                        Printable(type) + ", expected " + Join(types));
  }
}

// The camera_info beside an image topic: /cam0/image_raw[/compressed] -> /cam0/camera_info.
std::string InfoBeside(const BagFile& bag, const std::string& image_topic) {
  std::string base = image_topic;
  const std::string suffix = "/compressed";
  if (base.size() > suffix.size() &&
      base.compare(base.size() - suffix.size(), suffix.size(), suffix) == 0) {
    base.resize(base.size() - suffix.size());
  }
  const size_t slash = base.rfind('/');
  const std::string info =
      (slash == std::string::npos ? std::string() : base.substr(0, slash)) + "/camera_info";
  const int i = bag.FindTopic(info);
  return i >= 0 && bag.topics()[i].type == kCameraInfo ? info : std::string();
}

// First message of `topic`, decoded as CameraInfo.
RosCameraInfo FirstCameraInfo(const BagFile& bag, const std::string& topic) {
  const int t = bag.FindTopic(topic);
  for (size_t i = 0; i < bag.messages().size(); ++i) {
    if (bag.messages()[i].topic != t) continue;
    try {
      return DecodeCameraInfo(bag.Read(i), bag.topics()[t].encoding);
    } catch (const Error& e) {
      throw Error(ErrorCode::kInput, bag.path() + ": topic " + topic + " message #0: " + e.what());
    }
  }
  throw Error(ErrorCode::kInput, bag.path() + ": topic " + topic + " has no message");
}

Eigen::Isometry3d FromMatx(const cv::Matx33d& r) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) t.linear()(i, j) = r(i, j);
  }
  return t;
}

}  // namespace

RosbagTopics PickRosbagTopics(const BagFile& bag, const RosbagOptions& o) {
  RosbagTopics out;
  const std::vector<std::string> image_types = {kImage, kCompressed};
  if (!o.left.empty()) CheckTopic(bag, "left", o.left, image_types);
  if (!o.right.empty()) CheckTopic(bag, "right", o.right, image_types);
  if (!o.left_info.empty()) CheckTopic(bag, "left_info", o.left_info, {kCameraInfo});
  if (!o.right_info.empty()) CheckTopic(bag, "right_info", o.right_info, {kCameraInfo});

  out.left = o.left;
  out.right = o.right;
  if (out.left.empty() || out.right.empty()) {
    // Cameras: image topics with a camera_info beside them, one per camera_info (a raw Image is
    // preferred to its /compressed twin).
    std::map<std::string, std::string> camera_of_info;
    for (const BagTopic& t : bag.topics()) {
      if (!IsImageType(t.type) || t.name == out.left || t.name == out.right) continue;
      const std::string info = InfoBeside(bag, t.name);
      if (info.empty()) continue;
      auto it = camera_of_info.find(info);
      if (it == camera_of_info.end() ||
          (t.type == kImage && bag.topics()[bag.FindTopic(it->second)].type != kImage)) {
        camera_of_info[info] = t.name;
      }
    }
    std::vector<std::string> cameras;
    for (const auto& [info, image] : camera_of_info) {
      if ((!out.left.empty() && InfoBeside(bag, out.left) == info) ||
          (!out.right.empty() && InfoBeside(bag, out.right) == info)) {
        continue;
      }
      cameras.push_back(image);
    }
    const size_t wanted = (out.left.empty() ? 1 : 0) + (out.right.empty() ? 1 : 0);
    if (cameras.size() != wanted) {
      std::vector<std::string> images = TopicsWhere(bag, IsImageType);
      throw Error(ErrorCode::kConfig,
                  bag.path() + ": cannot pick the stereo pair: " + std::to_string(cameras.size()) +
                      " image topics with a camera_info beside them (" + Join(cameras) +
                      "), expected " + std::to_string(wanted) + "; image topics: " + Join(images) +
                      ". Name them: rosbag:BAG?left=TOPIC&right=TOPIC");
    }
    if (wanted == 1) {
      (out.left.empty() ? out.left : out.right) = cameras[0];
    } else {
      // Left or right: the right camera's P[3] = -fx * baseline < 0; else the names.
      const double p3a = FirstCameraInfo(bag, InfoBeside(bag, cameras[0])).P[3];
      const double p3b = FirstCameraInfo(bag, InfoBeside(bag, cameras[1])).P[3];
      int left = -1;
      if (p3a == 0.0 && p3b < 0.0) left = 0;
      if (p3b == 0.0 && p3a < 0.0) left = 1;
      if (left < 0) {
        const bool a_left = Contains(cameras[0], "left"), b_left = Contains(cameras[1], "left");
        const bool a_right = Contains(cameras[0], "right"), b_right = Contains(cameras[1], "right");
        if (a_left && b_right && !a_right && !b_left) left = 0;
        if (b_left && a_right && !b_right && !a_left) left = 1;
      }
      if (left < 0) {
        throw Error(ErrorCode::kConfig,
                    bag.path() + ": cannot tell left from right among " + cameras[0] + " and " +
                        cameras[1] +
                        " (neither camera_info has P[3] = 0 with the other < 0, nor do the "
                        "names say left/right): set left= and right=");
      }
      out.left = cameras[left];
      out.right = cameras[1 - left];
      out.notes.push_back("left = " + out.left + ", right = " + out.right +
                          " (the only stereo pair with camera_info)");
    }
  }
  if (out.left == out.right) {
    throw Error(ErrorCode::kConfig, bag.path() + ": left and right are the same topic " + out.left);
  }
  out.left_info = o.left_info.empty() ? InfoBeside(bag, out.left) : o.left_info;
  out.right_info = o.right_info.empty() ? InfoBeside(bag, out.right) : o.right_info;
  for (const auto& [key, info, image] :
       {std::make_tuple("left_info", out.left_info, out.left),
        std::make_tuple("right_info", out.right_info, out.right)}) {
    if (info.empty()) {
      throw Error(ErrorCode::kConfig, bag.path() + ": no sensor_msgs/CameraInfo topic beside " +
                                          image + ": name it with " + key + "=TOPIC");
    }
  }

  if (!o.odometry.empty()) {
    CheckTopic(bag, "odometry", o.odometry, {kJointState, kTicks32, kTicks64, kOdometry});
    out.odometry = o.odometry;
  } else {
    std::vector<std::string> candidates =
        TopicsWhere(bag, [](const std::string& t) { return t == kJointState || IsTicksType(t); });
    if (candidates.size() == 1) {
      out.odometry = candidates[0];
      out.notes.push_back("odometry = " + out.odometry + " (the only JointState or ticks topic)");
    } else if (candidates.size() > 1) {
      throw Error(ErrorCode::kConfig, bag.path() + ": cannot pick the odometry: " +
                                          Join(candidates) + ": name one with odometry=TOPIC");
    } else {
      const std::vector<std::string> odom =
          TopicsWhere(bag, [](const std::string& t) { return t == kOdometry; });
      // Never picked: nav_msgs/Odometry is as often the ground truth as the robot's odometry.
      out.notes.push_back("odometry: none (no JointState or ticks topic" +
                          (odom.empty() ? std::string(")")
                                        : "; nav_msgs/Odometry " + Join(odom) +
                                              " is read as odometry when named with odometry=)"));
    }
  }

  if (!o.groundtruth.empty()) {
    CheckTopic(bag, "groundtruth", o.groundtruth, {kPoseStamped, kOdometry});
    out.groundtruth = o.groundtruth;
  } else if (o.groundtruth_file.empty()) {
    std::vector<std::string> candidates =
        TopicsWhere(bag, [](const std::string& t) { return t == kPoseStamped; });
    if (candidates.size() == 1) {
      out.groundtruth = candidates[0];
      out.notes.push_back("groundtruth = " + out.groundtruth + " (the only PoseStamped topic)");
    } else if (candidates.size() > 1) {
      throw Error(ErrorCode::kConfig, bag.path() + ": cannot pick the ground truth: " +
                                          Join(candidates) + ": name one with groundtruth=TOPIC");
    }
  }
  if (!out.odometry.empty() && out.odometry == out.groundtruth) {
    throw Error(ErrorCode::kConfig,
                bag.path() + ": odometry and groundtruth are the same topic " + out.odometry);
  }
  return out;
}

// --------------------------------------------------------------------------------------------

RosbagSequence::RosbagSequence(const std::string& path, const RosbagOptions& options)
    : path_(path), options_(options) {
  if (options_.pair_tolerance_ns < 0) {
    throw Error(ErrorCode::kConfig, "pair_tolerance_ms: must be >= 0");
  }
  BagOpenOptions open;
  open.skip_damaged = options_.on_error == OnError::kSkip;
  bag_ = OpenBag(path, open);
  for (const std::string& w : bag_->warnings()) skipped_.push_back(w);
  topics_ = PickRosbagTopics(*bag_, options_);
  ReadCalibration();
  ReadImages();
  ReadOdometry();
  ReadGroundTruth();

  fs::path p(path);
  if (p.filename().empty()) p = p.parent_path();
  info_.name = p.extension() == ".bag" || p.extension() == ".db3" ? p.stem().string()
                                                                  : p.filename().string();
  info_.calibration = calibration_;
  info_.has_groundtruth = !groundtruth_.empty();
  info_.num_frames = static_cast<int64_t>(pairs_.size());
  auto& m = info_.metadata;
  m["path"] = fs::absolute(path).lexically_normal().string();
  m["format"] = "rosbag-" + bag_->Format();
  m["left"] = topics_.left;
  m["right"] = topics_.right;
  m["left_info"] = topics_.left_info;
  m["right_info"] = topics_.right_info;
  if (!topics_.odometry.empty()) m["odometry"] = topics_.odometry;
  if (!topics_.groundtruth.empty()) m["groundtruth"] = topics_.groundtruth;
  if (!options_.groundtruth_file.empty()) m["groundtruth_file"] = options_.groundtruth_file;
  m["unpaired_left"] = std::to_string(unpaired_left_);
  m["unpaired_right"] = std::to_string(unpaired_right_);
  m["pair_tolerance_ns"] = std::to_string(options_.pair_tolerance_ns);
  m["rectified_by_source"] = rectifier_->remaps() ? "true" : "false";
}

std::string RosbagSequence::Where(size_t message) const {
  const BagMessageRef& ref = bag_->messages()[message];
  return bag_->path() + ": topic " + bag_->topics()[ref.topic].name + " message #" +
         std::to_string(ref.index_in_topic);
}

void RosbagSequence::Problem(const std::string& message) {
  if (options_.on_error != OnError::kSkip) {
    throw Error(ErrorCode::kInput, message + " (on_error=skip drops it and goes on)");
  }
  skipped_.push_back(message);
}

void RosbagSequence::ReadCalibration() {
  const RosCameraInfo left = FirstCameraInfo(*bag_, topics_.left_info);
  const RosCameraInfo right = FirstCameraInfo(*bag_, topics_.right_info);
  rectifier_ =
      StereoFromCameraInfo(left, right, options_.rectify,
                           bag_->path() + ": " + topics_.left_info + " and " + topics_.right_info);
  calibration_.rectified = rectifier_->rectified();
  if (rectifier_->remaps()) calibration_.raw = rectifier_->raw();

  // Mounting from /tf_static: base_frame -> ... -> the left camera's frame.
  std::map<std::string, RosTransform> parent_of;
  for (size_t i = 0; i < bag_->messages().size(); ++i) {
    const BagTopic& t = bag_->topics()[bag_->messages()[i].topic];
    if (t.type != kTfMessage || t.name != "/tf_static") continue;
    try {
      for (const RosTransform& tf : DecodeTfMessage(bag_->Read(i), t.encoding)) {
        parent_of[tf.child_frame_id] = tf;
      }
    } catch (const Error& e) {
      Problem(Where(i) + ": " + e.what());
    }
  }
  Eigen::Isometry3d base_from_raw_cam = Eigen::Isometry3d::Identity();
  bool found = false;
  std::string frame = left.header.frame_id;
  if (!frame.empty() && frame[0] == '/') frame = frame.substr(1);
  for (size_t depth = 0; depth < 64 && !frame.empty(); ++depth) {
    if (frame == options_.base_frame) {
      found = true;
      break;
    }
    auto it = parent_of.find(frame);
    if (it == parent_of.end()) break;
    // The first link is taken as it is (a product with the identity could flip a zero's sign).
    base_from_raw_cam = depth == 0 ? it->second.parent_from_child
                                   : it->second.parent_from_child * base_from_raw_cam;
    frame = it->second.header.frame_id;
    if (!frame.empty() && frame[0] == '/') frame = frame.substr(1);
  }
  if (found) {
    calibration_.robot_from_cam =
        rectifier_->remaps() ? base_from_raw_cam * FromMatx(rectifier_->raw_from_rect_left())
                             : base_from_raw_cam;
    topics_.notes.push_back("robot_from_cam from /tf_static (" + options_.base_frame + " -> " +
                            left.header.frame_id + ")");
  } else {
    calibration_.robot_from_cam =
        StereoCalibration::ForwardLookingRobotFromCam(options_.camera_height_m);
    topics_.notes.push_back("robot_from_cam: forward-looking at camera_height_m = " +
                            Num(options_.camera_height_m) + " (no /tf_static path from " +
                            options_.base_frame + " to '" + Printable(left.header.frame_id) + "')");
  }
}

void RosbagSequence::ReadImages() {
  struct Stamped {
    size_t message;
    int64_t t_ns;
  };
  std::vector<Stamped> sides[2];
  const int topic_index[2] = {bag_->FindTopic(topics_.left), bag_->FindTopic(topics_.right)};
  int64_t last[2] = {std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::min()};
  size_t last_message[2] = {0, 0};
  for (size_t i = 0; i < bag_->messages().size(); ++i) {
    const BagMessageRef& ref = bag_->messages()[i];
    for (int s = 0; s < 2; ++s) {
      if (ref.topic != topic_index[s]) continue;
      int64_t t_ns;
      try {
        const RosHeader h = DecodeHeaderOnly(bag_->Read(i), bag_->topics()[ref.topic].encoding);
        // An unstamped driver: the record time is the best there is.
        t_ns = h.stamp_ns != 0 ? h.stamp_ns : ref.t_ns;
      } catch (const Error& e) {
        Problem(Where(i) + ": " + e.what());
        continue;
      }
      if (t_ns <= last[s]) {
        Problem(Where(i) + ": stamp " + std::to_string(t_ns) + " ns is not after the previous " +
                "image's " + std::to_string(last[s]) + " ns (message #" +
                std::to_string(bag_->messages()[last_message[s]].index_in_topic) +
                "): image stamps out of order, the image is dropped");
        continue;
      }
      last[s] = t_ns;
      last_message[s] = i;
      sides[s].push_back({i, t_ns});
    }
  }
  // Pairs: walk both lists in time; a left and a right within the tolerance pair unless the next
  // image of either side is closer to the other.
  const std::vector<Stamped>& l = sides[0];
  const std::vector<Stamped>& r = sides[1];
  const int64_t tol = options_.pair_tolerance_ns;
  auto unpaired = [this](const Stamped& s, bool left) {
    (left ? unpaired_left_ : unpaired_right_)++;
    skipped_.push_back(Where(s.message) + ": stamp " + std::to_string(s.t_ns) + " ns: no " +
                       (left ? "right" : "left") + " image within " +
                       Num(options_.pair_tolerance_ns / 1e6) + " ms (unpaired, not used)");
  };
  size_t i = 0, j = 0;
  while (i < l.size() && j < r.size()) {
    const int64_t d = l[i].t_ns - r[j].t_ns;
    if (d < -tol) {
      unpaired(l[i++], true);
    } else if (d > tol) {
      unpaired(r[j++], false);
    } else if (j + 1 < r.size() && std::llabs(l[i].t_ns - r[j + 1].t_ns) < std::llabs(d)) {
      unpaired(r[j++], false);
    } else if (i + 1 < l.size() && std::llabs(l[i + 1].t_ns - r[j].t_ns) < std::llabs(d)) {
      unpaired(l[i++], true);
    } else {
      pairs_.push_back({l[i].message, r[j].message, l[i].t_ns});
      ++i;
      ++j;
    }
  }
  for (; i < l.size(); ++i) unpaired(l[i], true);
  for (; j < r.size(); ++j) unpaired(r[j], false);
  if (pairs_.empty()) {
    throw Error(ErrorCode::kInput, bag_->path() + ": no stereo pair: " + std::to_string(l.size()) +
                                       " images on " + topics_.left + ", " +
                                       std::to_string(r.size()) + " on " + topics_.right +
                                       ", none within " + Num(options_.pair_tolerance_ns / 1e6) +
                                       " ms of each other (pair_tolerance_ms)");
  }
}

void RosbagSequence::ReadOdometry() {
  if (topics_.odometry.empty()) return;
  const int topic = bag_->FindTopic(topics_.odometry);
  const BagTopic& t = bag_->topics()[topic];
  if (t.type == kOdometry) {
    ReadNavOdometry(topic);
    return;
  }

  // The wheel model: robot.yaml (given, or beside the bag), then the spec keys.
  RobotModel robot;
  std::string robot_file = options_.robot_file;
  std::error_code ec;
  if (robot_file.empty()) {
    fs::path p(path_);
    const fs::path beside = (fs::is_directory(p, ec) ? p : p.parent_path()) / "robot.yaml";
    if (fs::is_regular_file(beside, ec)) robot_file = beside.string();
  }
  if (!robot_file.empty()) {
    std::ifstream in(robot_file);
    if (!in) throw Error(ErrorCode::kInput, robot_file + ": cannot read the wheel model");
    std::stringstream text;
    text << in.rdbuf();
    robot = ParseRobotYaml(text.str(), robot_file);
  }
  if (options_.wheel_radius_m > 0) robot.wheel_radius_m = options_.wheel_radius_m;
  if (options_.wheel_base_m > 0) robot.wheel_base_m = options_.wheel_base_m;
  if (options_.ticks_per_rev > 0) robot.ticks_per_rev = options_.ticks_per_rev;
  const bool joints = t.type == kJointState;
  if (joints && !(robot.ticks_per_rev > 0)) robot.ticks_per_rev = kJointStateTicksPerRev;
  if (!(robot.wheel_radius_m > 0) || !(robot.wheel_base_m > 0) || !(robot.ticks_per_rev > 0)) {
    throw Error(ErrorCode::kConfig,
                bag_->path() + ": odometry topic " + topics_.odometry +
                    " needs the wheel model: wheel_radius_m, wheel_base_m" +
                    (joints ? "" : ", ticks_per_rev") +
                    " as spec keys, or a robot.yaml (native format) beside the bag or named "
                    "with robot_file=");
  }

  int64_t skipped_messages = 0;
  char joint_mode = 0;  // JointState: 'p' positions, 'v' velocities integrated
  double wheel_rad[2] = {0.0, 0.0};
  bool have_velocity_stamp = false;
  int64_t velocity_stamp_ns = 0;
  for (size_t i = 0; i < bag_->messages().size(); ++i) {
    if (bag_->messages()[i].topic != topic) continue;
    WheelOdometrySample s;
    try {
      const std::vector<uint8_t> bytes = bag_->Read(i);
      if (joints) {
        const RosJointState js = DecodeJointState(bytes, t.encoding);
        int li = -1, ri = -1;
        for (size_t k = 0; k < js.name.size(); ++k) {
          const std::string& n = js.name[k];
          if (options_.left_wheel_joint.empty() ? Contains(n, "left")
                                                : n == options_.left_wheel_joint) {
            li = li == -1 ? static_cast<int>(k) : -2;
          }
          if (options_.right_wheel_joint.empty() ? Contains(n, "right")
                                                 : n == options_.right_wheel_joint) {
            ri = ri == -1 ? static_cast<int>(k) : -2;
          }
        }
        if (li == -2 || ri == -2) {
          throw Error(ErrorCode::kInput,
                      "several joints match left or right (" + Join(js.name) +
                          "): name the wheels with left_wheel_joint= and right_wheel_joint=");
        }
        if (li < 0 || ri < 0) {
          ++skipped_messages;  // another publisher's joints
          continue;
        }
        const size_t need = static_cast<size_t>(std::max(li, ri)) + 1;
        s.t_ns = js.header.stamp_ns != 0 ? js.header.stamp_ns : bag_->messages()[i].t_ns;
        // Positions when the topic has them; a topic that publishes wheel speeds only (empty
        // positions, from its first message on) is integrated: each message's velocity is the
        // mean over the interval since the previous message, from position 0 at the first.
        if (!joint_mode) joint_mode = js.position.empty() && js.velocity.size() >= need ? 'v' : 'p';
        if (joint_mode == 'p' && js.position.size() < need) {
          throw Error(ErrorCode::kInput, std::to_string(js.name.size()) + " names but " +
                                             std::to_string(js.position.size()) + " positions");
        }
        if (joint_mode == 'v') {
          if (js.velocity.size() < need) {
            throw Error(ErrorCode::kInput,
                        std::to_string(js.name.size()) + " names but " +
                            std::to_string(js.velocity.size()) +
                            " velocities (the topic publishes wheel velocities, not positions)");
          }
          if (have_velocity_stamp) {
            if (s.t_ns <= velocity_stamp_ns) {
              throw Error(ErrorCode::kInput, "stamp " + std::to_string(s.t_ns) +
                                                 " ns is not after the previous message's: "
                                                 "wheel velocities out of order");
            }
            const double dt = (s.t_ns - velocity_stamp_ns) * 1e-9;
            wheel_rad[0] += js.velocity[li] * dt;
            wheel_rad[1] += js.velocity[ri] * dt;
          }
          have_velocity_stamp = true;
          velocity_stamp_ns = s.t_ns;
        }
        const double scale = robot.ticks_per_rev / (2 * M_PI);
        const double lp = (joint_mode == 'v' ? wheel_rad[0] : js.position[li]) * scale;
        const double rp = (joint_mode == 'v' ? wheel_rad[1] : js.position[ri]) * scale;
        if (!(std::abs(lp) < 9e18) || !(std::abs(rp) < 9e18)) {
          throw Error(ErrorCode::kInput, "a wheel position is not finite or too large");
        }
        s.left_ticks = std::llround(lp);
        s.right_ticks = std::llround(rp);
      } else {
        const RosTicks ticks = DecodeTicks(bytes, t.encoding, t.type);
        if (ticks.data.size() < 2) {
          throw Error(ErrorCode::kInput, "ticks message with " + std::to_string(ticks.data.size()) +
                                             " values, expected [left, right]");
        }
        s.left_ticks = ticks.data[0];
        s.right_ticks = ticks.data[1];
        s.t_ns = bag_->messages()[i].t_ns;
      }
    } catch (const Error& e) {
      Problem(Where(i) + ": " + e.what());
      continue;
    }
    if (!ticks_.empty() && s.t_ns <= ticks_.back().t_ns) {
      Problem(Where(i) + ": stamp " + std::to_string(s.t_ns) +
              " ns is not after the previous sample's " + std::to_string(ticks_.back().t_ns) +
              " ns: odometry out of order, the sample is dropped");
      continue;
    }
    ticks_.push_back(s);
  }
  if (skipped_messages > 0) {
    topics_.notes.push_back(topics_.odometry + ": " + std::to_string(skipped_messages) +
                            " JointState messages without both wheel joints ignored");
  }
  if (joint_mode == 'v') {
    topics_.notes.push_back(topics_.odometry +
                            ": JointState without positions: the wheel velocities are integrated");
  }
  if (ticks_.empty()) {
    throw Error(ErrorCode::kInput, bag_->path() + ": odometry topic " + topics_.odometry +
                                       ": no usable sample (JointState needs a left and a right "
                                       "wheel joint; ticks need [left, right])");
  }
  info_.robot = robot;
}

namespace {

// A message covariance as a matrix; false when it is all zeros (ROS: unknown).
bool CovarianceFromRos(const std::array<double, 36>& c, Eigen::Matrix<double, 6, 6>* out) {
  bool any = false;
  for (int i = 0; i < 36; ++i) {
    (*out)(i / 6, i % 6) = c[i];
    any |= c[i] != 0.0;
  }
  return any;
}

}  // namespace

// nav_msgs/Odometry: every message decoded (odometry_poses_) and turned into odometry poses, as
// published (odometry_from: pose) or from the twists (odometry_from: twist). The host checks
// whether the covariances are usable (IsUsableCovariance) before it takes them.
void RosbagSequence::ReadNavOdometry(int topic) {
  const BagTopic& t = bag_->topics()[topic];
  const bool from_twist = options_.odometry_from == OdometryFrom::kTwist;
  for (size_t i = 0; i < bag_->messages().size(); ++i) {
    if (bag_->messages()[i].topic != topic) continue;
    RosbagOdometryPose p;
    try {
      p.message = DecodeOdometry(bag_->Read(i), t.encoding);
    } catch (const Error& e) {
      Problem(Where(i) + ": " + e.what());
      continue;
    }
    p.t_ns = p.message.header.stamp_ns != 0 ? p.message.header.stamp_ns : bag_->messages()[i].t_ns;
    const RosOdometry& m = p.message;
    if (!pose_odometry_.empty() && p.t_ns <= pose_odometry_.back().t_ns) {
      Problem(Where(i) + ": stamp " + std::to_string(p.t_ns) +
              " ns is not after the previous message's " +
              std::to_string(pose_odometry_.back().t_ns) +
              " ns: odometry out of order, the message is dropped");
      continue;
    }
    if (!m.linear_velocity.allFinite() || !m.angular_velocity.allFinite() ||
        !m.pose.matrix().allFinite()) {
      Problem(Where(i) + ": a pose or twist that is not finite: the message is dropped");
      continue;
    }
    PoseOdometrySample s;
    s.t_ns = p.t_ns;
    s.has_twist = true;
    s.linear_velocity_mps = m.linear_velocity;
    s.angular_velocity_radps = m.angular_velocity;
    s.has_twist_covariance = CovarianceFromRos(m.twist_covariance, &s.twist_covariance);
    if (from_twist) {
      // The twist of a message is the mean velocity over the interval it closes.
      if (!pose_odometry_.empty()) {
        const PoseOdometrySample& prev = pose_odometry_.back();
        s.odom_from_robot =
            prev.odom_from_robot *
            MotionFromTwist(m.linear_velocity, m.angular_velocity, (s.t_ns - prev.t_ns) * 1e-9);
      }
    } else {
      s.odom_from_robot = m.pose;
      s.has_pose_covariance = CovarianceFromRos(m.pose_covariance, &s.pose_covariance);
    }
    odometry_poses_.push_back(p);
    pose_odometry_.push_back(s);
  }
  if (pose_odometry_.empty()) {
    throw Error(ErrorCode::kInput, bag_->path() + ": odometry topic " + topics_.odometry +
                                       ": no usable nav_msgs/Odometry message");
  }
  int usable_pose = 0, usable_twist = 0;
  for (const PoseOdometrySample& s : pose_odometry_) {
    usable_pose += s.has_pose_covariance && IsUsableCovariance(s.pose_covariance);
    usable_twist += s.has_twist_covariance && IsUsableCovariance(s.twist_covariance);
  }
  topics_.notes.push_back(
      topics_.odometry + ": " + std::to_string(pose_odometry_.size()) +
      " nav_msgs/Odometry messages as odometry poses (" +
      (from_twist ? "the twists integrated" : "their poses") +
      "; usable covariances: " + (from_twist ? "" : std::to_string(usable_pose) + " pose, ") +
      std::to_string(usable_twist) + " twist)");
  info_.has_pose_odometry = true;
}

void RosbagSequence::ReadGroundTruth() {
  if (options_.groundtruth_file.empty() && topics_.groundtruth.empty()) {
    // No topic: a TUM file beside the bag, BAG.tum or groundtruth.tum.
    fs::path p(path_);
    std::error_code ec;
    if (p.filename().empty()) p = p.parent_path();
    const fs::path dir = fs::is_directory(p, ec) ? p : p.parent_path();
    for (const fs::path& candidate :
         {fs::path(p.string() + ".tum"), dir / (p.stem().string() + ".tum"),
          dir / "groundtruth.tum"}) {
      if (fs::is_regular_file(candidate, ec)) {
        options_.groundtruth_file = candidate.string();
        topics_.notes.push_back("groundtruth = " + candidate.string() +
                                " (a TUM file beside the bag)");
        break;
      }
    }
  }
  if (!options_.groundtruth_file.empty()) {
    std::ifstream in(options_.groundtruth_file);
    if (!in) {
      throw Error(ErrorCode::kInput, options_.groundtruth_file + ": cannot read the TUM file");
    }
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (line.empty() || line[0] == '#') continue;
      std::istringstream fields(line);
      double v[8];
      for (double& x : v) {
        if (!(fields >> x) || !std::isfinite(x)) {
          throw Error(ErrorCode::kInput, options_.groundtruth_file + ":" + std::to_string(number) +
                                             ": expected 8 numbers 't x y z qx qy qz qw' (TUM)");
        }
      }
      const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
      if (!(std::abs(q.norm() - 1) < 1e-3) || !(std::abs(v[0]) < 9e9)) {
        throw Error(ErrorCode::kInput, options_.groundtruth_file + ":" + std::to_string(number) +
                                           ": not a unit quaternion or a time out of range");
      }
      TimedPose p;
      p.t_ns = std::llround(v[0] * 1e9);
      p.pose.linear() = q.normalized().toRotationMatrix();
      p.pose.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
      if (!groundtruth_.empty() && p.t_ns <= groundtruth_.back().t_ns) {
        throw Error(ErrorCode::kInput, options_.groundtruth_file + ":" + std::to_string(number) +
                                           ": time not after the previous line's");
      }
      groundtruth_.push_back(p);
    }
    return;
  }
  if (topics_.groundtruth.empty()) return;
  const int topic = bag_->FindTopic(topics_.groundtruth);
  const BagTopic& t = bag_->topics()[topic];
  for (size_t i = 0; i < bag_->messages().size(); ++i) {
    if (bag_->messages()[i].topic != topic) continue;
    TimedPose p;
    try {
      const std::vector<uint8_t> bytes = bag_->Read(i);
      RosHeader h;
      if (t.type == kPoseStamped) {
        const RosPoseStamped m = DecodePoseStamped(bytes, t.encoding);
        h = m.header;
        p.pose = m.pose;
      } else {
        const RosOdometry m = DecodeOdometry(bytes, t.encoding);
        h = m.header;
        p.pose = m.pose;
      }
      p.t_ns = h.stamp_ns != 0 ? h.stamp_ns : bag_->messages()[i].t_ns;
    } catch (const Error& e) {
      Problem(Where(i) + ": " + e.what());
      continue;
    }
    if (!groundtruth_.empty() && p.t_ns <= groundtruth_.back().t_ns) {
      Problem(Where(i) + ": stamp " + std::to_string(p.t_ns) +
              " ns is not after the previous pose's: ground truth out of order, dropped");
      continue;
    }
    groundtruth_.push_back(p);
  }
}

std::optional<Eigen::Isometry3d> RosbagSequence::GroundTruthAt(int64_t t_ns) const {
  return InterpolateTrajectory(groundtruth_, t_ns);
}

cv::Mat RosbagSequence::LoadImage(size_t message, bool left) const {
  const BagTopic& t = bag_->topics()[bag_->messages()[message].topic];
  cv::Mat gray;
  try {
    const std::vector<uint8_t> bytes = bag_->Read(message);
    gray = t.type == kImage ? ImageToGray(DecodeImage(bytes, t.encoding))
                            : CompressedImageToGray(DecodeCompressedImage(bytes, t.encoding));
  } catch (const Error& e) {
    throw Error(ErrorCode::kInput, Where(message) + ": " + e.what());
  }
  const PinholeStereo& rect = calibration_.rectified;
  if (gray.cols != rect.width || gray.rows != rect.height) {
    throw Error(ErrorCode::kInput, Where(message) + ": image of " + std::to_string(gray.cols) +
                                       "x" + std::to_string(gray.rows) + ", its camera_info (" +
                                       (left ? topics_.left_info : topics_.right_info) + ") says " +
                                       std::to_string(rect.width) + "x" +
                                       std::to_string(rect.height));
  }
  cv::Mat out;
  std::string reason;
  if (!rectifier_->Rectify(left ? 0 : 1, gray, &out, &reason)) {
    throw Error(ErrorCode::kInput, Where(message) + ": image of " + reason);
  }
  return out;
}

bool RosbagSequence::Next(SourceFrame* out) {
  while (next_ < pairs_.size()) {
    const Pair& pair = pairs_[next_++];
    try {
      out->frame.left = LoadImage(pair.left_message, true);
      out->frame.right = LoadImage(pair.right_message, false);
    } catch (const Error& e) {
      if (options_.on_error != OnError::kSkip) throw;
      skipped_.push_back(e.what());
      continue;
    }
    out->frame.index = emitted_++;
    out->frame.t_ns = pair.t_ns;
    out->frame.calibration = &info_.calibration;
    // Samples in (previous returned frame, this frame]: a dropped frame's go to the next one.
    const int64_t after = have_prev_ ? prev_t_ns_ : std::numeric_limits<int64_t>::min();
    out->odometry.clear();
    auto first =
        std::upper_bound(ticks_.begin(), ticks_.end(), after,
                         [](int64_t t, const WheelOdometrySample& s) { return t < s.t_ns; });
    for (auto it = first; it != ticks_.end() && it->t_ns <= pair.t_ns; ++it) {
      out->odometry.push_back(*it);
    }
    out->pose_odometry.clear();
    auto first_pose =
        std::upper_bound(pose_odometry_.begin(), pose_odometry_.end(), after,
                         [](int64_t t, const PoseOdometrySample& s) { return t < s.t_ns; });
    for (auto it = first_pose; it != pose_odometry_.end() && it->t_ns <= pair.t_ns; ++it) {
      out->pose_odometry.push_back(*it);
    }
    out->world_from_robot_gt = GroundTruthAt(pair.t_ns);
    out->left_depth_gt.release();
    have_prev_ = true;
    prev_t_ns_ = pair.t_ns;
    return true;
  }
  return false;
}

// --------------------------------------------------------------------------------------------

OdometryFrom ParseOdometryFrom(const std::string& text) {
  const std::string t = Lower(text);
  if (t == "pose") return OdometryFrom::kPose;
  if (t == "twist") return OdometryFrom::kTwist;
  throw Error(ErrorCode::kConfig,
              "odometry_from: expected pose or twist, got '" + Printable(text) + "'");
}

std::string DescribeRosbag(const std::string& path, const RosbagOptions& options) {
  BagOpenOptions open;
  open.skip_damaged = true;  // a listing shows what is there, and the damage
  const std::unique_ptr<BagFile> bag = OpenBag(path, open);
  std::ostringstream os;
  int64_t first = std::numeric_limits<int64_t>::max(), last = std::numeric_limits<int64_t>::min();
  for (const BagMessageRef& m : bag->messages()) {
    first = std::min(first, m.t_ns);
    last = std::max(last, m.t_ns);
  }
  const double duration_s = bag->messages().empty() ? 0.0 : (last - first) / 1e9;
  os << path << ": " << (bag->Format() == "ros1" ? "ROS 1 bag" : "ROS 2 bag (sqlite3)") << ", "
     << bag->topics().size() << " topics, " << bag->messages().size() << " messages, "
     << Num(duration_s, "%.3f") << " s\n";
  size_t width = 5, type_width = 4;
  for (const BagTopic& t : bag->topics()) {
    width = std::max(width, t.name.size());
    type_width = std::max(type_width, t.type.size());
  }
  char line[512];
  std::snprintf(line, sizeof(line), "%-*s  %-*s  %8s  %9s\n", static_cast<int>(width), "topic",
                static_cast<int>(type_width), "type", "messages", "rate_hz");
  os << line;
  for (const BagTopic& t : bag->topics()) {
    const double span_s = (t.last_t_ns - t.first_t_ns) / 1e9;
    const std::string rate = t.count > 1 && span_s > 0 ? Num((t.count - 1) / span_s, "%.2f") : "-";
    std::snprintf(line, sizeof(line), "%-*s  %-*s  %8lld  %9s\n", static_cast<int>(width),
                  Printable(t.name).c_str(), static_cast<int>(type_width),
                  Printable(t.type).c_str(), static_cast<long long>(t.count), rate.c_str());
    os << line;
  }
  try {
    const RosbagTopics picked = PickRosbagTopics(*bag, options);
    os << "read as: left=" << picked.left << " right=" << picked.right
       << " left_info=" << picked.left_info << " right_info=" << picked.right_info
       << " odometry=" << (picked.odometry.empty() ? "(none)" : picked.odometry)
       << " groundtruth=" << (picked.groundtruth.empty() ? "(none)" : picked.groundtruth) << "\n";
    if (!picked.odometry.empty()) {
      const std::string& type = bag->topics()[bag->FindTopic(picked.odometry)].type;
      os << "odometry: " << picked.odometry << " (" << type << ") as "
         << (type == kOdometry ? "odometry poses (odometry_from=pose|twist): fusion takes their "
                                 "increments"
                               : "cumulative wheel ticks")
         << "\n";
    }
    for (const std::string& note : picked.notes) os << "note: " << note << "\n";
  } catch (const Error& e) {
    os << "topics not picked: " << e.what() << "\n";
  }
  for (const std::string& w : bag->warnings()) os << "warning: " << w << "\n";
  return os.str();
}

}  // namespace datasets
}  // namespace stereobench
