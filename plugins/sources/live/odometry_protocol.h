// Wheel-encoder packets as robots send them over a serial port or UDP, and the odometry spec that
// names such a source. Pure byte-in, packet-out code with no I/O, so that tests and fuzzers reach
// it without a device (odometry_reader.h does the I/O). Internal to the `live` source plugin:
// compiled into it and into the tests and the fuzzer that reach these parsers directly.
//
// Two protocols carry the same packet {t_us, left, right}:
//
//   line    ASCII, one packet per line: `t_us,left_ticks,right_ticks\n` (decimal; t_us unsigned,
//           ticks optionally signed; an optional '\r' before '\n'; blank lines and lines starting
//           with '#' are ignored; at most kMaxLineBytes bytes per line).
//
//   binary  21 bytes, little-endian:
//             offset 0  uint8   0xAA          sync 1
//             offset 1  uint8   0x55          sync 2
//             offset 2  uint8   16            payload length (only 16 is defined)
//             offset 3  uint64  t_us          device time, microseconds
//             offset 11 int32   left_ticks    raw counter value of the left wheel
//             offset 15 int32   right_ticks   raw counter value of the right wheel
//             offset 19 uint16  crc           CRC-16/CCITT-FALSE of bytes 2..18 (length+payload)
//
// Ticks are the encoder's raw counter value; counters of `counter_bits` bits (16 or 32) wrap
// around, and TickUnwrapper turns them into cumulative int64 ticks.
//
// Malformed input never throws: every rejected packet is counted in OdometryParseStats and the
// parser resynchronises (at the next '\n' for lines, at the next 0xAA 0x55 after the first sync
// byte of a bad packet for binary).
#ifndef STEREOBENCH_PLUGINS_SOURCES_LIVE_ODOMETRY_PROTOCOL_H_
#define STEREOBENCH_PLUGINS_SOURCES_LIVE_ODOMETRY_PROTOCOL_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace stereobench {
namespace live {

enum class OdometryProtocol { kLine, kBinary };

// One decoded packet, before unwrapping.
struct OdometryPacket {
  uint64_t t_us = 0;      // device time stamp, microseconds (any epoch)
  int64_t left_raw = 0;   // raw counter value as sent
  int64_t right_raw = 0;  // raw counter value as sent
};

// What a parser has seen so far. A packet is either good or counted in exactly one of the
// rejection counters.
struct OdometryParseStats {
  int64_t good = 0;          // packets decoded
  int64_t malformed = 0;     // line: not three integers, or a count outside the counter's range
  int64_t overlong = 0;      // line: longer than kMaxLineBytes (discarded up to its '\n')
  int64_t bad_checksum = 0;  // binary: CRC mismatch
  int64_t bad_length = 0;    // binary: length byte other than 16
  int64_t truncated = 0;     // a packet cut short by the end of the stream or of a datagram
  // binary: bytes discarded while looking for a sync (noise, the rest of a rejected packet)
  int64_t skipped_bytes = 0;

  // Packets rejected, all reasons together.
  int64_t dropped() const { return malformed + overlong + bad_checksum + bad_length + truncated; }
  OdometryParseStats& operator+=(const OdometryParseStats& o);
};

constexpr size_t kMaxLineBytes = 80;
constexpr uint8_t kSync1 = 0xAA;
constexpr uint8_t kSync2 = 0x55;
constexpr uint8_t kBinaryPayloadBytes = 16;
constexpr size_t kBinaryPacketBytes = 3 + kBinaryPayloadBytes + 2;  // 21

// CRC-16/CCITT-FALSE: polynomial 0x1021, initial value 0xFFFF, no reflection, no final xor
// (check value of "123456789": 0x29B1).
uint16_t Crc16CcittFalse(const uint8_t* data, size_t size, uint16_t crc = 0xFFFF);

// Encoders of both protocols (for simulators, tests and fuzz seeds).
std::string EncodeLinePacket(const OdometryPacket& packet);
std::vector<uint8_t> EncodeBinaryPacket(const OdometryPacket& packet);

// Incremental decoder of a byte stream. Feed() takes any split of the stream (a packet may arrive
// in pieces); Finish() ends the stream and counts a pending partial packet as truncated.
class OdometryParser {
 public:
  // `counter_bits` (16, 32 or 64) bounds the tick values the line protocol accepts:
  // [-2^(bits-1), 2^bits - 1], so that a counter sent signed or unsigned both fit.
  OdometryParser(OdometryProtocol protocol, int counter_bits);

