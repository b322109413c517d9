// Helpers of the live-source tests: scratch folders in the build tree, synthetic sequences, a
// pseudo-terminal pair standing in for a serial port, and an encoder feeder that replays a
// sequence's odometry.csv into it in real time.
#ifndef STEREOBENCH_TESTS_LIVE_LIVE_TEST_SUPPORT_H_
#define STEREOBENCH_TESTS_LIVE_LIVE_TEST_SUPPORT_H_

#include "odometry_protocol.h"
#include "stereobench/datasets/native_format.h"
#include "stereobench/datasets/synthetic.h"
#include "stereobench/host_services.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <pty.h>
#include <sstream>
#include <string>
#include <termios.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace stereobench {
namespace live_test {

inline std::string BuildDir() {
  const char* env = std::getenv("STEREOBENCH_BUILD_DIR");
  return env != nullptr && env[0] != '\0' ? env : STEREOBENCH_TEST_BUILD_DIR;
}

// An empty folder build/tests/live_out/NAME.
inline std::string ScratchDir(const std::string& name) {
  const std::string dir = BuildDir() + "/tests/live_out/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A small `straight` sequence from the synthetic generator (camera at `fps`, encoders at 50 Hz).
inline std::string SynthSequence(const std::string& dir, int frames, int width = 160,
                                 int height = 120, double fps = 10.0) {
  datasets::SyntheticOptions options = datasets::ScenarioDefaults("straight", 1);
  datasets::SetSyntheticOption("frames", std::to_string(frames), &options);
  datasets::SetSyntheticOption("width", std::to_string(width), &options);
  datasets::SetSyntheticOption("height", std::to_string(height), &options);
  datasets::SetSyntheticOption("fps", std::to_string(fps), &options);
  std::filesystem::remove_all(dir);
  datasets::GenerateSequence(options, dir);
  return dir;
}

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline bool WaitFor(const std::function<bool()>& done, double timeout_s = 5.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

// A pseudo-terminal pair: write to master(), open slave_path() as the serial port. The slave end
// stays open here too, so the port does not hang up between openings.
class PtyPair {
 public:
  PtyPair() {
    char name[256] = {};
    if (::openpty(&master_, &slave_, name, nullptr, nullptr) != 0) {
      ADD_FAILURE() << "openpty failed";
      return;
    }
    slave_path_ = name;
    termios tio;
    ::tcgetattr(slave_, &tio);
    ::cfmakeraw(&tio);
    ::tcsetattr(slave_, TCSANOW, &tio);
  }
  ~PtyPair() {
    CloseMaster();
    if (slave_ >= 0) ::close(slave_);
  }
  int master() const { return master_; }
  const std::string& slave_path() const { return slave_path_; }
  void Write(const std::string& bytes) const { Write(bytes.data(), bytes.size()); }
  void Write(const std::vector<uint8_t>& bytes) const { Write(bytes.data(), bytes.size()); }
  void Write(const void* data, size_t size) const {
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
      const ssize_t n = ::write(master_, p, size);
      if (n <= 0) {
        ADD_FAILURE() << "write to pty failed";
        return;
      }
      p += n;
      size -= static_cast<size_t>(n);
    }
  }
  void CloseMaster() {
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
};

// Replays odometry.csv of a sequence into a pty in real time (sample k at start + t_k), in the
// line or binary protocol, on its own thread, starting `delay_s` after construction.
class OdometryFeeder {
 public:
  OdometryFeeder(const PtyPair& pty, const std::string& sequence_dir,
                 live::OdometryProtocol protocol, double delay_s)
      : pty_(pty) {
    const datasets::NativeReader reader(sequence_dir);
    samples_ = reader.odometry();
    thread_ = std::thread([this, protocol, delay_s] {
      const auto start = std::chrono::steady_clock::now() + std::chrono::duration<double>(delay_s);
      for (const WheelOdometrySample& s : samples_) {
        std::this_thread::sleep_until(start + std::chrono::nanoseconds(s.t_ns));
        if (stop_) return;
        const live::OdometryPacket p{static_cast<uint64_t>(s.t_ns / 1000), s.left_ticks,
                                     s.right_ticks};
        if (protocol == live::OdometryProtocol::kLine) {
          pty_.Write(live::EncodeLinePacket(p));
        } else {
          pty_.Write(live::EncodeBinaryPacket(p));
        }
        ++sent_;
      }
    });
  }
  ~OdometryFeeder() { Join(); }
  void Stop() { stop_ = true; }
  void Join() {
    if (thread_.joinable()) thread_.join();
  }
  int sent() const { return sent_; }

 private:
  const PtyPair& pty_;
  std::vector<WheelOdometrySample> samples_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<int> sent_{0};
};

}  // namespace live_test
}  // namespace stereobench

#endif  // STEREOBENCH_TESTS_LIVE_LIVE_TEST_SUPPORT_H_
