// A writer of ROS 1 bags (format 2.0, http://wiki.ros.org/Bags/Format/2.0): uncompressed chunks,
// each followed by its index data records, then the connection and chunk info records that
// ROS's tools (python3-rosbag, rosbag info) and our reader (rosbag_file.h) use as the index.
// The message serializers write the ROS 1 wire format of the few types `dataset export` needs.
#ifndef STEREOBENCH_DATASETS_ROSBAG_WRITER_H_
#define STEREOBENCH_DATASETS_ROSBAG_WRITER_H_

#include "stereobench/types.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace stereobench {
namespace datasets {

// A message type as a connection header names it: "sensor_msgs/Image", its MD5 sum and its full
// definition text (the type and every type it uses), as genmsg computes them.
struct RosMessageType {
  std::string type;
  std::string md5sum;
  std::string definition;
};

// The types of rosbag_writer_definitions.h.
const RosMessageType& RosImageType();
const RosMessageType& RosCameraInfoType();
const RosMessageType& RosInt64MultiArrayType();
const RosMessageType& RosPoseStampedType();
const RosMessageType& RosTfMessageType();
const RosMessageType& RosOdometryType();

class Ros1BagWriter {
 public:
  // Creates `path` (truncating it) and writes the version line and a placeholder bag header.
  // Throws Error(kIo) naming the file.
  explicit Ros1BagWriter(const std::string& path);
  ~Ros1BagWriter();  // closes the file without the index (call Close for a readable bag)
  Ros1BagWriter(const Ros1BagWriter&) = delete;
  Ros1BagWriter& operator=(const Ros1BagWriter&) = delete;

  // A connection (topic of one type); returns its id for Write. `latching` marks it as a
  // latched publisher's (/tf_static).
  uint32_t AddConnection(const std::string& topic, const RosMessageType& type,
                         bool latching = false);
  // One serialized message at receive time t_ns (>= 0). Throws Error(kInput) on a negative time
  // or an unknown connection, Error(kIo) on a write failure.
  void Write(uint32_t connection, int64_t t_ns, const std::vector<uint8_t>& message);
  // Writes the last chunk, the connection and chunk info records and the final bag header.
  void Close();

 private:
  struct Connection {
    std::string topic;
    RosMessageType type;
    bool latching = false;
    bool in_a_chunk = false;  // its connection record was written into a chunk
  };
  struct ChunkInfo {
    uint64_t position = 0;
    int64_t start_ns = 0, end_ns = 0;
    std::map<uint32_t, uint32_t> counts;  // connection -> messages in the chunk
  };

  void FlushChunk();
  void Put(const std::vector<uint8_t>& bytes);
  std::vector<uint8_t> ConnectionRecord(uint32_t id) const;

  std::string path_;
  std::FILE* file_ = nullptr;
  uint64_t position_ = 0;
  std::vector<Connection> connections_;
  std::vector<uint8_t> chunk_;  // records of the open chunk
  // The open chunk's index: connection -> (t_ns, offset of the message record in the chunk).
  std::map<uint32_t, std::vector<std::pair<int64_t, uint32_t>>> chunk_index_;
  int64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::vector<ChunkInfo> chunks_;
};

// ROS 1 serializations. `frame_id` goes into the std_msgs/Header, whose seq is 0.
std::vector<uint8_t> SerializeMono8Image(int64_t stamp_ns, const std::string& frame_id,
                                         const cv::Mat& image);
// A rectified pinhole camera: D empty (plumb_bob), R identity, K and P from `camera`;
// P[3] = `p_tx` (-fx * baseline for the right camera, 0 for the left).
std::vector<uint8_t> SerializeCameraInfo(int64_t stamp_ns, const std::string& frame_id,
                                         const PinholeStereo& camera, double p_tx);
std::vector<uint8_t> SerializeInt64MultiArray(const std::vector<int64_t>& data);
std::vector<uint8_t> SerializePoseStamped(int64_t stamp_ns, const std::string& frame_id,
                                          const Eigen::Isometry3d& pose);
// A nav_msgs/Odometry: header (stamp, frame_id), child_frame_id, the pose odom_from_robot and its
// covariance, the twist and its covariance; a covariance or twist the sample does not have is
// written as zeros (ROS's "unknown"). The quaternion is one whose matrix (Eigen's, of the
// normalized quaternion: what our rosbag source computes) is the pose's rotation bit for bit
// whenever one lies within 3 ulps per component of Eigen's quaternion of it.
std::vector<uint8_t> SerializeOdometry(int64_t stamp_ns, const std::string& frame_id,
                                       const std::string& child_frame_id,
                                       const PoseOdometrySample& sample);
// A tf2_msgs/TFMessage with one transform parent_from_child.
std::vector<uint8_t> SerializeTfMessage(int64_t stamp_ns, const std::string& parent,
                                        const std::string& child,
                                        const Eigen::Isometry3d& parent_from_child);

// P[3] of the right camera: -fx * baseline, moved by a few ulps to the double for which
// -P[3] / fx gives `baseline_m` back exactly (what the readers compute); -fx * baseline when
// none within 64 ulps does.
double RightProjectionTx(double fx, double baseline_m);

}  // namespace datasets
}  // namespace stereobench

#endif  // STEREOBENCH_DATASETS_ROSBAG_WRITER_H_
