// ROS 1 bag format 2.0 (http://wiki.ros.org/Bags/Format/2.0), read by scanning every record
// rather than trusting the index at the end: a bag whose recorder was killed has no index, and
// scanning checks each length against the bytes present.
#include "rosbag_internal.h"
#include "stereobench/datasets/rosbag_file.h"
#include "stereobench/error.h"

#include <bzlib.h>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <lz4.h>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace stereobench {
namespace datasets {
namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr size_t kMagicSize = sizeof(kMagic) - 1;

// Record op codes.
constexpr uint8_t kOpMessageData = 0x02;
constexpr uint8_t kOpBagHeader = 0x03;
constexpr uint8_t kOpChunk = 0x05;
constexpr uint8_t kOpConnection = 0x07;

uint32_t U32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
         static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24;
}

// The bytes of a bag: in memory, or a file read on demand (an image bag is too large to hold).
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  virtual uint64_t size() const = 0;
  // Reads [offset, offset + n) into out; false when the bytes are not there (any more).
  virtual bool ReadAt(uint64_t offset, size_t n, std::vector<uint8_t>* out) const = 0;
};

class MemorySource : public ByteSource {
 public:
  explicit MemorySource(std::vector<uint8_t> bytes) : bytes_(std::move(bytes)) {}
  uint64_t size() const override { return bytes_.size(); }
  bool ReadAt(uint64_t offset, size_t n, std::vector<uint8_t>* out) const override {
    if (offset > bytes_.size() || n > bytes_.size() - offset) return false;
    out->assign(bytes_.begin() + static_cast<std::ptrdiff_t>(offset),
                bytes_.begin() + static_cast<std::ptrdiff_t>(offset + n));
    return true;
  }

 private:
  std::vector<uint8_t> bytes_;
};

class FileSource : public ByteSource {
 public:
  explicit FileSource(const std::string& path) : path_(path) {
    file_ = std::fopen(path.c_str(), "rb");
    if (file_ == nullptr) {
      throw Error(ErrorCode::kInput, path + ": cannot open the bag: " + std::strerror(errno));
    }
    if (std::fseek(file_, 0, SEEK_END) != 0) {
      std::fclose(file_);
      throw Error(ErrorCode::kInput, path + ": cannot seek (not a regular file?)");
    }
    const long end = std::ftell(file_);
    size_ = end < 0 ? 0 : static_cast<uint64_t>(end);
  }
  ~FileSource() override { std::fclose(file_); }
  uint64_t size() const override { return size_; }
  bool ReadAt(uint64_t offset, size_t n, std::vector<uint8_t>* out) const override {
    if (offset > size_ || n > size_ - offset) return false;
    std::lock_guard<std::mutex> lock(mutex_);
    out->resize(n);
    if (std::fseek(file_, static_cast<long>(offset), SEEK_SET) != 0) return false;
    return n == 0 || std::fread(out->data(), 1, n, file_) == n;
  }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  uint64_t size_ = 0;
  mutable std::mutex mutex_;
};

// One record header: "name=value" fields.
using RecordFields = std::map<std::string, std::string>;

// Parses a header block; false with `why` on a malformed one.
bool ParseFields(const uint8_t* p, size_t n, RecordFields* fields, std::string* why) {
  fields->clear();
  size_t at = 0;
  while (at < n) {
    if (n - at < 4) {
      *why = "header field length cut short";
      return false;
    }
    const uint32_t len = U32(p + at);
    at += 4;
    if (len > n - at) {
      *why = "header field of " + std::to_string(len) + " bytes runs past its header";
      return false;
    }
    const char* f = reinterpret_cast<const char*>(p + at);
    const void* eq = std::memchr(f, '=', len);
    if (eq == nullptr) {
      *why = "header field without '='";
      return false;
    }
    const size_t name_len = static_cast<const char*>(eq) - f;
    (*fields)[std::string(f, name_len)] = std::string(f + name_len + 1, len - name_len - 1);
    at += len;
  }
  return true;
}

bool FieldU32(const RecordFields& f, const char* name, uint32_t* v) {
  auto it = f.find(name);
  if (it == f.end() || it->second.size() != 4) return false;
  *v = U32(reinterpret_cast<const uint8_t*>(it->second.data()));
  return true;
}

std::string FieldString(const RecordFields& f, const char* name) {
  auto it = f.find(name);
  return it == f.end() ? std::string() : it->second;
}

