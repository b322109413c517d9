// Wheel-encoder input of the `live` source: a serial port (termios, raw mode) or a UDP socket read
// on its own thread, decoded with the parsers of stereobench/datasets/odometry_protocol.h,
// unwrapped into cumulative ticks and time-stamped, then handed out per frame.
#ifndef STEREOBENCH_PLUGINS_SOURCES_LIVE_ODOMETRY_READER_H_
#define STEREOBENCH_PLUGINS_SOURCES_LIVE_ODOMETRY_READER_H_

#include "odometry_protocol.h"
#include "stereobench/types.h"

#include <atomic>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace stereobench {
namespace live {

struct OdometryStats {
  live::OdometryParseStats parse;  // good and rejected packets
  int64_t non_monotonic = 0;       // clock=device: a stamp not after the previous one (dropped)
  int64_t late = 0;                // a stamp not after the frame already delivered (dropped)
  int64_t delivered = 0;           // samples handed out with frames
  // Packets dropped for any reason.
  int64_t dropped() const { return parse.dropped() + non_monotonic + late; }
};

// Opens the port or socket at construction (throws Error(kInput) naming it and the reason) and
// reads it on a thread until Stop().
//
// Time stamps: with clock=host (default) a sample gets the host clock (`now_ns`) read when its
// bytes came in, taken under the same lock that publishes it, so a frame stamped later by the same
// clock always finds every sample stamped before it. With clock=device, t_ns = t_us * 1000.
class OdometryReader {
 public:
  OdometryReader(const live::OdometrySpec& spec, int64_t (*now_ns)());
  ~OdometryReader();
  OdometryReader(const OdometryReader&) = delete;
  OdometryReader& operator=(const OdometryReader&) = delete;

  // Moves into `out` the samples with after_t_ns < t_ns <= upto_t_ns, in order; samples at or
  // before after_t_ns (possible only with device stamps) are dropped as late. With
  // first_frame = true every sample up to upto_t_ns is taken (SourceFrame's rule).
  void TakeUpTo(int64_t after_t_ns, int64_t upto_t_ns, bool first_frame,
                std::vector<WheelOdometrySample>* out);
  // Moves every pending sample into `out` (at the end of a run).
  void TakeAll(std::vector<WheelOdometrySample>* out);
  void Stop();

  OdometryStats stats() const;
  // Total samples received (delivered or pending).
  int64_t received() const;
  // Error text when the port failed while running (empty otherwise).
  std::string failure() const;
  const live::OdometrySpec& spec() const { return spec_; }

 private:
  void Loop();
  void Consume(const uint8_t* data, size_t size, bool datagram);

  live::OdometrySpec spec_;
  int64_t (*now_ns_)();
  int fd_ = -1;
  int wake_[2] = {-1, -1};  // Stop() writes to wake_[1] to end poll()
  std::thread thread_;
  std::atomic<bool> stop_{false};

  mutable std::mutex mutex_;
  live::OdometryParser parser_;
  live::TickUnwrapper left_unwrap_;
  live::TickUnwrapper right_unwrap_;
  std::vector<live::OdometryPacket> packets_;  // scratch of Consume
  std::deque<WheelOdometrySample> pending_;
  bool any_ = false;
  int64_t last_t_ns_ = 0;
  int64_t received_ = 0;
  OdometryStats stats_;
  std::string failure_;
};

}  // namespace live
}  // namespace stereobench

#endif  // STEREOBENCH_PLUGINS_SOURCES_LIVE_ODOMETRY_READER_H_
