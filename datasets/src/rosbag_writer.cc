#include "stereobench/datasets/rosbag_writer.h"

#include "rosbag_writer_definitions.h"
#include "stereobench/error.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>

namespace stereobench {
namespace datasets {
namespace {

// Op codes of the records (Bags/Format/2.0).
constexpr uint8_t kOpMessageData = 0x02;
constexpr uint8_t kOpBagHeader = 0x03;
constexpr uint8_t kOpIndexData = 0x04;
constexpr uint8_t kOpChunk = 0x05;
constexpr uint8_t kOpChunkInfo = 0x06;
constexpr uint8_t kOpConnection = 0x07;
// The bag header record is padded to this many bytes so that it can be rewritten in place.
constexpr size_t kBagHeaderRecordBytes = 4096;
// A chunk is written out once it holds this much (ROS's default chunk threshold).
constexpr size_t kChunkThresholdBytes = 768 * 1024;
constexpr char kVersionLine[] = "#ROSBAG V2.0\n";

// Little-endian serialization, as ROS 1 writes every scalar.
class Bytes {
 public:
  void U8(uint8_t v) { out_.push_back(v); }
  void U32(uint32_t v) {
    for (int i = 0; i < 4; ++i) out_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void U64(uint64_t v) {
    for (int i = 0; i < 8; ++i) out_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void I64(int64_t v) { U64(static_cast<uint64_t>(v)); }
  void F64(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof(bits));
    U64(bits);
  }
  // ROS time: uint32 seconds, uint32 nanoseconds.
  void Time(int64_t t_ns) {
    U32(static_cast<uint32_t>(t_ns / 1000000000));
    U32(static_cast<uint32_t>(t_ns % 1000000000));
  }
  void String(const std::string& s) {
    U32(static_cast<uint32_t>(s.size()));
    out_.insert(out_.end(), s.begin(), s.end());
  }
  void Raw(const void* data, size_t n) {
    const uint8_t* p = static_cast<const uint8_t*>(data);
    out_.insert(out_.end(), p, p + n);
  }
  void Append(const std::vector<uint8_t>& v) { out_.insert(out_.end(), v.begin(), v.end()); }
  void Header(int64_t stamp_ns, const std::string& frame_id) {
    U32(0);  // seq
    Time(stamp_ns);
    String(frame_id);
  }
  std::vector<uint8_t>& bytes() { return out_; }

 private:
  std::vector<uint8_t> out_;
};

// Record header fields: "name=value" each behind its uint32 length.
class Fields {
 public:
  void Add(const std::string& name, const std::vector<uint8_t>& value) {
    b_.U32(static_cast<uint32_t>(name.size() + 1 + value.size()));
    b_.Raw(name.data(), name.size());
    b_.U8('=');
    b_.Append(value);
  }
  void Add(const std::string& name, const std::string& value) {
    Add(name, std::vector<uint8_t>(value.begin(), value.end()));
  }
  void Op(uint8_t op) { Add("op", std::vector<uint8_t>{op}); }
  void U32(const std::string& name, uint32_t v) {
    Bytes b;
    b.U32(v);
    Add(name, b.bytes());
  }
  void U64(const std::string& name, uint64_t v) {
    Bytes b;
    b.U64(v);
    Add(name, b.bytes());
  }
  void Time(const std::string& name, int64_t t_ns) {
    Bytes b;
    b.Time(t_ns);
    Add(name, b.bytes());
  }
  std::vector<uint8_t>& bytes() { return b_.bytes(); }

