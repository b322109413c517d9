#include "odometry_reader.h"

#include "stereobench/error.h"

#include <arpa/inet.h>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <limits>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

namespace stereobench {
namespace live {
namespace {

speed_t BaudConstant(int baud) {
  switch (baud) {
    case 1200:
      return B1200;
    case 2400:
      return B2400;
    case 4800:
      return B4800;
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    case 576000:
      return B576000;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 1152000:
      return B1152000;
    case 1500000:
      return B1500000;
    case 2000000:
      return B2000000;
    case 2500000:
      return B2500000;
    case 3000000:
      return B3000000;
    case 3500000:
      return B3500000;
    case 4000000:
      return B4000000;
    default:
      return B0;
  }
}

int OpenSerial(const live::OdometrySpec& spec) {
  const std::string where = "odometry serial port " + spec.device;
  const int fd = ::open(spec.device.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    throw Error(ErrorCode::kInput, where + ": cannot open: " + std::strerror(errno) +
                                       " (is the robot connected, and are you in group dialout?)");
  }
  termios tio;
  if (::tcgetattr(fd, &tio) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw Error(ErrorCode::kInput, where + ": not a terminal device (tcgetattr: " + why + ")");
  }
  // Raw 8N1, no flow control, no echo, no line editing: the bytes exactly as the robot sends them.
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~(CSTOPB | CRTSCTS);
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  const speed_t speed = BaudConstant(spec.baud);
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw Error(ErrorCode::kInput,
                where + ": cannot set raw mode at " + std::to_string(spec.baud) + " baud: " + why);
  }
  // Bytes queued before the run would get the stamp of their reading, not of their sending.
  ::tcflush(fd, TCIFLUSH);
  return fd;
}

int OpenUdp(const live::OdometrySpec& spec) {
  const std::string where = "odometry udp " + spec.address + ":" + std::to_string(spec.port);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(spec.port));
  if (::inet_pton(AF_INET, spec.address.c_str(), &addr.sin_addr) != 1) {
    throw Error(ErrorCode::kConfig, where +
                                        ": expected a dotted IPv4 address to bind, e.g. "
                                        "0.0.0.0 or 127.0.0.1");
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) throw Error(ErrorCode::kIo, where + ": socket: " + std::strerror(errno));
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw Error(ErrorCode::kInput, where + ": cannot bind: " + why);
  }
  return fd;
}

}  // namespace

OdometryReader::OdometryReader(const live::OdometrySpec& spec, int64_t (*now_ns)())
    : spec_(spec),
      now_ns_(now_ns),
      parser_(spec.protocol, spec.counter_bits),
      left_unwrap_(spec.counter_bits),
      right_unwrap_(spec.counter_bits) {
  if (spec.transport == live::OdometryTransport::kNone) {
    throw Error(ErrorCode::kInternal, "OdometryReader: no odometry transport");
  }
  fd_ = spec.transport == live::OdometryTransport::kSerial ? OpenSerial(spec) : OpenUdp(spec);
  if (::pipe2(wake_, O_CLOEXEC | O_NONBLOCK) != 0) {
    ::close(fd_);
    throw Error(ErrorCode::kIo, std::string("odometry: pipe: ") + std::strerror(errno));
  }
  thread_ = std::thread(&OdometryReader::Loop, this);
}

OdometryReader::~OdometryReader() { Stop(); }

void OdometryReader::Stop() {
  if (thread_.joinable()) {
    stop_ = true;
    const char byte = 1;
    if (::write(wake_[1], &byte, 1) < 0) {
      // The pipe is non-blocking and empty: a failed write only means poll's timeout ends it.
    }
    thread_.join();
  }
  for (int* fd : {&fd_, &wake_[0], &wake_[1]}) {
    if (*fd >= 0) ::close(*fd);
    *fd = -1;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  parser_.Finish();  // a packet cut short by the end of the run is counted as truncated
}

void OdometryReader::Loop() {
  const bool datagrams = spec_.transport == live::OdometryTransport::kUdp;
  std::vector<uint8_t> buffer(datagrams ? 65536 : 4096);
  while (!stop_) {
    pollfd fds[2] = {{fd_, POLLIN, 0}, {wake_[0], POLLIN, 0}};
    const int ready = ::poll(fds, 2, 200);
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      failure_ = std::string("poll: ") + std::strerror(errno);
      return;
    }
    if (fds[1].revents != 0) return;
    if (fds[0].revents == 0) continue;
    const ssize_t n = datagrams ? ::recv(fd_, buffer.data(), buffer.size(), 0)
                                : ::read(fd_, buffer.data(), buffer.size());
    if (n > 0) {
      Consume(buffer.data(), static_cast<size_t>(n), datagrams);
    } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      continue;
    } else {
      // EOF or EIO: the port went away (USB adapter unplugged, pty master closed).
      std::lock_guard<std::mutex> lock(mutex_);
      failure_ = n == 0 ? "the port was closed" : std::string("read: ") + std::strerror(errno);
      return;
    }
  }
}

void OdometryReader::Consume(const uint8_t* data, size_t size, bool datagram) {
  std::lock_guard<std::mutex> lock(mutex_);
  // The stamp is taken under the lock that publishes the samples (see the class comment).
  const int64_t now = now_ns_();
  packets_.clear();
  parser_.Feed(data, size, &packets_);
  if (datagram) {
    // A datagram holds whole packets; a line protocol datagram may omit the final newline.
    if (spec_.protocol == live::OdometryProtocol::kLine && size > 0 && data[size - 1] != '\n') {
      const uint8_t newline = '\n';
      parser_.Feed(&newline, 1, &packets_);
    }
    parser_.Finish();
  }
  for (const live::OdometryPacket& p : packets_) {
    // Unwrap every good packet, even one dropped below, so the counters stay continuous.
    WheelOdometrySample s;
    s.left_ticks = left_unwrap_.Unwrap(p.left_raw);
    s.right_ticks = right_unwrap_.Unwrap(p.right_raw);
    if (spec_.clock == live::OdometryClock::kHost) {
      s.t_ns = any_ ? std::max(now, last_t_ns_ + 1) : now;
    } else {
      if (p.t_us > static_cast<uint64_t>(std::numeric_limits<int64_t>::max() / 1000) ||
          (any_ && static_cast<int64_t>(p.t_us) * 1000 <= last_t_ns_)) {
        ++stats_.non_monotonic;
        continue;
      }
      s.t_ns = static_cast<int64_t>(p.t_us) * 1000;
    }
    any_ = true;
    last_t_ns_ = s.t_ns;
    ++received_;
    pending_.push_back(s);
  }
}

void OdometryReader::TakeUpTo(int64_t after_t_ns, int64_t upto_t_ns, bool first_frame,
                              std::vector<WheelOdometrySample>* out) {
  std::lock_guard<std::mutex> lock(mutex_);
  while (!pending_.empty() && pending_.front().t_ns <= upto_t_ns) {
    if (!first_frame && pending_.front().t_ns <= after_t_ns) {
      ++stats_.late;
    } else {
      out->push_back(pending_.front());
      ++stats_.delivered;
    }
    pending_.pop_front();
  }
}

void OdometryReader::TakeAll(std::vector<WheelOdometrySample>* out) {
  std::lock_guard<std::mutex> lock(mutex_);
  out->insert(out->end(), pending_.begin(), pending_.end());
  pending_.clear();
}

OdometryStats OdometryReader::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  OdometryStats s = stats_;
  s.parse = parser_.stats();
  return s;
}

int64_t OdometryReader::received() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return received_;
}

std::string OdometryReader::failure() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return failure_;
}

}  // namespace live
}  // namespace stereobench