// roslz4's stream is the LZ4 frame format (magic 0x184D2204). It is parsed here and its blocks
// decoded with the block API into the chunk's declared size, so no input can grow the output;
// the header and content checksums are not verified (a corrupt block fails to decode, and the
// total must match the declared size).
bool DecompressLz4(const uint8_t* src, size_t n, size_t expected, std::vector<uint8_t>* out,
                   std::string* why) {
  out->assign(expected, 0);
  if (n < 7 || U32(src) != 0x184D2204u) {
    *why = "lz4: no LZ4 frame magic";
    return false;
  }
  const uint8_t flg = src[4];
  if ((flg >> 6) != 1) {
    *why = "lz4: unsupported frame version";
    return false;
  }
  const bool independent = (flg & 0x20) != 0;
  const bool block_checksum = (flg & 0x10) != 0;
  const bool content_size = (flg & 0x08) != 0;
  size_t at = 4 + 2 + (content_size ? 8 : 0) + 1;  // FLG, BD, [size], HC
  if (at > n) {
    *why = "lz4: frame header cut short";
    return false;
  }
  size_t written = 0;
  while (true) {
    if (n - at < 4) {
      *why = "lz4: block size cut short";
      return false;
    }
    const uint32_t word = U32(src + at);
    at += 4;
    if (word == 0) break;  // end mark
    const bool raw = (word & 0x80000000u) != 0;
    const size_t len = word & 0x7FFFFFFFu;
    if (len > n - at) {
      *why = "lz4: block of " + std::to_string(len) + " bytes runs past the chunk";
      return false;
    }
    const size_t room = expected - written;
    if (raw) {
      if (len > room) {
        *why = "lz4: more data than the chunk's declared size";
        return false;
      }
      std::memcpy(out->data() + written, src + at, len);
      written += len;
    } else {
      if (len > static_cast<size_t>(LZ4_MAX_INPUT_SIZE) || room > 0x7FFFFFFFu) {
        *why = "lz4: block too large";
        return false;
      }
      char* dst = reinterpret_cast<char*>(out->data()) + written;
      const char* in = reinterpret_cast<const char*>(src + at);
      int got;
      if (independent || written == 0) {
        got = LZ4_decompress_safe(in, dst, static_cast<int>(len), static_cast<int>(room));
      } else {
        const size_t dict = written < 65536 ? written : 65536;
        got = LZ4_decompress_safe_usingDict(in, dst, static_cast<int>(len), static_cast<int>(room),
                                            dst - dict, static_cast<int>(dict));
      }
      if (got < 0) {
        *why = "lz4: corrupt block";
        return false;
      }
      written += static_cast<size_t>(got);
    }
    at += len + (block_checksum ? 4 : 0);
    if (at > n) {
      *why = "lz4: block checksum cut short";
      return false;
    }
  }
  if (written != expected) {
    *why = "lz4: " + std::to_string(written) + " bytes decompressed, the chunk header says " +
           std::to_string(expected);
    return false;
  }
  return true;
}

bool DecompressBz2(const uint8_t* src, size_t n, size_t expected, std::vector<uint8_t>* out,
                   std::string* why) {
  if (n > 0xFFFFFFFFu || expected > 0xFFFFFFFFu) {
    *why = "bz2: chunk too large";
    return false;
  }
  out->assign(expected + 1, 0);  // one spare byte: a stream longer than declared is found
  unsigned int out_len = static_cast<unsigned int>(expected + 1);
  const int rc = BZ2_bzBuffToBuffDecompress(reinterpret_cast<char*>(out->data()), &out_len,
                                            const_cast<char*>(reinterpret_cast<const char*>(src)),
                                            static_cast<unsigned int>(n), 0, 0);
  if (rc != BZ_OK) {
    *why = rc == BZ_OUTBUFF_FULL ? "bz2: more data than the chunk's declared size"
                                 : "bz2: corrupt data (error " + std::to_string(rc) + ")";
    return false;
  }
  if (out_len != expected) {
    *why = "bz2: " + std::to_string(out_len) + " bytes decompressed, the chunk header says " +
           std::to_string(expected);
    return false;
  }
  out->resize(expected);
  return true;
}

class Ros1Bag : public BagFile {
 public:
  Ros1Bag(std::unique_ptr<ByteSource> source, const std::string& name,
          const BagOpenOptions& options)
      : source_(std::move(source)), options_(options) {
    path_ = name;
    Scan();
  }

  std::string Format() const override { return "ros1"; }