 private:
  Bytes b_;
};

// header_len, header, data_len, data.
std::vector<uint8_t> Record(Fields& header, const std::vector<uint8_t>& data) {
  Bytes r;
  r.String(std::string(header.bytes().begin(), header.bytes().end()));
  r.U32(static_cast<uint32_t>(data.size()));
  r.Append(data);
  return r.bytes();
}

RosMessageType TypeOf(const rosbag_definitions::MessageDefinition& d) {
  return {d.type, d.md5sum, d.text};
}

void QuaternionAndTranslation(Bytes* b, const Eigen::Isometry3d& pose, bool point_first) {
  Eigen::Quaterniond q(pose.linear());
  q.normalize();
  const Eigen::Vector3d t = pose.translation();
  if (point_first) {
    for (double v : {t.x(), t.y(), t.z()}) b->F64(v);
  }
  for (double v : {q.x(), q.y(), q.z(), q.w()}) b->F64(v);
}

// The quaternion to write for the rotation `m`: of the quaternions within 3 ulps per component
// of Eigen's quaternion of `m`, one whose normalized rotation matrix (what our rosbag source
// computes, Eigen's toRotationMatrix) is `m` bit for bit, so that an exact matrix survives the
// bag; Eigen's quaternion when none is. Measured on 2000 random rotations: 39 % need no search,
// 99 % are found, 1 % keep Eigen's quaternion (a difference in the last bits).
Eigen::Quaterniond QuaternionReproducing(const Eigen::Matrix3d& m) {
  Eigen::Quaterniond q(m);
  q.normalize();
  if (q.normalized().toRotationMatrix() == m) return q;
  const auto step = [](double v, int k) {
    for (; k > 0; --k) v = std::nextafter(v, std::numeric_limits<double>::infinity());
    for (; k < 0; ++k) v = std::nextafter(v, -std::numeric_limits<double>::infinity());
    return v;
  };
  for (int reach : {1, 3}) {
    for (int a = -reach; a <= reach; ++a) {
      for (int b = -reach; b <= reach; ++b) {
        for (int c = -reach; c <= reach; ++c) {
          for (int d = -reach; d <= reach; ++d) {
            const Eigen::Quaterniond candidate(step(q.w(), d), step(q.x(), a), step(q.y(), b),
                                               step(q.z(), c));
            if (candidate.normalized().toRotationMatrix() == m) return candidate;
          }
        }
      }
    }
  }
  return q;
}

}  // namespace

const RosMessageType& RosImageType() {
  static const RosMessageType t = TypeOf(rosbag_definitions::kImage);
  return t;
}
const RosMessageType& RosCameraInfoType() {
  static const RosMessageType t = TypeOf(rosbag_definitions::kCameraInfo);
  return t;
}
const RosMessageType& RosInt64MultiArrayType() {
  static const RosMessageType t = TypeOf(rosbag_definitions::kInt64MultiArray);
  return t;
}
const RosMessageType& RosPoseStampedType() {
  static const RosMessageType t = TypeOf(rosbag_definitions::kPoseStamped);
  return t;
}
const RosMessageType& RosOdometryType() {
  static const RosMessageType t = TypeOf(rosbag_definitions::kOdometry);
  return t;
}
const RosMessageType& RosTfMessageType() {
  static const RosMessageType t = TypeOf(rosbag_definitions::kTfMessage);
  return t;
}

// --------------------------------------------------------------------------------------------
// Writer.

Ros1BagWriter::Ros1BagWriter(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    throw Error(ErrorCode::kIo, path + ": cannot create: " + std::strerror(errno));
  }
  std::vector<uint8_t> start(kVersionLine, kVersionLine + std::strlen(kVersionLine));
  Put(start);
  // Placeholder, rewritten by Close with the index position and the counts.
  Put(std::vector<uint8_t>(kBagHeaderRecordBytes, ' '));
}

Ros1BagWriter::~Ros1BagWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void Ros1BagWriter::Put(const std::vector<uint8_t>& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    throw Error(ErrorCode::kIo, path_ + ": cannot write: " + std::strerror(errno));
  }
  position_ += bytes.size();
}

uint32_t Ros1BagWriter::AddConnection(const std::string& topic, const RosMessageType& type,
                                      bool latching) {
  connections_.push_back({topic, type, latching, false});
  return static_cast<uint32_t>(connections_.size() - 1);
}

std::vector<uint8_t> Ros1BagWriter::ConnectionRecord(uint32_t id) const {
  const Connection& c = connections_[id];
  Fields header;
  header.Op(kOpConnection);
  header.U32("conn", id);
  header.Add("topic", c.topic);
  // The data: the connection header a subscriber would have received.
  Fields data;
  data.Add("topic", c.topic);
  data.Add("type", c.type.type);
  data.Add("md5sum", c.type.md5sum);
  data.Add("message_definition", c.type.definition);
  data.Add("callerid", std::string("/stereobench_dataset_export"));
  if (c.latching) data.Add("latching", std::string("1"));
  return Record(header, data.bytes());
}

void Ros1BagWriter::Write(uint32_t connection, int64_t t_ns, const std::vector<uint8_t>& message) {
  if (file_ == nullptr) throw Error(ErrorCode::kInternal, path_ + ": the bag is closed");
  if (connection >= connections_.size()) {
    throw Error(ErrorCode::kInternal, path_ + ": unknown connection " + std::to_string(connection));
  }
  if (t_ns < 0 || t_ns / 1000000000 > std::numeric_limits<uint32_t>::max()) {
    throw Error(ErrorCode::kInput, path_ + ": message time " + std::to_string(t_ns) +
                                       " ns does not fit a ROS 1 time (0 to 2^32 s)");
  }
  Connection& c = connections_[connection];
  if (!c.in_a_chunk) {
    // Readers learn a connection from the chunk where it first appears.
    const std::vector<uint8_t> record = ConnectionRecord(connection);
    chunk_.insert(chunk_.end(), record.begin(), record.end());
    c.in_a_chunk = true;
  }
  if (chunk_index_.empty()) {
    chunk_start_ns_ = t_ns;
    chunk_end_ns_ = t_ns;
  }
  chunk_start_ns_ = std::min(chunk_start_ns_, t_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, t_ns);
  chunk_index_[connection].push_back({t_ns, static_cast<uint32_t>(chunk_.size())});
  Fields header;
  header.Op(kOpMessageData);
  header.U32("conn", connection);
  header.Time("time", t_ns);
  const std::vector<uint8_t> record = Record(header, message);
  chunk_.insert(chunk_.end(), record.begin(), record.end());
  if (chunk_.size() >= kChunkThresholdBytes) FlushChunk();
}

void Ros1BagWriter::FlushChunk() {
  if (chunk_index_.empty()) {
    chunk_.clear();  // connection records only: they are written again at the end
    return;
  }
  ChunkInfo info;
  info.position = position_;
  info.start_ns = chunk_start_ns_;
  info.end_ns = chunk_end_ns_;
  Fields header;
  header.Op(kOpChunk);
  header.Add("compression", std::string("none"));
  header.U32("size", static_cast<uint32_t>(chunk_.size()));
  Put(Record(header, chunk_));
  for (const auto& [connection, entries] : chunk_index_) {
    Fields index;
    index.Op(kOpIndexData);
    index.U32("ver", 1);
    index.U32("conn", connection);
    index.U32("count", static_cast<uint32_t>(entries.size()));
    Bytes data;
    for (const auto& [t_ns, offset] : entries) {
      data.Time(t_ns);
      data.U32(offset);
    }
    Put(Record(index, data.bytes()));
    info.counts[connection] = static_cast<uint32_t>(entries.size());
  }
  chunks_.push_back(info);
  chunk_.clear();
  chunk_index_.clear();
}

void Ros1BagWriter::Close() {
  if (file_ == nullptr) return;
  FlushChunk();
  const uint64_t index_position = position_;
  for (uint32_t id = 0; id < connections_.size(); ++id) Put(ConnectionRecord(id));
  for (const ChunkInfo& c : chunks_) {
    Fields header;
    header.Op(kOpChunkInfo);
    header.U32("ver", 1);
    header.U64("chunk_pos", c.position);
    header.Time("start_time", c.start_ns);
    header.Time("end_time", c.end_ns);
    header.U32("count", static_cast<uint32_t>(c.counts.size()));
    Bytes data;
    for (const auto& [connection, count] : c.counts) {
      data.U32(connection);
      data.U32(count);
    }
    Put(Record(header, data.bytes()));
  }
  // The bag header, padded to its placeholder's size.
  Fields header;
  header.Op(kOpBagHeader);
  header.U64("index_pos", index_position);
  header.U32("conn_count", static_cast<uint32_t>(connections_.size()));
  header.U32("chunk_count", static_cast<uint32_t>(chunks_.size()));
  const size_t used = 4 + header.bytes().size() + 4;
  SB_CHECK(used <= kBagHeaderRecordBytes);
  const std::vector<uint8_t> record =
      Record(header, std::vector<uint8_t>(kBagHeaderRecordBytes - used, ' '));
  bool ok = std::fseek(file_, static_cast<long>(std::strlen(kVersionLine)), SEEK_SET) == 0 &&
            std::fwrite(record.data(), 1, record.size(), file_) == record.size();
  ok = std::fclose(file_) == 0 && ok;
  file_ = nullptr;
  if (!ok) throw Error(ErrorCode::kIo, path_ + ": cannot write: " + std::strerror(errno));
}

// --------------------------------------------------------------------------------------------
// Messages.

std::vector<uint8_t> SerializeMono8Image(int64_t stamp_ns, const std::string& frame_id,
                                         const cv::Mat& image) {
  SB_CHECK(image.type() == CV_8UC1);
  Bytes b;
  b.Header(stamp_ns, frame_id);
  b.U32(static_cast<uint32_t>(image.rows));
  b.U32(static_cast<uint32_t>(image.cols));
  b.String("mono8");
  b.U8(0);                                   // is_bigendian
  b.U32(static_cast<uint32_t>(image.cols));  // step
  b.U32(static_cast<uint32_t>(image.rows * image.cols));
  for (int r = 0; r < image.rows; ++r) b.Raw(image.ptr<uint8_t>(r), image.cols);
  return b.bytes();
}

std::vector<uint8_t> SerializeCameraInfo(int64_t stamp_ns, const std::string& frame_id,
                                         const PinholeStereo& c, double p_tx) {
  Bytes b;
  b.Header(stamp_ns, frame_id);
  b.U32(static_cast<uint32_t>(c.height));
  b.U32(static_cast<uint32_t>(c.width));
  b.String("plumb_bob");
  b.U32(5);  // D: no distortion (the images are rectified)
  for (int i = 0; i < 5; ++i) b.F64(0.0);
  for (double v : {c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0}) b.F64(v);  // K
  for (double v : {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0}) b.F64(v);      // R
  for (double v : {c.fx, 0.0, c.cx, p_tx, 0.0, c.fy, c.cy, 0.0, 0.0, 0.0, 1.0, 0.0}) b.F64(v);
  b.U32(0);                              // binning_x
  b.U32(0);                              // binning_y
  for (int i = 0; i < 4; ++i) b.U32(0);  // roi: x_offset, y_offset, height, width
  b.U8(0);                               // roi.do_rectify
  return b.bytes();
}

std::vector<uint8_t> SerializeInt64MultiArray(const std::vector<int64_t>& data) {
  Bytes b;
  b.U32(0);  // layout.dim: none
  b.U32(0);  // layout.data_offset
  b.U32(static_cast<uint32_t>(data.size()));
  for (int64_t v : data) b.I64(v);
  return b.bytes();
}

std::vector<uint8_t> SerializePoseStamped(int64_t stamp_ns, const std::string& frame_id,
                                          const Eigen::Isometry3d& pose) {
  Bytes b;
  b.Header(stamp_ns, frame_id);
  QuaternionAndTranslation(&b, pose, true);
  return b.bytes();
}

std::vector<uint8_t> SerializeOdometry(int64_t stamp_ns, const std::string& frame_id,
                                       const std::string& child_frame_id,
                                       const PoseOdometrySample& s) {
  Bytes b;
  b.Header(stamp_ns, frame_id);
  b.String(child_frame_id);
  const Eigen::Vector3d t = s.odom_from_robot.translation();
  const Eigen::Quaterniond q = QuaternionReproducing(s.odom_from_robot.linear());
  for (double v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) b.F64(v);
  // float64[36] is a fixed-size array: no length prefix.
  for (int i = 0; i < 36; ++i) b.F64(s.has_pose_covariance ? s.pose_covariance(i / 6, i % 6) : 0.0);
  const Eigen::Vector3d v = s.has_twist ? s.linear_velocity_mps : Eigen::Vector3d::Zero();
  const Eigen::Vector3d w = s.has_twist ? s.angular_velocity_radps : Eigen::Vector3d::Zero();
  for (double x : {v.x(), v.y(), v.z(), w.x(), w.y(), w.z()}) b.F64(x);
  const bool twist_covariance = s.has_twist && s.has_twist_covariance;
  for (int i = 0; i < 36; ++i) b.F64(twist_covariance ? s.twist_covariance(i / 6, i % 6) : 0.0);
  return b.bytes();
}

std::vector<uint8_t> SerializeTfMessage(int64_t stamp_ns, const std::string& parent,
                                        const std::string& child,
                                        const Eigen::Isometry3d& parent_from_child) {
  Bytes b;
  b.U32(1);  // one geometry_msgs/TransformStamped
  b.Header(stamp_ns, parent);
  b.String(child);
  QuaternionAndTranslation(&b, parent_from_child, true);
  return b.bytes();
}

double RightProjectionTx(double fx, double baseline_m) {
  const double first = -fx * baseline_m;
  double tx = first;
  for (int i = 0; i < 64; ++i) {
    const double back = -tx / fx;
    if (back == baseline_m) return tx;
    tx = std::nextafter(tx, back < baseline_m ? -std::numeric_limits<double>::infinity()
                                              : std::numeric_limits<double>::infinity());
  }
  return first;
}

}  // namespace datasets
}  // namespace stereobench
