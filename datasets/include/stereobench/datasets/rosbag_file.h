// Reading the containers of ROS recordings: ROS 1 bags (format 2.0, uncompressed, bz2 or lz4
// chunks) and ROS 2 bags in their sqlite3 storage (a folder with metadata.yaml and *.db3, or one
// .db3 file). Both readers are our own (see docs/rosbag.md for why not Debian's librosbag): they
// check every length against the bytes present, so a truncated or corrupt bag is refused or
// read up to the damage with a message naming the bag and the byte offset, never a crash.
//
// A BagFile lists topics and messages (in the order they were recorded) and hands out the
// serialized bytes of one message on demand; decoding the messages is rosbag_messages.h.
#ifndef STEREOBENCH_DATASETS_ROSBAG_FILE_H_
#define STEREOBENCH_DATASETS_ROSBAG_FILE_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace stereobench {
namespace datasets {

// How a topic's messages are serialized.
enum class BagEncoding {
  kRos1,  // ROS 1 serialization: little-endian, packed, uint32 lengths
  kCdr,   // ROS 2 CDR (XCDR1 with 4-byte encapsulation header), aligned primitives
};

struct BagTopic {
  std::string name;      // "/cam0/image_raw"
  std::string type;      // normalised to "pkg/Name" (ROS 2's "pkg/msg/Name" loses "/msg")
  std::string raw_type;  // as stored in the bag
  BagEncoding encoding = BagEncoding::kRos1;
  int64_t count = 0;       // messages of this topic
  int64_t first_t_ns = 0;  // record (receive) time of the first message
  int64_t last_t_ns = 0;   // and of the last
};

struct BagMessageRef {
  int topic = -1;              // index into BagFile::topics()
  int64_t t_ns = 0;            // record (receive) time, not the header stamp
  int64_t index_in_topic = 0;  // 0-based position among the topic's messages, for messages
};

struct BagOpenOptions {
  // A damaged region (truncated file, a chunk that fails to decompress, a record with impossible
  // lengths): false = refuse the bag with Error(kInput); true = skip what is damaged, read the
  // rest and record "bag: what was skipped" in BagFile::warnings().
  bool skip_damaged = false;
  // A decompressed chunk larger than this (and larger than 1000 times its compressed size) is
  // refused as corrupt rather than allocated.
  int64_t max_chunk_bytes = int64_t{64} << 20;
};

class BagFile {
 public:
  virtual ~BagFile() = default;

  // "ros1" or "ros2-sqlite3".
  virtual std::string Format() const = 0;
  const std::string& path() const { return path_; }
  const std::vector<BagTopic>& topics() const { return topics_; }
  // Every message, in record order (ROS 2: ordered by timestamp, then id).
  const std::vector<BagMessageRef>& messages() const { return messages_; }
  // What was skipped with skip_damaged (and a truncated ROS 1 bag's missing index), one line each.
  const std::vector<std::string>& warnings() const { return warnings_; }
  // Index of the topic called `name`, -1 when absent.
  int FindTopic(const std::string& name) const;

  // The serialized bytes of messages()[i]. Throws Error(kInput) naming the bag when they cannot
  // be read (a file changed under the reader, a database error).
  virtual std::vector<uint8_t> Read(size_t i) const = 0;

 protected:
  std::string path_;
  std::vector<BagTopic> topics_;
  std::vector<BagMessageRef> messages_;
  std::vector<std::string> warnings_;
};

// Opens `path`: a ROS 1 .bag file, a ROS 2 bag folder (metadata.yaml + *.db3), or a .db3 file.
// Throws Error(kInput) "path: what is wrong" for anything else (an MCAP bag is named as such and
// refused: no reader for it is built in).
std::unique_ptr<BagFile> OpenBag(const std::string& path, const BagOpenOptions& options = {});

// The ROS 1 reader on bytes in memory (`name` is used in messages): what the fuzzer drives.
std::unique_ptr<BagFile> OpenRos1BagFromMemory(std::vector<uint8_t> bytes, const std::string& name,
                                               const BagOpenOptions& options = {});

// "pkg/msg/Name" -> "pkg/Name"; other names unchanged.
std::string NormalizeRosType(const std::string& type);

}  // namespace datasets
}  // namespace stereobench

#endif  // STEREOBENCH_DATASETS_ROSBAG_FILE_H_