  std::vector<uint8_t> Read(size_t i) const override {
    if (i >= locations_.size()) {
      throw Error(ErrorCode::kInternal, path_ + ": message " + std::to_string(i) + " out of range");
    }
    const Location& loc = locations_[i];
    std::vector<uint8_t> out;
    if (loc.chunk < 0 || chunks_[loc.chunk].compression == "none") {
      const uint64_t base = loc.chunk < 0 ? 0 : chunks_[loc.chunk].data_offset;
      if (!source_->ReadAt(base + loc.offset, loc.length, &out)) {
        throw Error(ErrorCode::kInput, path_ + ": cannot read message at byte " +
                                           std::to_string(base + loc.offset) +
                                           " (the file changed?)");
      }
      return out;
    }
    std::lock_guard<std::mutex> lock(cache_mutex_);
    if (cached_chunk_ != loc.chunk) {
      std::string why;
      if (!LoadChunk(chunks_[loc.chunk], &cached_, &why)) {
        throw Error(ErrorCode::kInput, path_ + ": chunk at byte " +
                                           std::to_string(chunks_[loc.chunk].record_offset) + ": " +
                                           why);
      }
      cached_chunk_ = loc.chunk;
    }
    out.assign(cached_.begin() + static_cast<std::ptrdiff_t>(loc.offset),
               cached_.begin() + static_cast<std::ptrdiff_t>(loc.offset + loc.length));
    return out;
  }

 private:
  struct Chunk {
    uint64_t record_offset = 0;  // of the chunk record, for messages
    uint64_t data_offset = 0;
    uint32_t data_length = 0;
    uint32_t size = 0;  // uncompressed
    std::string compression;
  };
  struct Location {
    int chunk = -1;       // -1: a message outside any chunk (offset is into the file)
    uint64_t offset = 0;  // into the (decompressed) chunk data
    uint32_t length = 0;
  };

  bool LoadChunk(const Chunk& c, std::vector<uint8_t>* out, std::string* why) const {
    std::vector<uint8_t> raw;
    if (!source_->ReadAt(c.data_offset, c.data_length, &raw)) {
      *why = "cannot read the chunk (the file changed?)";
      return false;
    }
    if (c.compression == "none") {
      *out = std::move(raw);
      return true;
    }
    if (static_cast<int64_t>(c.size) > options_.max_chunk_bytes &&
        static_cast<uint64_t>(c.size) > 1000 * static_cast<uint64_t>(c.data_length)) {
      *why = "declared uncompressed size " + std::to_string(c.size) + " bytes for " +
             std::to_string(c.data_length) + " compressed bytes is not credible";
      return false;
    }
    if (c.compression == "lz4") return DecompressLz4(raw.data(), raw.size(), c.size, out, why);
    if (c.compression == "bz2") return DecompressBz2(raw.data(), raw.size(), c.size, out, why);
    *why = "unknown compression '" + internal::Printable(c.compression) +
           "' (expected none, bz2 or lz4)";
    return false;
  }

  // Problem at byte `offset`: refused, or with skip_damaged recorded.
  void Damaged(uint64_t offset, const std::string& what) {
    const std::string message = path_ + ": byte " + std::to_string(offset) + ": " + what;
    if (!options_.skip_damaged) {
      throw Error(ErrorCode::kInput, message + " (on_error=skip reads the rest of the bag)");
    }
    warnings_.push_back(message);
  }

  // One record at `at` of `size` bytes in total; false when it does not fit.
  struct Record {
    RecordFields fields;
    uint64_t data_offset = 0;
    uint32_t data_length = 0;
    uint64_t end = 0;
  };
  bool ParseRecord(const uint8_t* base, uint64_t at, uint64_t size, Record* r,
                   std::string* why) const {
    if (size - at < 4) {
      *why = "record header length cut short";
      return false;
    }
    const uint32_t header_len = U32(base + at);
    if (header_len > size - at - 4) {
      *why = "record header of " + std::to_string(header_len) + " bytes runs past the end";
      return false;
    }
    if (!ParseFields(base + at + 4, header_len, &r->fields, why)) return false;
    const uint64_t len_at = at + 4 + header_len;
    if (size - len_at < 4) {
      *why = "record data length cut short";
      return false;
    }
    r->data_length = U32(base + len_at);
    r->data_offset = len_at + 4;
    if (r->data_length > size - r->data_offset) {
      *why = "record data of " + std::to_string(r->data_length) + " bytes runs past the end";
      return false;
    }
    r->end = r->data_offset + r->data_length;
    return true;
  }

