// The odometry packet parsers, the tick unwrapper and the odometry spec, on constructed bytes
// with known answers.
#include "odometry_protocol.h"

#include "stereobench/error.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

namespace stereobench {
namespace live {
namespace {

std::vector<uint8_t> Bytes(const std::string& s) {
  return std::vector<uint8_t>(s.begin(), s.end());
}

void Append(std::vector<uint8_t>* out, const std::vector<uint8_t>& more) {
  out->insert(out->end(), more.begin(), more.end());
}

std::vector<OdometryPacket> FeedAll(OdometryParser* parser, const std::vector<uint8_t>& bytes,
                                    size_t chunk) {
  std::vector<OdometryPacket> out;
  for (size_t i = 0; i < bytes.size(); i += chunk) {
    parser->Feed(bytes.data() + i, std::min(chunk, bytes.size() - i), &out);
  }
  return out;
}

TEST(Crc16, MatchesTheCcittFalseCheckValue) {
  const char* check = "123456789";
  EXPECT_EQ(Crc16CcittFalse(reinterpret_cast<const uint8_t*>(check), 9), 0x29B1);
  // Chaining over a split gives the same value.
  const uint16_t first = Crc16CcittFalse(reinterpret_cast<const uint8_t*>(check), 4);
  EXPECT_EQ(Crc16CcittFalse(reinterpret_cast<const uint8_t*>(check) + 4, 5, first), 0x29B1);
}

TEST(BinaryPacket, HasTheDocumentedLayout) {
  const std::vector<uint8_t> b = EncodeBinaryPacket({0x0102030405060708ull, -2, 0x11223344});
  ASSERT_EQ(b.size(), kBinaryPacketBytes);
  EXPECT_EQ(b[0], 0xAA);
  EXPECT_EQ(b[1], 0x55);
  EXPECT_EQ(b[2], 16);
  EXPECT_EQ(b[3], 0x08);  // t_us little-endian
  EXPECT_EQ(b[10], 0x01);
  EXPECT_EQ(b[11], 0xFE);  // -2 as int32 LE: FE FF FF FF
  EXPECT_EQ(b[14], 0xFF);
  EXPECT_EQ(b[15], 0x44);  // right LE
  EXPECT_EQ(b[18], 0x11);
  const uint16_t crc = Crc16CcittFalse(b.data() + 2, 17);
  EXPECT_EQ(b[19], crc & 0xFF);
  EXPECT_EQ(b[20], crc >> 8);
}

TEST(LineParser, DecodesPacketsSplitAnywhere) {
  std::string text;
  for (int i = 0; i < 20; ++i) {
    text += EncodeLinePacket({static_cast<uint64_t>(1000 * i), 7 * i, -3 * i});
  }
  for (size_t chunk : {1, 2, 5, 13, 1000}) {
    OdometryParser parser(OdometryProtocol::kLine, 32);
    const std::vector<OdometryPacket> p = FeedAll(&parser, Bytes(text), chunk);
    ASSERT_EQ(p.size(), 20u) << "chunk " << chunk;
    for (int i = 0; i < 20; ++i) {
      EXPECT_EQ(p[i].t_us, static_cast<uint64_t>(1000 * i));
      EXPECT_EQ(p[i].left_raw, 7 * i);
      EXPECT_EQ(p[i].right_raw, -3 * i);
    }
    EXPECT_EQ(parser.stats().good, 20);
    EXPECT_EQ(parser.stats().dropped(), 0);
  }
}

TEST(LineParser, CountsAndDropsCorruptedLines) {
  const std::string text =
      "100,1,2\n"
      "# a comment\n"
      "\n"
      "200, 3 ,4\r\n"                 // blanks and CRLF are fine
      "300,5\n"                       // two fields
      "abc,1,2\n"                     // not a number
      "400,1,2,3\n"                   // four fields
      "500,4294967296,0\n"            // beyond a 32-bit counter
      "600,-2147483649,0\n"           // below a signed 32-bit counter
      "-700,1,2\n"                    // negative time
      "800,1,2x\n"                    // trailing garbage
      "900,4294967295,-2147483648\n"  // both ends of the accepted range
      + std::string(200, '7') +
      "\n"  // overlong: one drop, not several
      "1000,9,10\n"
      "1100,11";  // cut off by the end of the stream
  OdometryParser parser(OdometryProtocol::kLine, 32);
  const std::vector<OdometryPacket> p = FeedAll(&parser, Bytes(text), 3);
  parser.Finish();
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(p[0].t_us, 100u);
  EXPECT_EQ(p[1].t_us, 200u);
  EXPECT_EQ(p[1].left_raw, 3);
  EXPECT_EQ(p[1].right_raw, 4);
  EXPECT_EQ(p[2].left_raw, 4294967295LL);
  EXPECT_EQ(p[2].right_raw, -2147483648LL);
  EXPECT_EQ(p[3].t_us, 1000u);
  const OdometryParseStats& s = parser.stats();
  EXPECT_EQ(s.good, 4);
  EXPECT_EQ(s.malformed, 7);
  EXPECT_EQ(s.overlong, 1);
  EXPECT_EQ(s.truncated, 1);
  EXPECT_EQ(s.dropped(), 9);
}

TEST(LineParser, SixteenBitCountersBoundTheTicks) {
  OdometryParser parser(OdometryProtocol::kLine, 16);
  const std::vector<OdometryPacket> p =
      FeedAll(&parser, Bytes("1,65535,-32768\n2,65536,0\n3,0,-32769\n"), 100);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(parser.stats().malformed, 2);
}

TEST(BinaryParser, ResynchronisesAfterNoiseAndCorruption) {
  std::vector<uint8_t> stream = {0x00, 0x13, 0xAA, 0x00, 0x55};  // noise, a lone sync byte
  Append(&stream, EncodeBinaryPacket({10, 1, 2}));
  std::vector<uint8_t> corrupted = EncodeBinaryPacket({20, 3, 4});
  corrupted[12] ^= 0x40;  // a payload bit flipped in transit
  Append(&stream, corrupted);
  std::vector<uint8_t> bad_length = EncodeBinaryPacket({30, 5, 6});
  bad_length[2] = 17;
  Append(&stream, bad_length);
  Append(&stream, EncodeBinaryPacket({40, -7, 2147483647}));
  // A corrupted packet whose payload holds a valid-looking header (AA 55 10): the false packet
  // it starts overlaps the next real one, whose start must not be skipped (one more bad checksum).
  std::vector<uint8_t> tricky = EncodeBinaryPacket({50, 0x1055AA, 0});
  tricky[19] ^= 0xFF;
  Append(&stream, tricky);
  Append(&stream, EncodeBinaryPacket({60, 8, 9}));
  std::vector<uint8_t> cut = EncodeBinaryPacket({70, 1, 1});
  cut.resize(12);
  Append(&stream, cut);

  for (size_t chunk : {1, 4, 21, 1000}) {
    OdometryParser parser(OdometryProtocol::kBinary, 32);
    const std::vector<OdometryPacket> p = FeedAll(&parser, stream, chunk);
    parser.Finish();
    ASSERT_EQ(p.size(), 3u) << "chunk " << chunk;
    EXPECT_EQ(p[0].t_us, 10u);
    EXPECT_EQ(p[1].t_us, 40u);
    EXPECT_EQ(p[1].left_raw, -7);
    EXPECT_EQ(p[1].right_raw, 2147483647);
    EXPECT_EQ(p[2].t_us, 60u);
    EXPECT_EQ(p[2].left_raw, 8);
    const OdometryParseStats& s = parser.stats();
    EXPECT_EQ(s.good, 3);
    EXPECT_EQ(s.bad_checksum, 3);
    EXPECT_EQ(s.bad_length, 1);
    EXPECT_EQ(s.truncated, 1);
    EXPECT_EQ(s.dropped(), 5);
    EXPECT_GT(s.skipped_bytes, 0);
  }
}

TEST(BinaryParser, NeverThrowsOnRandomBytes) {
  // A fixed pseudo-random stream (LCG): parsing must terminate and account for every packet.
  std::vector<uint8_t> noise(20000);
  uint32_t x = 12345;
  for (uint8_t& b : noise) {
    x = x * 1664525u + 1013904223u;
    b = static_cast<uint8_t>(x >> 24);
  }
  for (size_t i = 0; i < noise.size(); i += 997) noise[i] = 0xAA, noise[i + 1] = 0x55;
  for (OdometryProtocol protocol : {OdometryProtocol::kBinary, OdometryProtocol::kLine}) {
    OdometryParser parser(protocol, 32);
    const std::vector<OdometryPacket> p = FeedAll(&parser, noise, 333);
    parser.Finish();
    EXPECT_EQ(parser.stats().good, static_cast<int64_t>(p.size()));
    EXPECT_GT(parser.stats().dropped() + parser.stats().skipped_bytes, 0);
  }
}

TEST(TickUnwrapper, UnwrapsSixteenBitCountersBothWays) {
  TickUnwrapper u(16);
  EXPECT_EQ(u.Unwrap(65530), -6);  // sign-extended start just below the wrap
  EXPECT_EQ(u.Unwrap(65535), -1);
  EXPECT_EQ(u.Unwrap(3), 3);  // wrapped forward: +4
  EXPECT_EQ(u.Unwrap(10), 10);
  EXPECT_EQ(u.Unwrap(65534), -2);  // wrapped backward: -12
  EXPECT_EQ(u.Unwrap(-1), -1);     // a signed 16-bit value is the same counter state as 65535
  // Many forward wraps accumulate beyond the counter's range.
  int64_t raw = 65535, last = -1;
  for (int i = 0; i < 10; ++i) {
    raw = (raw + 30000) & 0xFFFF;
    last = u.Unwrap(raw);
  }
  EXPECT_EQ(last, -1 + 10 * 30000);
}

TEST(TickUnwrapper, UnwrapsThirtyTwoBitCounters) {
  TickUnwrapper u(32);
  EXPECT_EQ(u.Unwrap(2147483647), 2147483647);
  EXPECT_EQ(u.Unwrap(-2147483648LL), 2147483648LL);  // int32 overflow is one tick forward
  EXPECT_EQ(u.Unwrap(-2147483548LL), 2147483748LL);
  TickUnwrapper v(32);
  EXPECT_EQ(v.Unwrap(4294967290LL), -6);
  EXPECT_EQ(v.Unwrap(4), 4);
  EXPECT_EQ(v.Unwrap(4294967295LL), -1);
}

TEST(OdometrySpec, ParsesSerialAndUdp) {
  const OdometrySpec s =
      ParseOdometrySpec("serial:/dev/ttyUSB0?baud=57600&protocol=binary&bits=16");
  EXPECT_EQ(s.transport, OdometryTransport::kSerial);
  EXPECT_EQ(s.device, "/dev/ttyUSB0");
  EXPECT_EQ(s.baud, 57600);
  EXPECT_EQ(s.protocol, OdometryProtocol::kBinary);
  EXPECT_EQ(s.counter_bits, 16);
  EXPECT_EQ(s.clock, OdometryClock::kHost);
  const OdometrySpec u = ParseOdometrySpec("udp:127.0.0.1:5600?protocol=LINE,clock=device");
  EXPECT_EQ(u.transport, OdometryTransport::kUdp);
  EXPECT_EQ(u.address, "127.0.0.1");
  EXPECT_EQ(u.port, 5600);
  EXPECT_EQ(u.protocol, OdometryProtocol::kLine);
  EXPECT_EQ(u.clock, OdometryClock::kDevice);
  EXPECT_EQ(u.counter_bits, 32);
  EXPECT_EQ(ParseOdometrySpec("").transport, OdometryTransport::kNone);
  EXPECT_EQ(ParseOdometrySpec("none").transport, OdometryTransport::kNone);
}

TEST(OdometrySpec, NamesEveryProblem) {
  auto message = [](const std::string& spec) {
    try {
      ParseOdometrySpec(spec);
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kConfig);
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("tcp:1.2.3.4:5").find("expected serial:"), std::string::npos);
  EXPECT_NE(message("udp:127.0.0.1").find("PORT"), std::string::npos);
  EXPECT_NE(message("udp:127.0.0.1:70000").find("PORT"), std::string::npos);
  const std::string m = message("serial:/dev/ttyS0?baud=12345&protocol=csv&speed=1");
  EXPECT_NE(m.find("baud: expected one of"), std::string::npos) << m;
  EXPECT_NE(m.find("protocol: expected one of line, binary"), std::string::npos) << m;
  EXPECT_NE(m.find("speed: unknown key"), std::string::npos) << m;
  EXPECT_NE(message("udp:0.0.0.0:1?baud=9600").find("baud: unknown key"), std::string::npos);
  EXPECT_NE(message("serial:/dev/x?bits=24").find("bits: expected"), std::string::npos);
}

// Found by tests/fuzz/odometry_protocol_fuzz: the range check of a non-negative number ignored
// the lower bound, so udp:HOST:0 was accepted with port 0 (outside [1, 65535]).
TEST(OdometrySpec, PortZeroIsRejected) {
  for (const char* spec : {"udp:127.0.0.1:0", "udp:127.0.0.1:00?protocol=binary"}) {
    try {
      const OdometrySpec s = ParseOdometrySpec(spec);
      ADD_FAILURE() << spec << " parsed with port " << s.port;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kConfig);
      EXPECT_NE(std::string(e.what()).find("PORT in [1, 65535]"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(ParseOdometrySpec("udp:127.0.0.1:1").port, 1);
  // The line protocol's ticks still accept 0 (their range includes negative values).
  OdometryPacket p;
  EXPECT_TRUE(ParseOdometryLine("0,0,0", 5, -32768, 65535, &p));
}

}  // namespace
}  // namespace live
}  // namespace stereobench