  // Decodes what `data` completes and appends the packets to `out` in stream order.
  void Feed(const uint8_t* data, size_t size, std::vector<OdometryPacket>* out);
  // Ends the stream (or one datagram): a pending partial packet is counted as truncated and
  // discarded. The parser can be fed again afterwards.
  void Finish();

  const OdometryParseStats& stats() const { return stats_; }
  OdometryProtocol protocol() const { return protocol_; }

 private:
  void FeedLine(const uint8_t* data, size_t size, std::vector<OdometryPacket>* out);
  void FeedBinary(const uint8_t* data, size_t size, std::vector<OdometryPacket>* out);
  void EndLine(std::vector<OdometryPacket>* out);

  OdometryProtocol protocol_;
  int64_t min_ticks_;
  int64_t max_ticks_;
  OdometryParseStats stats_;
  std::string line_;             // line protocol: the current line so far
  bool discarding_ = false;      // line protocol: inside an overlong line
  std::vector<uint8_t> buffer_;  // binary protocol: bytes not yet consumed
};

// Parses one complete line (without its '\n') of the line protocol. Returns false when it is not
// `t_us,left,right` with ticks in [min_ticks, max_ticks].
bool ParseOdometryLine(const char* data, size_t size, int64_t min_ticks, int64_t max_ticks,
                       OdometryPacket* out);

// Turns a wrapping `bits`-bit counter (16, 32 or 64) into cumulative int64 ticks: each step is
// the difference to the previous value modulo 2^bits, taken in [-2^(bits-1), 2^(bits-1)), so a
// wheel may turn up to half the counter's range between two samples in either direction. The
// first value starts the count at its own value (sign-extended).
class TickUnwrapper {
 public:
  explicit TickUnwrapper(int bits);
  int64_t Unwrap(int64_t raw);
  void Reset() { started_ = false; }

 private:
  int bits_;
  uint64_t mask_;
  bool started_ = false;
  uint64_t last_raw_ = 0;
  int64_t cumulative_ = 0;
};

// Where an odometry source is and how to read it:
//
//   serial:/dev/ttyUSB0?baud=115200&protocol=line&bits=32&clock=host
//   udp:127.0.0.1:5600?protocol=binary
//   none                                      (or an empty string: no odometry)
//
// Query keys (separated by '&' or ','; ',' lets the spec sit inside a dataset spec's query):
//   protocol  line | binary                       default line
//   bits      16 | 32 | 64 counter width          default 32
//   clock     host | device                       default host
//   baud      serial only: a standard rate        default 115200
enum class OdometryTransport { kNone, kSerial, kUdp };
enum class OdometryClock {
  kHost,    // t_ns = host monotonic clock when the packet's bytes were read (default)
  kDevice,  // t_ns = t_us * 1000: the device stamps with the host's monotonic clock
};

struct OdometrySpec {
  OdometryTransport transport = OdometryTransport::kNone;
  std::string device;   // serial: the tty path
  std::string address;  // udp: the address to bind (dotted IPv4)
  int port = 0;         // udp: the port to bind, 1..65535
  int baud = 115200;    // serial: line rate, bit/s
  OdometryProtocol protocol = OdometryProtocol::kLine;
  int counter_bits = 32;  // 16, 32 or 64
  OdometryClock clock = OdometryClock::kHost;
};

// Parses an odometry spec; throws Error(kConfig) "odometry 'SPEC': what was expected, found".
OdometrySpec ParseOdometrySpec(const std::string& text);
// The standard termios rates accepted by `baud`.
std::vector<int> SupportedBaudRates();

}  // namespace live
}  // namespace stereobench

#endif  // STEREOBENCH_PLUGINS_SOURCES_LIVE_ODOMETRY_PROTOCOL_H_
