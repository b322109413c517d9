// The ROS 1 bag reader (datasets/rosbag_file.h) and the message decoders (rosbag_messages.h):
// the input is a bag file. Byte 0 of the input also picks whether damage is skipped or refused.
// Properties: a bag that opens has consistent topic counts, and every message it lists reads back
// (a second decompression gives what the scan saw); decoders and topic picking throw
// stereobench::Error or succeed, for both serializations (ROS 1 and CDR) of the same bytes.
// Compressed images are not decoded here: that is OpenCV's imdecode, not ours.
#include "fuzz_util.h"
#include "stereobench/datasets/rosbag.h"
#include "stereobench/datasets/rosbag_file.h"
#include "stereobench/datasets/rosbag_messages.h"
#include "stereobench/error.h"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

namespace sd = stereobench::datasets;
using stereobench::Error;

namespace {

template <typename F>
void Try(F f) {
  try {
    f();
  } catch (const Error&) {
  }
}

void DecodeAll(const std::vector<uint8_t>& bytes, const std::string& type,
               sd::BagEncoding encoding) {
  Try([&] { sd::DecodeHeaderOnly(bytes, encoding); });
  Try([&] {
    const sd::RosImage image = sd::DecodeImage(bytes, encoding);
    if (type == "sensor_msgs/Image") sd::ImageToGray(image);
  });
  Try([&] { sd::DecodeCompressedImage(bytes, encoding); });
  Try([&] {
    const sd::RosCameraInfo info = sd::DecodeCameraInfo(bytes, encoding);
    // The checks of a pair, without building remap tables of the fuzzed size.
    sd::StereoFromCameraInfo(info, info, sd::RemapMode::kNever, "fuzz");
  });
  Try([&] { sd::DecodeJointState(bytes, encoding); });
  Try([&] { sd::DecodeOdometry(bytes, encoding); });
  Try([&] { sd::DecodePoseStamped(bytes, encoding); });
  Try([&] { sd::DecodeTfMessage(bytes, encoding); });
  Try([&] { sd::DecodeTicks(bytes, encoding, "std_msgs/Int32MultiArray"); });
  Try([&] { sd::DecodeTicks(bytes, encoding, "std_msgs/Int64MultiArray"); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  sd::BagOpenOptions options;
  options.skip_damaged = (data[0] & 1) != 0;
  options.max_chunk_bytes = 1 << 20;
  std::vector<uint8_t> bytes(data + 1, data + size);
  std::unique_ptr<sd::BagFile> bag;
  try {
    bag = sd::OpenRos1BagFromMemory(std::move(bytes), "fuzz.bag", options);
  } catch (const Error&) {
    return 0;
  }
  int64_t total = 0;
  for (const sd::BagTopic& t : bag->topics()) total += t.count;
  SB_FUZZ_CHECK(total == static_cast<int64_t>(bag->messages().size()));
  size_t decoded = 0;
  for (size_t i = 0; i < bag->messages().size(); ++i) {
    const sd::BagMessageRef& m = bag->messages()[i];
    SB_FUZZ_CHECK(m.topic >= 0 && m.topic < static_cast<int>(bag->topics().size()));
    SB_FUZZ_CHECK(m.index_in_topic < bag->topics()[m.topic].count);
    std::vector<uint8_t> message;
    try {
      message = bag->Read(i);
    } catch (const Error& e) {
      std::fprintf(stderr, "a listed message does not read back: %s\n", e.what());
      std::abort();
    }
    if (decoded++ < 64) {
      DecodeAll(message, bag->topics()[m.topic].type, sd::BagEncoding::kRos1);
      DecodeAll(message, bag->topics()[m.topic].type, sd::BagEncoding::kCdr);
    }
  }
  Try([&] { sd::PickRosbagTopics(*bag, sd::RosbagOptions()); });
  return 0;
}