  // A connection record (inside or outside a chunk).
  void AddConnection(const Record& r, const uint8_t* data, uint64_t offset) {
    uint32_t conn = 0;
    if (!FieldU32(r.fields, "conn", &conn)) {
      Damaged(offset, "connection record without a 4-byte 'conn' field");
      return;
    }
    RecordFields info;
    std::string why;
    if (!ParseFields(data, r.data_length, &info, &why)) {
      Damaged(offset, "connection " + std::to_string(conn) + ": " + why);
      return;
    }
    std::string topic = FieldString(r.fields, "topic");
    if (topic.empty()) topic = FieldString(info, "topic");
    const std::string type = FieldString(info, "type");
    if (topic.empty() || type.empty()) {
      Damaged(offset, "connection " + std::to_string(conn) + " without topic or type");
      return;
    }
    int index = FindTopic(topic);
    if (index < 0) {
      BagTopic t;
      t.name = topic;
      t.raw_type = type;
      t.type = NormalizeRosType(type);
      t.encoding = BagEncoding::kRos1;
      topics_.push_back(t);
      index = static_cast<int>(topics_.size()) - 1;
    } else if (topics_[index].raw_type != type) {
      Damaged(offset, "topic " + internal::Printable(topic) + " recorded with two types, " +
                          topics_[index].raw_type + " and " + internal::Printable(type));
      return;
    }
    connections_[conn] = index;
  }

  void AddMessage(const Record& r, int chunk, uint64_t offset_in_chunk, uint64_t where) {
    uint32_t conn = 0;
    auto time = r.fields.find("time");
    if (!FieldU32(r.fields, "conn", &conn) || time == r.fields.end() || time->second.size() != 8) {
      Damaged(where, "message record without 'conn' (4 bytes) and 'time' (8 bytes)");
      return;
    }
    auto it = connections_.find(conn);
    if (it == connections_.end()) {
      Damaged(where, "message of connection " + std::to_string(conn) +
                         ", which no connection record declared before it");
      return;
    }
    const uint8_t* t = reinterpret_cast<const uint8_t*>(time->second.data());
    BagMessageRef ref;
    ref.topic = it->second;
    ref.t_ns = static_cast<int64_t>(U32(t)) * 1000000000 + static_cast<int64_t>(U32(t + 4));
    ref.index_in_topic = topics_[ref.topic].count++;
    messages_.push_back(ref);
    Location loc;
    loc.chunk = chunk;
    loc.offset = offset_in_chunk;
    loc.length = r.data_length;
    locations_.push_back(loc);
  }

  void ScanChunk(int chunk_index) {
    const Chunk& c = chunks_[chunk_index];
    std::vector<uint8_t> data;
    std::string why;
    if (!LoadChunk(c, &data, &why)) {
      Damaged(c.record_offset, "chunk (" + internal::Printable(c.compression) + "): " + why +
                                   "; its messages are lost");
      return;
    }
    uint64_t at = 0;
    while (at < data.size()) {
      Record r;
      if (!ParseRecord(data.data(), at, data.size(), &r, &why)) {
        Damaged(c.record_offset, "inside the chunk at offset " + std::to_string(at) + ": " + why +
                                     "; the rest of the chunk is lost");
        return;
      }
      const std::string op = FieldString(r.fields, "op");
      if (op.size() == 1 && static_cast<uint8_t>(op[0]) == kOpConnection) {
        AddConnection(r, data.data() + r.data_offset, c.record_offset);
      } else if (op.size() == 1 && static_cast<uint8_t>(op[0]) == kOpMessageData) {
        AddMessage(r, chunk_index, r.data_offset, c.record_offset);
      }
      at = r.end;
    }
  }

