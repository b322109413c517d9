// Message decoding for both serializations. ROS 1: little-endian, packed, uint32 lengths for
// strings and sequences. ROS 2 CDR: a 4-byte encapsulation header (00 01 = little-endian), each
// primitive aligned to its size counted from after that header, strings with their NUL counted
// in the length. ROS 1 headers carry a uint32 seq that ROS 2 dropped.
#include "stereobench/datasets/rosbag_messages.h"

#include "rosbag_internal.h"
#include "stereobench/error.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace stereobench {
namespace datasets {
namespace {

class Cursor {
 public:
  Cursor(const std::vector<uint8_t>& bytes, BagEncoding encoding)
      : p_(bytes.data()), n_(bytes.size()), cdr_(encoding == BagEncoding::kCdr) {
    if (cdr_) {
      if (n_ < 4) Fail("CDR encapsulation header", "4 bytes needed, " + std::to_string(n_));
      if (p_[0] != 0x00 || p_[1] != 0x01) {
        Fail("CDR encapsulation header",
             "expected 00 01 (little-endian CDR), got " + Hex(p_[0]) + " " + Hex(p_[1]));
      }
      at_ = 4;
    }
  }

  template <typename T>
  T Get(const char* field) {
    Align(sizeof(T), field);
    Need(sizeof(T), field);
    T v;
    std::memcpy(&v, p_ + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }

  // A sequence's element count, checked against the bytes left (elements of at least
  // `min_element_bytes` each), so that a corrupt count never allocates.
  uint32_t Count(const char* field, size_t min_element_bytes) {
    const uint32_t n = Get<uint32_t>(field);
    if (min_element_bytes > 0 && n > (n_ - at_) / min_element_bytes) {
      Fail(field,
           std::to_string(n) + " elements declared, " + std::to_string(n_ - at_) + " bytes left");
    }
    return n;
  }

  std::string String(const char* field) {
    uint32_t len = Count(field, 1);
    std::string s(reinterpret_cast<const char*>(p_ + at_), len);
    at_ += len;
    if (cdr_) {
      if (len == 0 || s.back() != '\0') Fail(field, "CDR string without its terminating NUL");
      s.pop_back();
    }
    return s;
  }

  std::vector<uint8_t> Bytes(const char* field) {
    const uint32_t len = Count(field, 1);
    std::vector<uint8_t> out(p_ + at_, p_ + at_ + len);
    at_ += len;
    return out;
  }

  std::vector<double> Doubles(const char* field) {
    const uint32_t len = Count(field, 8);
    return FixedDoubles(len, field);
  }

  std::vector<double> FixedDoubles(size_t len, const char* field) {
    std::vector<double> out(len);
    if (len > 0) Align(8, field);
    Need(len * 8, field);
    if (len > 0) std::memcpy(out.data(), p_ + at_, len * 8);
    at_ += len * 8;
    return out;
  }

  RosHeader Header() {
    RosHeader h;
    if (!cdr_) Get<uint32_t>("header.seq");
    const int64_t sec = cdr_ ? static_cast<int64_t>(Get<int32_t>("header.stamp.sec"))
                             : static_cast<int64_t>(Get<uint32_t>("header.stamp.sec"));
    const uint32_t nsec = Get<uint32_t>("header.stamp.nanosec");
    if (nsec >= 1000000000u) {
      Fail("header.stamp.nanosec", std::to_string(nsec) + ", expected < 1000000000");
    }
    h.stamp_ns = sec * 1000000000 + nsec;
    h.frame_id = String("header.frame_id");
    return h;
  }

  Eigen::Isometry3d Pose(const char* field) {
    const std::vector<double> v = FixedDoubles(7, field);  // x y z, qx qy qz qw
    return PoseFrom(v.data(), field);
  }

  Eigen::Isometry3d PoseFrom(const double* v, const char* field) {
    const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    const double norm = q.norm();
    for (int i = 0; i < 7; ++i) {
      if (!std::isfinite(v[i])) Fail(field, "a coordinate is not finite");
    }
    if (!(std::abs(norm - 1.0) < 1e-3)) {
      Fail(field, "quaternion of norm " + std::to_string(norm) + ", expected a unit quaternion");
    }
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = q.normalized().toRotationMatrix();
    pose.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    return pose;
  }

  [[noreturn]] void Fail(const char* field, const std::string& what) const {
    throw Error(ErrorCode::kInput, std::string("field '") + field + "': " + what + " (at byte " +
                                       std::to_string(at_) + " of " + std::to_string(n_) + ")");
  }

 private:
  static std::string Hex(uint8_t b) {
    const char* digits = "0123456789abcdef";
    return std::string{digits[b >> 4], digits[b & 15]};
  }
  void Align(size_t a, const char* field) {
    if (!cdr_) return;
    const size_t pad = (a - (at_ - 4) % a) % a;
    Need(pad, field);
    at_ += pad;
  }
  void Need(size_t k, const char* field) const {
    if (k > n_ - at_) {
      Fail(field, std::to_string(k) + " bytes needed, " + std::to_string(n_ - at_) + " left");
    }
  }

  const uint8_t* p_;
  size_t n_;
  size_t at_ = 0;
  bool cdr_;
};

template <size_t N>
std::array<double, N> Fixed(Cursor* c, const char* field) {
  const std::vector<double> v = c->FixedDoubles(N, field);
  std::array<double, N> out{};
  for (size_t i = 0; i < N; ++i) out[i] = v[i];
  return out;
}

}  // namespace

RosHeader DecodeHeaderOnly(const std::vector<uint8_t>& bytes, BagEncoding encoding) {
  Cursor c(bytes, encoding);
  return c.Header();
}

RosImage DecodeImage(const std::vector<uint8_t>& bytes, BagEncoding encoding) {
  Cursor c(bytes, encoding);
  RosImage m;
  m.header = c.Header();
  m.height = c.Get<uint32_t>("height");
  m.width = c.Get<uint32_t>("width");
  m.encoding = c.String("encoding");
  m.is_bigendian = c.Get<uint8_t>("is_bigendian");
  m.step = c.Get<uint32_t>("step");
  m.data = c.Bytes("data");
  return m;
}

RosCompressedImage DecodeCompressedImage(const std::vector<uint8_t>& bytes, BagEncoding encoding) {
  Cursor c(bytes, encoding);
  RosCompressedImage m;
  m.header = c.Header();
  m.format = c.String("format");
  m.data = c.Bytes("data");
  return m;
}

RosCameraInfo DecodeCameraInfo(const std::vector<uint8_t>& bytes, BagEncoding encoding) {
  Cursor c(bytes, encoding);
  RosCameraInfo m;
  m.header = c.Header();
  m.height = c.Get<uint32_t>("height");
  m.width = c.Get<uint32_t>("width");
  m.distortion_model = c.String("distortion_model");
  m.D = c.Doubles("D");
  m.K = Fixed<9>(&c, "K");
  m.R = Fixed<9>(&c, "R");
  m.P = Fixed<12>(&c, "P");
  // binning and region of interest follow; they are not used.
  return m;
}

RosJointState DecodeJointState(const std::vector<uint8_t>& bytes, BagEncoding encoding) {
  Cursor c(bytes, encoding);
  RosJointState m;
  m.header = c.Header();
  const uint32_t names = c.Count("name", 4);
  for (uint32_t i = 0; i < names; ++i) m.name.push_back(c.String("name[]"));
  m.position = c.Doubles("position");
  m.velocity = c.Doubles("velocity");
  m.effort = c.Doubles("effort");
  return m;
}

RosOdometry DecodeOdometry(const std::vector<uint8_t>& bytes, BagEncoding encoding) {
  Cursor c(bytes, encoding);
  RosOdometry m;
  m.header = c.Header();
  m.child_frame_id = c.String("child_frame_id");
  m.pose = c.Pose("pose.pose");
  m.pose_covariance = Fixed<36>(&c, "pose.covariance");
  const std::vector<double> twist = c.FixedDoubles(6, "twist.twist");
  for (double v : twist) {
    if (!std::isfinite(v)) c.Fail("twist.twist", "a component is not finite");
  }
  m.linear_velocity = Eigen::Vector3d(twist[0], twist[1], twist[2]);
  m.angular_velocity = Eigen::Vector3d(twist[3], twist[4], twist[5]);
  m.twist_covariance = Fixed<36>(&c, "twist.covariance");
  return m;
}

RosPoseStamped DecodePoseStamped(const std::vector<uint8_t>& bytes, BagEncoding encoding) {
  Cursor c(bytes, encoding);
  RosPoseStamped m;
  m.header = c.Header();
  m.pose = c.Pose("pose");
  return m;
}

std::vector<RosTransform> DecodeTfMessage(const std::vector<uint8_t>& bytes, BagEncoding encoding) {
  Cursor c(bytes, encoding);
  // Each element holds at least a header and 7 doubles.
  const uint32_t n = c.Count("transforms", 64);
  std::vector<RosTransform> out;
  for (uint32_t i = 0; i < n; ++i) {
    RosTransform t;
    t.header = c.Header();
    t.child_frame_id = c.String("transforms[].child_frame_id");
    t.parent_from_child = c.Pose("transforms[].transform");
    out.push_back(t);
  }
  return out;
}

RosTicks DecodeTicks(const std::vector<uint8_t>& bytes, BagEncoding encoding,
                     const std::string& type) {
  const bool wide = type == "std_msgs/Int64MultiArray";
  if (!wide && type != "std_msgs/Int32MultiArray") {
    throw Error(ErrorCode::kInput, "type " + type +
                                       " is not a ticks message (expected std_msgs/"
                                       "Int32MultiArray or std_msgs/Int64MultiArray)");
  }
  Cursor c(bytes, encoding);
  const uint32_t dims = c.Count("layout.dim", 12);
  for (uint32_t i = 0; i < dims; ++i) {
    c.String("layout.dim[].label");
    c.Get<uint32_t>("layout.dim[].size");
    c.Get<uint32_t>("layout.dim[].stride");
  }
  c.Get<uint32_t>("layout.data_offset");
  RosTicks m;
  const uint32_t n = c.Count("data", wide ? 8 : 4);
  for (uint32_t i = 0; i < n; ++i) {
    m.data.push_back(wide ? c.Get<int64_t>("data[]") : c.Get<int32_t>("data[]"));
  }
  return m;
}

cv::Mat ImageToGray(const RosImage& image) {
  const std::string& e = image.encoding;
  int channels = 0;
  int code = -1;
  if (e == "mono8" || e == "8UC1") {
    channels = 1;
  } else if (e == "bgr8") {
    channels = 3;
    code = cv::COLOR_BGR2GRAY;
  } else if (e == "rgb8") {
    channels = 3;
    code = cv::COLOR_RGB2GRAY;
  } else if (e == "bgra8") {
    channels = 4;
    code = cv::COLOR_BGRA2GRAY;
  } else if (e == "rgba8") {
    channels = 4;
    code = cv::COLOR_RGBA2GRAY;
  } else if (e == "mono16" || e == "16UC1" || e.find("16") != std::string::npos ||
             e.find("32F") != std::string::npos || e.find("64F") != std::string::npos) {
    throw Error(ErrorCode::kInput,
                "encoding '" + internal::Printable(e) +
                    "': images deeper than 8 bits are not read (the pipelines work on 8-bit "
                    "grey; convert to mono8 when recording or with image_proc)");
  } else {
    throw Error(ErrorCode::kInput, "encoding '" + internal::Printable(e) +
                                       "' is not read (expected mono8, bgr8, rgb8, bgra8 or "
                                       "rgba8; Bayer images need debayering first)");
  }
  if (image.width == 0 || image.height == 0 || image.width > 65535 || image.height > 65535) {
    throw Error(ErrorCode::kInput, "image of " + std::to_string(image.width) + "x" +
                                       std::to_string(image.height) + " pixels");
  }
  const uint64_t row = static_cast<uint64_t>(image.width) * channels;
  if (image.step < row) {
    throw Error(ErrorCode::kInput, "step " + std::to_string(image.step) + " bytes for " +
                                       std::to_string(image.width) + " pixels of " + e +
                                       " (expected at least " + std::to_string(row) + ")");
  }
  const uint64_t need = static_cast<uint64_t>(image.step) * image.height;
  if (image.data.size() != need) {
    throw Error(ErrorCode::kInput, "data holds " + std::to_string(image.data.size()) +
                                       " bytes, expected step x height = " + std::to_string(need));
  }
  const cv::Mat view(static_cast<int>(image.height), static_cast<int>(image.width),
                     CV_8UC(channels), const_cast<uint8_t*>(image.data.data()), image.step);
  cv::Mat gray;
  if (code < 0) {
    gray = view.clone();
  } else {
    cv::cvtColor(view, gray, code);
  }
  return gray;
}

cv::Mat CompressedImageToGray(const RosCompressedImage& image) {
  if (image.data.empty()) throw Error(ErrorCode::kInput, "compressed image with no data");
  const cv::Mat buffer(1, static_cast<int>(image.data.size()), CV_8UC1,
                       const_cast<uint8_t*>(image.data.data()));
  cv::Mat decoded;
  try {
    decoded = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    decoded.release();
  }
  if (decoded.empty()) {
    throw Error(ErrorCode::kInput, "format '" + internal::Printable(image.format) +
                                       "': cannot decode the " + std::to_string(image.data.size()) +
                                       " bytes (corrupt or not an image OpenCV reads)");
  }
  if (decoded.depth() != CV_8U) {
    throw Error(ErrorCode::kInput, "format '" + internal::Printable(image.format) +
                                       "': a 16-bit (or deeper) image; the pipelines work on "
                                       "8-bit grey: record it as mono8");
  }
  cv::Mat gray;
  if (decoded.channels() == 1) {
    gray = decoded;
  } else if (decoded.channels() == 3) {
    cv::cvtColor(decoded, gray, cv::COLOR_BGR2GRAY);  // imdecode gives BGR
  } else if (decoded.channels() == 4) {
    cv::cvtColor(decoded, gray, cv::COLOR_BGRA2GRAY);
  } else {
    throw Error(ErrorCode::kInput,
                "compressed image with " + std::to_string(decoded.channels()) + " channels");
  }
  return gray;
}

}  // namespace datasets
}  // namespace stereobench
