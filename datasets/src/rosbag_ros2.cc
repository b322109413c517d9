// ROS 2 bags in the sqlite3 storage (rosbag2_storage_default_plugins): a folder with
// metadata.yaml and one or more .db3 files, each holding the tables
//   topics(id, name, type, serialization_format, offered_qos_profiles)
//   messages(id, topic_id, timestamp, data)
// read with libsqlite3, and OpenBag, which tells the kinds of bag apart.
#include "rosbag_internal.h"
#include "stereobench/datasets/rosbag_file.h"
#include "stereobench/error.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sqlite3.h>
#include <string>
#include <tuple>
#include <vector>

namespace stereobench {
namespace datasets {
namespace {

namespace fs = std::filesystem;

class Statement {
 public:
  Statement(sqlite3* db, const char* sql, const std::string& where) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
      const std::string message = sqlite3_errmsg(db);
      sqlite3_finalize(stmt_);
      throw Error(ErrorCode::kInput, where + ": " + message +
                                         " (is it a ROS 2 bag's sqlite3 database, with tables "
                                         "topics and messages?)");
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  sqlite3_stmt* get() const { return stmt_; }

 private:
  sqlite3_stmt* stmt_ = nullptr;
};

std::string Column(sqlite3_stmt* s, int i) {
  const unsigned char* text = sqlite3_column_text(s, i);
  return text == nullptr ? std::string() : reinterpret_cast<const char*>(text);
}

class Ros2Bag : public BagFile {
 public:
  Ros2Bag(const std::string& path, const std::vector<std::string>& files) {
    path_ = path;
    for (const std::string& file : files) OpenDatabase(file);
    // Messages of every file in time order (a split bag continues in the next file).
    std::vector<size_t> order(messages_.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [this](size_t a, size_t b) { return messages_[a].t_ns < messages_[b].t_ns; });
    std::vector<BagMessageRef> messages;
    std::vector<Row> rows;
    for (size_t i : order) {
      messages.push_back(messages_[i]);
      rows.push_back(rows_[i]);
    }
    messages_ = std::move(messages);
    rows_ = std::move(rows);
    for (BagTopic& t : topics_) t.count = 0;
    for (BagMessageRef& m : messages_) {
      BagTopic& t = topics_[m.topic];
      m.index_in_topic = t.count++;
      if (m.index_in_topic == 0) t.first_t_ns = m.t_ns;
      t.last_t_ns = m.t_ns;
    }
  }
  ~Ros2Bag() override {
    for (sqlite3* db : dbs_) sqlite3_close(db);
  }

  std::string Format() const override { return "ros2-sqlite3"; }

  std::vector<uint8_t> Read(size_t i) const override {
    const Row& row = rows_.at(i);
    std::lock_guard<std::mutex> lock(mutex_);
    Statement s(dbs_[row.db], "SELECT data FROM messages WHERE id = ?", files_[row.db]);
    sqlite3_bind_int64(s.get(), 1, row.id);
    if (sqlite3_step(s.get()) != SQLITE_ROW) {
      throw Error(ErrorCode::kInput, files_[row.db] + ": message id " + std::to_string(row.id) +
                                         " cannot be read: " + sqlite3_errmsg(dbs_[row.db]));
    }
    const void* blob = sqlite3_column_blob(s.get(), 0);
    const int n = sqlite3_column_bytes(s.get(), 0);
    const uint8_t* p = static_cast<const uint8_t*>(blob);
    return n > 0 && p != nullptr ? std::vector<uint8_t>(p, p + n) : std::vector<uint8_t>();
  }

 private:
  struct Row {
    int db = 0;
    int64_t id = 0;
  };

  void OpenDatabase(const std::string& file) {
    sqlite3* db = nullptr;
    if (sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
      const std::string message = db != nullptr ? sqlite3_errmsg(db) : "out of memory";
      sqlite3_close(db);
      throw Error(ErrorCode::kInput, file + ": cannot open the sqlite3 database: " + message);
    }
    dbs_.push_back(db);
    files_.push_back(file);
    const int db_index = static_cast<int>(dbs_.size()) - 1;
    std::map<int64_t, int> topic_of_id;
    {
      Statement s(db, "SELECT id, name, type, serialization_format FROM topics", file);
      int rc;
      while ((rc = sqlite3_step(s.get())) == SQLITE_ROW) {
        const int64_t id = sqlite3_column_int64(s.get(), 0);
        BagTopic t;
        t.name = Column(s.get(), 1);
        t.raw_type = Column(s.get(), 2);
        t.type = NormalizeRosType(t.raw_type);
        const std::string format = Column(s.get(), 3);
        if (format != "cdr") {
          throw Error(ErrorCode::kInput, file + ": topic " + internal::Printable(t.name) +
                                             ": serialization_format '" +
                                             internal::Printable(format) + "', expected 'cdr'");
        }
        t.encoding = BagEncoding::kCdr;
        int index = FindTopic(t.name);
        if (index < 0) {
          topics_.push_back(t);
          index = static_cast<int>(topics_.size()) - 1;
        } else if (topics_[index].raw_type != t.raw_type) {
          throw Error(ErrorCode::kInput, file + ": topic " + internal::Printable(t.name) +
                                             " has type " + internal::Printable(t.raw_type) +
                                             " here and " + topics_[index].raw_type +
                                             " in an earlier file");
        }
        topic_of_id[id] = index;
      }
      if (rc != SQLITE_DONE) {
        throw Error(ErrorCode::kInput, file + ": reading the topics table: " + sqlite3_errmsg(db));
      }
    }
    Statement s(db, "SELECT id, topic_id, timestamp FROM messages ORDER BY timestamp, id", file);
    int rc;
    while ((rc = sqlite3_step(s.get())) == SQLITE_ROW) {
      const int64_t id = sqlite3_column_int64(s.get(), 0);
      const int64_t topic_id = sqlite3_column_int64(s.get(), 1);
      auto it = topic_of_id.find(topic_id);
      if (it == topic_of_id.end()) {
        throw Error(ErrorCode::kInput, file + ": message id " + std::to_string(id) +
                                           " has topic_id " + std::to_string(topic_id) +
                                           ", which the topics table does not list");
      }
      BagMessageRef ref;
      ref.topic = it->second;
      ref.t_ns = sqlite3_column_int64(s.get(), 2);
      messages_.push_back(ref);
      rows_.push_back({db_index, id});
    }
    if (rc != SQLITE_DONE) {
      throw Error(ErrorCode::kInput, file + ": reading the messages table: " + sqlite3_errmsg(db));
    }
  }