  void Scan() {
    const uint64_t size = source_->size();
    std::vector<uint8_t> head;
    if (!source_->ReadAt(0, kMagicSize, &head) ||
        std::memcmp(head.data(), kMagic, kMagicSize) != 0) {
      std::string shown;
      if (source_->ReadAt(0, size < 13 ? size : 13, &head)) {
        shown = internal::Printable(std::string(head.begin(), head.end()));
      }
      throw Error(ErrorCode::kInput,
                  path_ +
                      ": not a ROS 1 bag of format 2.0 (expected it to start with "
                      "'#ROSBAG V2.0', found '" +
                      shown + "')");
    }
    bool indexed = false;
    uint64_t at = kMagicSize;
    std::vector<uint8_t> buffer;
    while (at < size) {
      // The record header is read first (bounded by the file), then the data is located.
      std::vector<uint8_t> len_bytes;
      std::string why;
      if (!source_->ReadAt(at, 4, &len_bytes)) {
        Damaged(at, "truncated: a record's length is cut short (bag cut at " +
                        std::to_string(size) + " bytes)");
        break;
      }
      const uint32_t header_len = U32(len_bytes.data());
      if (header_len > size - at - 4 || size - at - 4 - header_len < 4) {
        Damaged(at, "truncated: a record header of " + std::to_string(header_len) +
                        " bytes runs past the end of the file (" + std::to_string(size) +
                        " bytes)");
        break;
      }
      if (!source_->ReadAt(at, 4 + header_len + 4, &buffer)) {
        Damaged(at, "cannot read a record header");
        break;
      }
      Record r;
      if (!ParseFields(buffer.data() + 4, header_len, &r.fields, &why)) {
        Damaged(at, "corrupt record header: " + why);
        break;  // lengths can no longer be trusted
      }
      r.data_length = U32(buffer.data() + 4 + header_len);
      r.data_offset = at + 4 + header_len + 4;
      if (r.data_length > size - r.data_offset) {
        Damaged(at, "truncated: a record's data of " + std::to_string(r.data_length) +
                        " bytes runs past the end of the file (" + std::to_string(size) +
                        " bytes)");
        break;
      }
      r.end = r.data_offset + r.data_length;
      const std::string op = FieldString(r.fields, "op");
      const uint8_t code = op.size() == 1 ? static_cast<uint8_t>(op[0]) : 0;
      if (code == kOpBagHeader) {
        auto it = r.fields.find("index_pos");
        if (it != r.fields.end() && it->second.size() == 8) {
          const uint8_t* p = reinterpret_cast<const uint8_t*>(it->second.data());
          indexed = (U32(p) | U32(p + 4)) != 0;
        }
      } else if (code == kOpChunk) {
        Chunk c;
        c.record_offset = at;
        c.data_offset = r.data_offset;
        c.data_length = r.data_length;
        c.compression = FieldString(r.fields, "compression");
        if (!FieldU32(r.fields, "size", &c.size)) {
          Damaged(at, "chunk without a 4-byte 'size' field");
        } else {
          chunks_.push_back(c);
          ScanChunk(static_cast<int>(chunks_.size()) - 1);
        }
      } else if (code == kOpConnection) {
        std::vector<uint8_t> data;
        if (source_->ReadAt(r.data_offset, r.data_length, &data)) {
          AddConnection(r, data.data(), at);
        }
      } else if (code == kOpMessageData) {
        AddMessage(r, -1, r.data_offset, at);
      }
      // Index data (0x04) and chunk info (0x06) are redundant with the scan.
      at = r.end;
    }
    if (!indexed && warnings_.empty()) {
      warnings_.push_back(path_ +
                          ": the bag has no index (its recorder did not close it); read by "
                          "scanning its records");
    }
    for (size_t i = 0; i < messages_.size(); ++i) {
      BagTopic& t = topics_[messages_[i].topic];
      if (messages_[i].index_in_topic == 0) t.first_t_ns = t.last_t_ns = messages_[i].t_ns;
      if (messages_[i].t_ns < t.first_t_ns) t.first_t_ns = messages_[i].t_ns;
      if (messages_[i].t_ns > t.last_t_ns) t.last_t_ns = messages_[i].t_ns;
    }
  }

  std::unique_ptr<ByteSource> source_;
  BagOpenOptions options_;
  std::map<uint32_t, int> connections_;
  std::vector<Chunk> chunks_;
  std::vector<Location> locations_;
  mutable std::mutex cache_mutex_;
  mutable int cached_chunk_ = -1;
  mutable std::vector<uint8_t> cached_;
};

}  // namespace

namespace internal {

std::string Printable(const std::string& text) {
  std::string out;
  for (char c : text.substr(0, 200)) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7F) {
      out += c;
    } else {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x", u);
      out += hex;
    }
  }
  if (text.size() > 200) out += "...";
  return out;
}

std::unique_ptr<BagFile> OpenRos1Bag(const std::string& path, const BagOpenOptions& options) {
  return std::make_unique<Ros1Bag>(std::make_unique<FileSource>(path), path, options);
}

}  // namespace internal

std::unique_ptr<BagFile> OpenRos1BagFromMemory(std::vector<uint8_t> bytes, const std::string& name,
                                               const BagOpenOptions& options) {
  return std::make_unique<Ros1Bag>(std::make_unique<MemorySource>(std::move(bytes)), name, options);
}

int BagFile::FindTopic(const std::string& name) const {
  for (size_t i = 0; i < topics_.size(); ++i) {
    if (topics_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::string NormalizeRosType(const std::string& type) {
  const size_t at = type.find("/msg/");
  if (at == std::string::npos) return type;
  return type.substr(0, at) + "/" + type.substr(at + 5);
}

}  // namespace datasets
}  // namespace stereobench
