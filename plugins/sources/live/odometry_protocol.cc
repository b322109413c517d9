#include "odometry_protocol.h"

#include "stereobench/error.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <limits>

namespace stereobench {
namespace live {
namespace {

uint64_t LoadLe(const uint8_t* p, int bytes) {
  uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

void StoreLe(uint64_t v, int bytes, std::vector<uint8_t>* out) {
  for (int i = 0; i < bytes; ++i) out->push_back(static_cast<uint8_t>(v >> (8 * i)));
}

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

// Parses [blanks][sign]digits[blanks] of data[begin, end) into an int64 without overflow.
bool ParseField(const char* data, size_t begin, size_t end, bool allow_sign, int64_t min_value,
                int64_t max_value, int64_t* out) {
  while (begin < end && IsBlank(data[begin])) ++begin;
  while (end > begin && IsBlank(data[end - 1])) --end;
  bool negative = false;
  if (begin < end && allow_sign && (data[begin] == '-' || data[begin] == '+')) {
    negative = data[begin] == '-';
    ++begin;
  }
  if (begin == end) return false;
  // Accumulate the magnitude in unsigned 64 bits: it covers every accepted range.
  uint64_t magnitude = 0;
  for (size_t i = begin; i < end; ++i) {
    if (data[i] < '0' || data[i] > '9') return false;
    const uint64_t digit = static_cast<uint64_t>(data[i] - '0');
    if (magnitude > (std::numeric_limits<uint64_t>::max() - digit) / 10) return false;
    magnitude = magnitude * 10 + digit;
  }
  if (negative) {
    if (magnitude > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()) + 1) return false;
    const int64_t v = magnitude == 0 ? 0 : -static_cast<int64_t>(magnitude - 1) - 1;
    if (v < min_value) return false;
    *out = v;
  } else {
    if (magnitude > static_cast<uint64_t>(max_value)) return false;
    if (static_cast<int64_t>(magnitude) < min_value) return false;  // "0" for a port in [1, ...]
    *out = static_cast<int64_t>(magnitude);
  }
  return true;
}

std::vector<std::string> SplitAny(const std::string& text, const char* separators) {
  std::vector<std::string> items;
  size_t begin = 0;
  while (true) {
    const size_t end = text.find_first_of(separators, begin);
    items.push_back(text.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  return items;
}

bool ParseInt(const std::string& text, int64_t min_value, int64_t max_value, int64_t* out) {
  return ParseField(text.data(), 0, text.size(), true, min_value, max_value, out);
}

}  // namespace

OdometryParseStats& OdometryParseStats::operator+=(const OdometryParseStats& o) {
  good += o.good;
  malformed += o.malformed;
  overlong += o.overlong;
  bad_checksum += o.bad_checksum;
  bad_length += o.bad_length;
  truncated += o.truncated;
  skipped_bytes += o.skipped_bytes;
  return *this;
}

uint16_t Crc16CcittFalse(const uint8_t* data, size_t size, uint16_t crc) {
  for (size_t i = 0; i < size; ++i) {
    crc ^= static_cast<uint16_t>(data[i]) << 8;
    for (int b = 0; b < 8; ++b) {
      crc = (crc & 0x8000) ? static_cast<uint16_t>((crc << 1) ^ 0x1021)
                           : static_cast<uint16_t>(crc << 1);
    }
  }
  return crc;
}

std::string EncodeLinePacket(const OdometryPacket& p) {
  return std::to_string(p.t_us) + "," + std::to_string(p.left_raw) + "," +
         std::to_string(p.right_raw) + "\n";
}

std::vector<uint8_t> EncodeBinaryPacket(const OdometryPacket& p) {
  std::vector<uint8_t> out = {kSync1, kSync2, kBinaryPayloadBytes};
  StoreLe(p.t_us, 8, &out);
  StoreLe(static_cast<uint32_t>(static_cast<int32_t>(p.left_raw)), 4, &out);
  StoreLe(static_cast<uint32_t>(static_cast<int32_t>(p.right_raw)), 4, &out);
  const uint16_t crc = Crc16CcittFalse(out.data() + 2, 1 + kBinaryPayloadBytes);
  StoreLe(crc, 2, &out);
  return out;
}

bool ParseOdometryLine(const char* data, size_t size, int64_t min_ticks, int64_t max_ticks,
                       OdometryPacket* out) {
  const char* first = static_cast<const char*>(std::memchr(data, ',', size));
  if (first == nullptr) return false;
  const size_t c1 = static_cast<size_t>(first - data);
  const char* second = static_cast<const char*>(std::memchr(first + 1, ',', size - c1 - 1));
  if (second == nullptr) return false;
  const size_t c2 = static_cast<size_t>(second - data);
  int64_t t_us = 0, left = 0, right = 0;
  if (!ParseField(data, 0, c1, false, 0, std::numeric_limits<int64_t>::max(), &t_us) ||
      !ParseField(data, c1 + 1, c2, true, min_ticks, max_ticks, &left) ||
      !ParseField(data, c2 + 1, size, true, min_ticks, max_ticks, &right)) {
    return false;  // a third comma lands in the last field and fails there
  }
  out->t_us = static_cast<uint64_t>(t_us);
  out->left_raw = left;
  out->right_raw = right;
  return true;
}

OdometryParser::OdometryParser(OdometryProtocol protocol, int counter_bits) : protocol_(protocol) {
  if (counter_bits >= 64) {
    min_ticks_ = std::numeric_limits<int64_t>::min();
    max_ticks_ = std::numeric_limits<int64_t>::max();
  } else {
    const int bits = std::max(counter_bits, 2);
    min_ticks_ = -(int64_t{1} << (bits - 1));
    max_ticks_ = (int64_t{1} << bits) - 1;
  }
}

void OdometryParser::Feed(const uint8_t* data, size_t size, std::vector<OdometryPacket>* out) {
  if (protocol_ == OdometryProtocol::kLine) {
    FeedLine(data, size, out);
  } else {
    FeedBinary(data, size, out);
  }
}

void OdometryParser::EndLine(std::vector<OdometryPacket>* out) {
  if (!line_.empty() && line_.back() == '\r') line_.pop_back();
  size_t begin = 0;
  while (begin < line_.size() && IsBlank(line_[begin])) ++begin;
  if (begin == line_.size() || line_[begin] == '#') {
    line_.clear();
    return;
  }
  OdometryPacket p;
  if (ParseOdometryLine(line_.data(), line_.size(), min_ticks_, max_ticks_, &p)) {
    out->push_back(p);
    ++stats_.good;
  } else {
    ++stats_.malformed;
  }
  line_.clear();
}

void OdometryParser::FeedLine(const uint8_t* data, size_t size, std::vector<OdometryPacket>* out) {
  for (size_t i = 0; i < size; ++i) {
    const char c = static_cast<char>(data[i]);
    if (c == '\n') {
      if (discarding_) {
        discarding_ = false;
      } else {
        EndLine(out);
      }
      continue;
    }
    if (discarding_) continue;
    if (line_.size() >= kMaxLineBytes) {
      // Garbage without newlines (a binary stream on a line port, line noise): drop it in one
      // piece instead of growing without bound.
      ++stats_.overlong;
      line_.clear();
      discarding_ = true;
      continue;
    }
    line_.push_back(c);
  }
}

void OdometryParser::FeedBinary(const uint8_t* data, size_t size,
                                std::vector<OdometryPacket>* out) {
  buffer_.insert(buffer_.end(), data, data + size);
  const uint8_t* b = buffer_.data();
  const size_t n = buffer_.size();
  size_t i = 0;
  while (i < n) {
    if (b[i] != kSync1) {
      ++stats_.skipped_bytes;
      ++i;
      continue;
    }
    if (i + 1 >= n) break;
    if (b[i + 1] != kSync2) {
      ++stats_.skipped_bytes;
      ++i;
      continue;
    }
    if (i + 2 >= n) break;
    if (b[i + 2] != kBinaryPayloadBytes) {
      // Skip only the first sync byte: the real next packet may start inside this one.
      ++stats_.bad_length;
      ++i;
      continue;
    }
    if (i + kBinaryPacketBytes > n) break;
    const uint16_t crc = Crc16CcittFalse(b + i + 2, 1 + kBinaryPayloadBytes);
    if (crc != static_cast<uint16_t>(LoadLe(b + i + 19, 2))) {
      ++stats_.bad_checksum;
      ++i;
      continue;
    }
    OdometryPacket p;
    p.t_us = LoadLe(b + i + 3, 8);
    p.left_raw = static_cast<int32_t>(static_cast<uint32_t>(LoadLe(b + i + 11, 4)));
    p.right_raw = static_cast<int32_t>(static_cast<uint32_t>(LoadLe(b + i + 15, 4)));
    out->push_back(p);
    ++stats_.good;
    i += kBinaryPacketBytes;
  }
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(i));
}

void OdometryParser::Finish() {
  if (protocol_ == OdometryProtocol::kLine) {
    if (!line_.empty() && !discarding_) ++stats_.truncated;
    line_.clear();
    discarding_ = false;
  } else {
    // What is left starts with a sync byte (the loop stops only there): a packet cut short.
    if (!buffer_.empty()) ++stats_.truncated;
    buffer_.clear();
  }
}

TickUnwrapper::TickUnwrapper(int bits)
    : bits_(bits), mask_(bits >= 64 ? ~uint64_t{0} : (uint64_t{1} << bits) - 1) {}

int64_t TickUnwrapper::Unwrap(int64_t raw) {
  const uint64_t value = static_cast<uint64_t>(raw) & mask_;
  if (!started_) {
    started_ = true;
    last_raw_ = value;
    // Sign-extend: a counter that starts just below its wrap point counts from a small negative.
    if (bits_ < 64 && (value >> (bits_ - 1)) != 0) {
      cumulative_ = static_cast<int64_t>(value | ~mask_);
    } else {
      cumulative_ = static_cast<int64_t>(value);
    }
    return cumulative_;
  }
  uint64_t step = (value - last_raw_) & mask_;
  last_raw_ = value;
  if (bits_ < 64 && (step >> (bits_ - 1)) != 0) step |= ~mask_;  // negative step
  cumulative_ = static_cast<int64_t>(static_cast<uint64_t>(cumulative_) + step);
  return cumulative_;
}

std::vector<int> SupportedBaudRates() {
  return {1200,    2400,    4800,    9600,    19200,   38400,   57600,
          115200,  230400,  460800,  500000,  576000,  921600,  1000000,
          1152000, 1500000, 2000000, 2500000, 3000000, 3500000, 4000000};
}

OdometrySpec ParseOdometrySpec(const std::string& text) {
  const std::string where = "odometry '" + text + "'";
  OdometrySpec spec;
  if (text.empty() || text == "none") return spec;
  const size_t colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  if (colon == std::string::npos || (kind != "serial" && kind != "udp")) {
    throw Error(ErrorCode::kConfig,
                where +
                    ": expected serial:/dev/ttyX[?key=value&...], udp:ADDRESS:PORT[?...] or "
                    "none");
  }
  const size_t query_start = text.find('?', colon);
  const std::string address = text.substr(
      colon + 1, query_start == std::string::npos ? std::string::npos : query_start - colon - 1);
  const std::string query =
      query_start == std::string::npos ? std::string() : text.substr(query_start + 1);

  std::vector<std::string> problems;
  if (kind == "serial") {
    spec.transport = OdometryTransport::kSerial;
    spec.device = address;
    if (address.empty()) problems.push_back("expected a tty path after 'serial:'");
  } else {
    spec.transport = OdometryTransport::kUdp;
    const size_t port_colon = address.rfind(':');
    int64_t port = 0;
    if (port_colon == std::string::npos ||
        !ParseInt(address.substr(port_colon + 1), 1, 65535, &port) || port_colon == 0) {
      problems.push_back("expected udp:ADDRESS:PORT with PORT in [1, 65535], got '" + address +
                         "'");
    } else {
      spec.address = address.substr(0, port_colon);
      spec.port = static_cast<int>(port);
    }
  }

  std::vector<std::string> seen;
  for (const std::string& item :
       query.empty() ? std::vector<std::string>() : SplitAny(query, "&,")) {
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    if (eq == std::string::npos) {
      problems.push_back("query item '" + item + "': expected key=value");
      continue;
    }
    const std::string key = item.substr(0, eq);
    std::string value = item.substr(eq + 1);
    std::transform(value.begin(), value.end(), value.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) {
      problems.push_back(key + ": given twice");
      continue;
    }
    seen.push_back(key);
    if (key == "protocol") {
      if (value == "line") {
        spec.protocol = OdometryProtocol::kLine;
      } else if (value == "binary") {
        spec.protocol = OdometryProtocol::kBinary;
      } else {
        problems.push_back("protocol: expected one of line, binary, got '" + value + "'");
      }
    } else if (key == "bits") {
      if (value == "16" || value == "32" || value == "64") {
        spec.counter_bits = std::stoi(value);
      } else {
        problems.push_back("bits: expected one of 16, 32, 64, got '" + value + "'");
      }
    } else if (key == "clock") {
      if (value == "host") {
        spec.clock = OdometryClock::kHost;
      } else if (value == "device") {
        spec.clock = OdometryClock::kDevice;
      } else {
        problems.push_back("clock: expected one of host, device, got '" + value + "'");
      }
    } else if (key == "baud" && spec.transport == OdometryTransport::kSerial) {
      int64_t baud = 0;
      const std::vector<int> rates = SupportedBaudRates();
      if (!ParseInt(value, 1, 100000000, &baud) ||
          std::find(rates.begin(), rates.end(), static_cast<int>(baud)) == rates.end()) {
        std::string list;
        for (int r : rates) list += (list.empty() ? "" : ", ") + std::to_string(r);
        problems.push_back("baud: expected one of " + list + ", got '" + value + "'");
      } else {
        spec.baud = static_cast<int>(baud);
      }
    } else {
      problems.push_back(key + ": unknown key (known: protocol, bits, clock" +
                         std::string(spec.transport == OdometryTransport::kSerial ? ", baud" : "") +
                         ")");
    }
  }
  if (!problems.empty()) {
    std::string message = where + ":";
    for (const std::string& p : problems) message += (problems.size() > 1 ? "\n  " : " ") + p;
    throw Error(ErrorCode::kConfig, message);
  }
  return spec;
}

}  // namespace live
}  // namespace stereobench