  std::vector<sqlite3*> dbs_;
  std::vector<std::string> files_;
  std::vector<Row> rows_;
  mutable std::mutex mutex_;
};

// The .db3 files of a bag folder, from metadata.yaml (else every *.db3 in it, sorted).
std::vector<std::string> Ros2Files(const fs::path& dir) {
  const fs::path metadata = dir / "metadata.yaml";
  std::vector<std::string> files;
  std::error_code ec;
  if (fs::is_regular_file(metadata, ec)) {
    YAML::Node root;
    try {
      root = YAML::LoadFile(metadata.string());
    } catch (const YAML::Exception& e) {
      throw Error(ErrorCode::kInput, metadata.string() + ":" + std::to_string(e.mark.line + 1) +
                                         ": not valid YAML: " + e.msg);
    }
    const YAML::Node info = root["rosbag2_bagfile_information"];
    if (!info || !info.IsMap()) {
      throw Error(ErrorCode::kInput,
                  metadata.string() + ": expected a 'rosbag2_bagfile_information' mapping");
    }
    try {
      const std::string storage =
          info["storage_identifier"] ? info["storage_identifier"].as<std::string>() : "sqlite3";
      if (storage != "sqlite3") {
        throw Error(ErrorCode::kInput,
                    metadata.string() + ": storage_identifier '" + internal::Printable(storage) +
                        "': only sqlite3 bags are read (MCAP has no Debian library; convert "
                        "with `ros2 bag convert` to sqlite3, see docs/rosbag.md)");
      }
      if (info["relative_file_paths"] && info["relative_file_paths"].IsSequence()) {
        for (const YAML::Node& f : info["relative_file_paths"]) {
          files.push_back((dir / f.as<std::string>()).string());
        }
      }
    } catch (const YAML::Exception& e) {
      throw Error(ErrorCode::kInput,
                  metadata.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
    }
    for (const std::string& f : files) {
      if (!fs::is_regular_file(f, ec)) {
        throw Error(ErrorCode::kInput,
                    metadata.string() + ": relative_file_paths lists " + f + ", which is missing");
      }
    }
  }
  if (files.empty()) {
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      if (entry.path().extension() == ".db3") files.push_back(entry.path().string());
    }
    std::sort(files.begin(), files.end());
  }
  if (files.empty()) {
    throw Error(ErrorCode::kInput, dir.string() +
                                       ": no .db3 file (expected a ROS 2 bag folder with "
                                       "metadata.yaml and its sqlite3 files)");
  }
  return files;
}

}  // namespace

namespace internal {

std::unique_ptr<BagFile> OpenRos2Bag(const std::string& path, const BagOpenOptions&) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return std::make_unique<Ros2Bag>(path, Ros2Files(path));
  return std::make_unique<Ros2Bag>(path, std::vector<std::string>{path});
}

}  // namespace internal

std::unique_ptr<BagFile> OpenBag(const std::string& path, const BagOpenOptions& options) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    if (fs::is_regular_file(fs::path(path) / "metadata.yaml", ec)) {
      return internal::OpenRos2Bag(path, options);
    }
    for (const auto& entry : fs::directory_iterator(path, ec)) {
      if (entry.path().extension() == ".db3") return internal::OpenRos2Bag(path, options);
    }
    throw Error(ErrorCode::kInput, path +
                                       ": a folder without metadata.yaml or .db3 files (expected "
                                       "a ROS 1 .bag file or a ROS 2 bag folder)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw Error(ErrorCode::kInput, path +
                                       ": no such file (expected a ROS 1 .bag file, a ROS 2 "
                                       "bag folder or its .db3 file)");
  }
  char head[16] = {0};
  in.read(head, sizeof(head));
  const std::streamsize got = in.gcount();
  if (got >= 8 && std::memcmp(head, "\x89MCAP0\r\n", 8) == 0) {
    throw Error(ErrorCode::kInput,
                path +
                    ": an MCAP file: not supported (no Debian library reads MCAP; convert "
                    "it with `ros2 bag convert` to sqlite3 or record in sqlite3, see "
                    "docs/rosbag.md)");
  }
  if (got >= 16 && std::memcmp(head, "SQLite format 3", 16) == 0) {
    return internal::OpenRos2Bag(path, options);
  }
  return internal::OpenRos1Bag(path, options);
}

}  // namespace datasets
}  // namespace stereobench
