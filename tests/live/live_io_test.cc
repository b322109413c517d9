// The I/O helpers of the live source without hardware: encoders over a pseudo-terminal and over
// UDP on loopback, the stereo pairer, and the capture thread on image sequences and an MJPG video.
#include "camera_capture.h"
#include "live_test_support.h"
#include "odometry_reader.h"
#include "stereobench/error.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <arpa/inet.h>
#include <atomic>
#include <netinet/in.h>
#include <sys/socket.h>
#include <thread>

namespace stereobench {
namespace live {
namespace {

using live::EncodeBinaryPacket;
using live::EncodeLinePacket;
using live::OdometryPacket;
using live_test::PtyPair;
using live_test::WaitFor;

// A fake clock for the reader: each reading advances 1 ms, so stamps are known.
std::atomic<int64_t> g_fake_now{0};
int64_t FakeNow() { return g_fake_now += 1'000'000; }

std::vector<WheelOdometrySample> TakeAll(OdometryReader* reader) {
  std::vector<WheelOdometrySample> out;
  reader->TakeAll(&out);
  return out;
}

TEST(PtyOdometry, LineProtocolWithCorruptedPartialAndWrappedPackets) {
  PtyPair pty;
  OdometryReader reader(
      live::ParseOdometrySpec("serial:" + pty.slave_path() + "?baud=115200&protocol=line&bits=16"),
      &SteadyNowNs);
  // A 16-bit left counter wrapping forward, a right one wrapping backward.
  pty.Write("1000,65500,20\n");
  pty.Write("2000,655");  // a packet in two pieces
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  pty.Write("35,10\n");
  pty.Write("garbage line\n3000,10\n");                     // two malformed
  pty.Write("4000,30,65530\n5000,70000,1\n");               // the second is beyond 16 bits
  pty.Write(std::string(300, 'x') + "\n6000,100,65500\n");  // overlong, then good
  pty.Write("7000,1");                                      // cut short by the end of the run
  ASSERT_TRUE(WaitFor([&] { return reader.stats().parse.good == 4; })) << reader.stats().parse.good;
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  reader.Stop();
  const OdometryStats s = reader.stats();
  EXPECT_EQ(s.parse.good, 4);
  EXPECT_EQ(s.parse.malformed, 3);
  EXPECT_EQ(s.parse.overlong, 1);
  EXPECT_EQ(s.parse.truncated, 1);
  EXPECT_EQ(s.dropped(), 5);
  const std::vector<WheelOdometrySample> samples = TakeAll(&reader);
  ASSERT_EQ(samples.size(), 4u);
  // Left: 65500 (-36 sign-extended) -> 65535 (+35) -> 30 (+31, wrapped) -> 100 (+70).
  EXPECT_EQ(samples[0].left_ticks, -36);
  EXPECT_EQ(samples[1].left_ticks, -1);
  EXPECT_EQ(samples[2].left_ticks, 30);
  EXPECT_EQ(samples[3].left_ticks, 100);
  // Right: 20 -> 10 (-10) -> 65530 (-16, wrapped backward) -> 65500 (-30).
  EXPECT_EQ(samples[0].right_ticks, 20);
  EXPECT_EQ(samples[1].right_ticks, 10);
  EXPECT_EQ(samples[2].right_ticks, -6);
  EXPECT_EQ(samples[3].right_ticks, -36);
  for (size_t i = 1; i < samples.size(); ++i) EXPECT_GT(samples[i].t_ns, samples[i - 1].t_ns);
}

TEST(PtyOdometry, BinaryProtocolWithCorruptionAndThirtyTwoBitWrap) {
  PtyPair pty;
  OdometryReader reader(live::ParseOdometrySpec("serial:" + pty.slave_path() + "?protocol=binary"),
                        &SteadyNowNs);
  std::vector<uint8_t> stream = {0x01, 0x02};  // noise
  auto add = [&stream](const std::vector<uint8_t>& b) {
    stream.insert(stream.end(), b.begin(), b.end());
  };
  add(EncodeBinaryPacket({1, 2147483600, -5}));
  std::vector<uint8_t> bad = EncodeBinaryPacket({2, 0, 0});
  bad[5] ^= 0x01;
  add(bad);
  add(EncodeBinaryPacket({3, -2147483600, -2147483648LL}));  // left wrapped forward by 96
  add(EncodeBinaryPacket({4, -2147483500, 2147483647}));     // right wrapped backward by 1
  std::vector<uint8_t> cut = EncodeBinaryPacket({5, 0, 0});
  cut.resize(10);
  // Written in odd pieces so that packets straddle reads.
  for (size_t i = 0; i < stream.size(); i += 7) {
    pty.Write(stream.data() + i, std::min<size_t>(7, stream.size() - i));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  pty.Write(cut);
  ASSERT_TRUE(WaitFor([&] { return reader.stats().parse.good == 3; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  reader.Stop();
  const OdometryStats s = reader.stats();
  EXPECT_EQ(s.parse.bad_checksum, 1);
  EXPECT_EQ(s.parse.truncated, 1);
  EXPECT_EQ(s.dropped(), 2);
  const std::vector<WheelOdometrySample> samples = TakeAll(&reader);
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_EQ(samples[0].left_ticks, 2147483600LL);
  EXPECT_EQ(samples[1].left_ticks, 2147483600LL + 96);
  EXPECT_EQ(samples[2].left_ticks, 2147483600LL + 196);
  EXPECT_EQ(samples[0].right_ticks, -5);
  EXPECT_EQ(samples[1].right_ticks, -2147483648LL);
  EXPECT_EQ(samples[2].right_ticks, -2147483649LL);
}

TEST(PtyOdometry, FramesGetTheSamplesSinceThePreviousFrame) {
  PtyPair pty;
  g_fake_now = 0;
  OdometryReader reader(live::ParseOdometrySpec("serial:" + pty.slave_path()), &FakeNow);
  for (int i = 0; i < 6; ++i) {
    pty.Write(EncodeLinePacket({static_cast<uint64_t>(i), i, i}));
    ASSERT_TRUE(WaitFor([&] { return reader.received() == i + 1; }));
  }
  // Host stamps: 1, 2, ..., 6 ms (one clock reading per read()).
  std::vector<WheelOdometrySample> first, second, third;
  reader.TakeUpTo(0, 2'000'000, true, &first);  // the first frame: everything up to its time
  reader.TakeUpTo(2'000'000, 4'500'000, false, &second);
  reader.TakeUpTo(4'500'000, 4'600'000, false, &third);
  ASSERT_EQ(first.size(), 2u);
  ASSERT_EQ(second.size(), 2u);
  EXPECT_TRUE(third.empty());
  EXPECT_EQ(first[0].t_ns, 1'000'000);
  EXPECT_EQ(second[0].t_ns, 3'000'000);
  EXPECT_EQ(second[1].left_ticks, 3);
  reader.Stop();
  EXPECT_EQ(TakeAll(&reader).size(), 2u);
  EXPECT_EQ(reader.stats().delivered, 4);
}

TEST(PtyOdometry, DeviceClockDropsLateAndNonMonotonicSamples) {
  PtyPair pty;
  OdometryReader reader(live::ParseOdometrySpec("serial:" + pty.slave_path() + "?clock=device"),
                        &SteadyNowNs);
  pty.Write("1000,0,0\n3000,1,1\n2000,2,2\n5000,3,3\n9000,4,4\n");
  ASSERT_TRUE(WaitFor([&] { return reader.stats().parse.good == 5; }));
  reader.Stop();
  EXPECT_EQ(reader.stats().non_monotonic, 1);  // 2000 after 3000
  std::vector<WheelOdometrySample> a, b;
  reader.TakeUpTo(0, 3'000'000, true, &a);  // device stamps: t_ns = t_us * 1000
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[1].t_ns, 3'000'000);
  EXPECT_EQ(a[1].left_ticks, 1);
  // A frame already delivered at 6 ms: the 5 ms sample arrived too late for it.
  reader.TakeUpTo(6'000'000, 9'000'000, false, &b);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].t_ns, 9'000'000);
  EXPECT_EQ(reader.stats().late, 1);
  EXPECT_EQ(reader.stats().dropped(), 2);
}

TEST(PtyOdometry, ANonTerminalIsRefusedWithItsName) {
  try {
    OdometryReader reader(live::ParseOdometrySpec("serial:/dev/null"), &SteadyNowNs);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/null"), std::string::npos) << e.what();
  }
}

// A free UDP port on loopback (bound once and released).
int FreeUdpPort() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
  socklen_t len = sizeof(addr);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(fd);
  return ntohs(addr.sin_port);
}

void SendTo(int port, const std::vector<uint8_t>& datagram) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::sendto(fd, datagram.data(), datagram.size(), 0, reinterpret_cast<sockaddr*>(&addr),
           sizeof(addr));
  ::close(fd);
}

TEST(UdpOdometry, BinaryDatagramsOnLoopback) {
  const int port = FreeUdpPort();
  OdometryReader reader(
      live::ParseOdometrySpec("udp:127.0.0.1:" + std::to_string(port) + "?protocol=binary&bits=16"),
      &SteadyNowNs);
  std::vector<uint8_t> two = EncodeBinaryPacket({1, 65530, 0});  // two packets in one datagram
  const std::vector<uint8_t> b = EncodeBinaryPacket({2, 4, 1});  // left wrapped: +10
  two.insert(two.end(), b.begin(), b.end());
  SendTo(port, two);
  std::vector<uint8_t> corrupted = EncodeBinaryPacket({3, 9, 9});
  corrupted[20] ^= 0x10;
  SendTo(port, corrupted);
  // A datagram ending in half a packet: that half is not joined to the next datagram.
  std::vector<uint8_t> half = EncodeBinaryPacket({4, 20, 2});
  half.resize(15);
  SendTo(port, half);
  SendTo(port, EncodeBinaryPacket({5, 30, 3}));
  ASSERT_TRUE(WaitFor([&] { return reader.stats().parse.good == 3; }));
  reader.Stop();
  const OdometryStats s = reader.stats();
  EXPECT_EQ(s.parse.bad_checksum, 1);
  EXPECT_EQ(s.parse.truncated, 1);
  const std::vector<WheelOdometrySample> samples = TakeAll(&reader);
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_EQ(samples[0].left_ticks, -6);
  EXPECT_EQ(samples[1].left_ticks, 4);
  EXPECT_EQ(samples[2].left_ticks, 30);
  EXPECT_EQ(samples[2].right_ticks, 3);
}

TEST(UdpOdometry, LineDatagramsMayOmitTheFinalNewline) {
  const int port = FreeUdpPort();
  OdometryReader reader(
      live::ParseOdometrySpec("udp:127.0.0.1:" + std::to_string(port) + "?protocol=line"),
      &SteadyNowNs);
  auto send = [port](const std::string& s) {
    SendTo(port, std::vector<uint8_t>(s.begin(), s.end()));
  };
  send("1,10,20\n2,11,21");
  send("3,12,2x");
  send("4,-13,23\n");
  ASSERT_TRUE(WaitFor([&] { return reader.stats().parse.good == 3; }));
  reader.Stop();
  EXPECT_EQ(reader.stats().parse.malformed, 1);
  const std::vector<WheelOdometrySample> samples = TakeAll(&reader);
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_EQ(samples[1].right_ticks, 21);
  EXPECT_EQ(samples[2].left_ticks, -13);
}

TEST(UdpOdometry, APortInUseIsReported) {
  const int port = FreeUdpPort();
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  EXPECT_THROW(OdometryReader(live::ParseOdometrySpec("udp:127.0.0.1:" + std::to_string(port)),
                              &SteadyNowNs),
               Error);
  ::close(fd);
}

cv::Mat Gray(int value) { return cv::Mat(4, 4, CV_8UC1, cv::Scalar(value)); }
int ValueOf(const cv::Mat& m) { return m.at<uint8_t>(0, 0); }

TEST(StereoPairer, PairsByTimeWithinTheSkew) {
  StereoPairer pairer(5'000'000);  // 5 ms
  RawPair pair;
  EXPECT_FALSE(pairer.Push(0, 100'000'000, Gray(1), &pair));
  ASSERT_TRUE(pairer.Push(1, 103'000'000, Gray(2), &pair));  // 3 ms apart
  EXPECT_EQ(pair.t_ns, 100'000'000);                         // the left stamp
  EXPECT_EQ(ValueOf(pair.left), 1);
  EXPECT_EQ(ValueOf(pair.right), 2);
  // The right camera lags by 20 ms for a while: nothing pairs...
  EXPECT_FALSE(pairer.Push(0, 133'000'000, Gray(3), &pair));
  EXPECT_FALSE(pairer.Push(0, 166'000'000, Gray(4), &pair));
  EXPECT_FALSE(pairer.Push(1, 153'000'000, Gray(5), &pair));  // 13 ms from both lefts
  // ...until a right image comes close to the newest left: the older left is discarded, the
  // right image at 153 ms too (older than the pair).
  ASSERT_TRUE(pairer.Push(1, 168'000'000, Gray(6), &pair));
  EXPECT_EQ(ValueOf(pair.left), 4);
  EXPECT_EQ(ValueOf(pair.right), 6);
  EXPECT_EQ(pairer.unpaired(), 2);
  // A right image first, then its left: the right side waits.
  EXPECT_FALSE(pairer.Push(1, 200'000'000, Gray(7), &pair));
  ASSERT_TRUE(pairer.Push(0, 201'000'000, Gray(8), &pair));
  EXPECT_EQ(pair.t_ns, 201'000'000);
  EXPECT_EQ(ValueOf(pair.right), 7);
}

TEST(StereoPairer, BoundsItsBuffers) {
  StereoPairer pairer(1'000'000, 4);
  RawPair pair;
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(pairer.Push(0, i * 100'000'000LL, Gray(i), &pair));
  EXPECT_EQ(pairer.unpaired(), 6);  // only the newest 4 are kept
}

TEST(CameraSpec, ParsesBothFormsAndRefusesOthers) {
  const CameraSpec two = ParseCameraSpec("left=/dev/video0,right=/dev/video1");
  EXPECT_FALSE(two.side_by_side);
  EXPECT_EQ(two.left, "/dev/video0");
  EXPECT_EQ(two.right, "/dev/video1");
  const CameraSpec sbs = ParseCameraSpec("sbs=rtsp://cam/stream");
  EXPECT_TRUE(sbs.side_by_side);
  EXPECT_EQ(sbs.left, "rtsp://cam/stream");
  for (const char* bad :
       {"", "left=a", "left=a,right=b,sbs=c", "middle=x", "left=,right=b", "left=a,left=b"}) {
    EXPECT_THROW(ParseCameraSpec(bad), Error) << bad;
  }
  EXPECT_TRUE(IsLiveStream("/dev/video0"));
  EXPECT_TRUE(IsLiveStream("2"));
  EXPECT_TRUE(IsLiveStream("rtsp://host/x"));
  EXPECT_FALSE(IsLiveStream("frames/left_%06d.png"));
  EXPECT_FALSE(IsLiveStream("run.avi"));
}

// N frames whose gray level encodes their number (left: 10 * i, right: 10 * i + 5).
void WriteNumberedSequence(const std::string& dir, int n) {
  std::filesystem::create_directories(dir);
  for (int i = 0; i < n; ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "/left_%06d.png", i);
    cv::imwrite(dir + name, cv::Mat(24, 32, CV_8UC1, cv::Scalar(10 * i)));
    std::snprintf(name, sizeof(name), "/right_%06d.png", i);
    cv::imwrite(dir + name, cv::Mat(24, 32, CV_8UC1, cv::Scalar(10 * i + 5)));
  }
}

CaptureOptions FileOptions(const std::string& dir, bool realtime, double fps) {
  CaptureOptions o;
  o.camera = ParseCameraSpec("left=" + dir + "/left_%06d.png,right=" + dir + "/right_%06d.png");
  o.realtime = realtime;
  o.fps = fps;
  o.now_ns = &SteadyNowNs;
  return o;
}

TEST(StereoCapture, ReplayDeliversEveryFrameInOrderToASlowConsumer) {
  const std::string dir = live_test::ScratchDir("capture_replay");
  WriteNumberedSequence(dir, 12);
  StereoCapture capture(FileOptions(dir, /*realtime=*/false, 1000));
  std::vector<int> seen;
  int64_t last_t = -1;
  RawPair pair;
  while (true) {
    const StereoCapture::Result r = capture.Take(2000, &pair);
    if (r != StereoCapture::Result::kPair) {
      EXPECT_EQ(r, StereoCapture::Result::kEnd);
      break;
    }
    ASSERT_EQ(pair.left.channels(), 3);  // VideoCapture decodes to BGR
    EXPECT_EQ(pair.right.at<cv::Vec3b>(0, 0)[1], pair.left.at<cv::Vec3b>(0, 0)[1] + 5);
    EXPECT_GT(pair.t_ns, last_t);
    last_t = pair.t_ns;
    seen.push_back(pair.left.at<cv::Vec3b>(0, 0)[0] / 10);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // slower than 1000 fps
  }
  ASSERT_EQ(seen.size(), 12u);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(seen[i], i);
  const CaptureStats s = capture.stats();
  EXPECT_EQ(s.dropped, 0);
  EXPECT_EQ(s.delivered, 12);
}

TEST(StereoCapture, RealtimeFilesDropOlderPairsForTheNewest) {
  const std::string dir = live_test::ScratchDir("capture_realtime");
  WriteNumberedSequence(dir, 20);
  // 500 fps against a consumer that takes 40 ms per pair: most pairs are overwritten.
  StereoCapture capture(FileOptions(dir, /*realtime=*/true, 500));
  std::vector<int64_t> sequence;
  RawPair pair;
  while (capture.Take(2000, &pair) == StereoCapture::Result::kPair) {
    sequence.push_back(pair.sequence);
    EXPECT_EQ(pair.left.at<cv::Vec3b>(0, 0)[0], 10 * pair.sequence);  // the pair's own images
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
  }
  const CaptureStats s = capture.stats();
  EXPECT_EQ(s.captured, 20);
  EXPECT_EQ(s.delivered + s.dropped, 20);
  EXPECT_GT(s.dropped, 0);
  ASSERT_FALSE(sequence.empty());
  EXPECT_EQ(sequence.back(), 19);  // the last pair is never dropped: nothing newer replaces it
  for (size_t i = 1; i < sequence.size(); ++i) EXPECT_GT(sequence[i], sequence[i - 1]);
}

TEST(StereoCapture, ReadsAnMjpgVideo) {
  const std::string dir = live_test::ScratchDir("capture_video");
  for (const char* side : {"left", "right"}) {
    cv::VideoWriter writer(dir + "/" + side + ".avi", cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                           25, cv::Size(64, 48), /*isColor=*/false);
    ASSERT_TRUE(writer.isOpened()) << "OpenCV cannot write MJPG .avi here";
    for (int i = 0; i < 8; ++i) {
      writer.write(cv::Mat(48, 64, CV_8UC1, cv::Scalar(20 * i + (side[0] == 'r' ? 7 : 0))));
    }
  }
  CaptureOptions o;
  o.camera = ParseCameraSpec("left=" + dir + "/left.avi,right=" + dir + "/right.avi");
  o.realtime = false;
  o.now_ns = &SteadyNowNs;
  StereoCapture capture(o);
  EXPECT_DOUBLE_EQ(capture.pacing_fps(), 25.0);  // the file's rate
  int n = 0;
  RawPair pair;
  while (capture.Take(2000, &pair) == StereoCapture::Result::kPair) {
    cv::Mat gray;
    cv::cvtColor(pair.left, gray, cv::COLOR_BGR2GRAY);
    EXPECT_NEAR(gray.at<uint8_t>(24, 32), 20 * n, 3) << "frame " << n;  // MJPG is lossy
    cv::cvtColor(pair.right, gray, cv::COLOR_BGR2GRAY);
    EXPECT_NEAR(gray.at<uint8_t>(24, 32), 20 * n + 7, 3) << "frame " << n;
    ++n;
  }
  EXPECT_EQ(n, 8);
}

TEST(StereoCapture, AStreamThatDoesNotOpenIsNamed) {
  CaptureOptions o;
  o.camera = ParseCameraSpec("left=/nonexistent/l_%06d.png,right=/nonexistent/r_%06d.png");
  o.now_ns = &SteadyNowNs;
  try {
    StereoCapture capture(o);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/l_%06d.png"), std::string::npos);
  }
}

}  // namespace
}  // namespace live
}  // namespace stereobench
