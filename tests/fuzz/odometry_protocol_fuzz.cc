// Both odometry packet protocols, the tick unwrapper and the odometry spec
// (plugins/sources/live/odometry_protocol.h). Byte 0 picks the protocol and counter width, byte 1
// the size of the pieces the stream is fed in; the rest is the stream (and, as text, an odometry
// spec). Properties: every packet is counted once (good == packets decoded); feeding in pieces
// gives the packets of feeding at once; decoded packets re-encode to bytes that decode to
// themselves.
#include "fuzz_util.h"
#include "odometry_protocol.h"
#include "stereobench/error.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sd = stereobench::live;

namespace {

bool Same(const sd::OdometryPacket& a, const sd::OdometryPacket& b) {
  return a.t_us == b.t_us && a.left_raw == b.left_raw && a.right_raw == b.right_raw;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const sd::OdometryProtocol protocol =
      (data[0] & 1) ? sd::OdometryProtocol::kBinary : sd::OdometryProtocol::kLine;
  const int bits_choices[] = {16, 32, 64, 16};
  const int bits = bits_choices[(data[0] >> 1) & 3];
  const size_t piece = 1 + data[1] % 32;
  const uint8_t* stream = data + 2;
  const size_t n = size - 2;

  sd::OdometryParser whole(protocol, bits);
  std::vector<sd::OdometryPacket> all;
  whole.Feed(stream, n, &all);
  whole.Finish();
  SB_FUZZ_CHECK(whole.stats().good == static_cast<int64_t>(all.size()));

  sd::OdometryParser pieces(protocol, bits);
  std::vector<sd::OdometryPacket> split;
  for (size_t i = 0; i < n; i += piece) pieces.Feed(stream + i, std::min(piece, n - i), &split);
  pieces.Finish();
  SB_FUZZ_CHECK(split.size() == all.size());
  for (size_t i = 0; i < all.size(); ++i) SB_FUZZ_CHECK(Same(split[i], all[i]));
  SB_FUZZ_CHECK(pieces.stats().dropped() == whole.stats().dropped());

  sd::TickUnwrapper left(bits), right(bits);
  for (const sd::OdometryPacket& p : all) {
    (void)left.Unwrap(p.left_raw);
    (void)right.Unwrap(p.right_raw);
    sd::OdometryParser again(protocol, bits);
    std::vector<sd::OdometryPacket> back;
    if (protocol == sd::OdometryProtocol::kLine) {
      const std::string line = sd::EncodeLinePacket(p);
      again.Feed(reinterpret_cast<const uint8_t*>(line.data()), line.size(), &back);
    } else {
      const std::vector<uint8_t> bytes = sd::EncodeBinaryPacket(p);
      SB_FUZZ_CHECK(bytes.size() == sd::kBinaryPacketBytes);
      again.Feed(bytes.data(), bytes.size(), &back);
    }
    SB_FUZZ_CHECK(back.size() == 1 && Same(back[0], p));
  }

  const std::string text(reinterpret_cast<const char*>(stream), n);
  sd::OdometryPacket packet;
  (void)sd::ParseOdometryLine(text.data(), text.size(), INT64_MIN, INT64_MAX, &packet);
  try {
    const sd::OdometrySpec spec = sd::ParseOdometrySpec(text);
    SB_FUZZ_CHECK(spec.counter_bits == 16 || spec.counter_bits == 32 || spec.counter_bits == 64);
    if (spec.transport == sd::OdometryTransport::kUdp) {
      SB_FUZZ_CHECK(spec.port >= 1 && spec.port <= 65535);
    }
  } catch (const stereobench::Error&) {
  }
  return 0;
}
