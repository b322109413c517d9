#include "stereobench/host/atomic_file.h"

#include "stereobench/error.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace stereobench {

namespace {

// fsync of the folder holding `path`: the rename itself reaches the disk with the folder. File
// systems that cannot sync a folder (EINVAL) are left as they are.
void SyncFolderOf(const std::string& path) {
  std::string dir = std::filesystem::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    const bool synced = ::fsync(dir_fd) == 0 || errno == EINVAL;
    const std::string reason = std::strerror(errno);
    ::close(dir_fd);
    if (!synced) throw Error(ErrorCode::kIo, dir + ": cannot sync the folder: " + reason);
  }
}

// The rename of a complete `tmp` over `path`; `sync_file`: fsync `tmp` first (writers that do not
// hold its descriptor), `sync_folder`: fsync the folder after.
void CommitTemp(const std::string& tmp, const std::string& path, bool sync_file, bool sync_folder) {
  if (sync_file) {
    const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
    const bool synced = fd >= 0 && ::fsync(fd) == 0;
    const std::string reason = std::strerror(errno);
    if (fd >= 0) ::close(fd);
    if (!synced) {
      ::unlink(tmp.c_str());
      throw Error(ErrorCode::kIo, path + ": cannot write: " + reason);
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw Error(ErrorCode::kIo, path + ": cannot rename into place: " + reason);
  }
  // Without this a power loss could keep a later file (the manifest) and lose an earlier rename.
  if (sync_folder) SyncFolderOf(path);
}

}  // namespace

std::string AtomicTempPath(const std::string& path) {
  return path + ".tmp." + std::to_string(::getpid());
}

void WriteFileAtomic(const std::string& path, std::string_view content, FileSync sync) {
  const std::string tmp = AtomicTempPath(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw Error(ErrorCode::kIo, path + ": cannot write: " + std::strerror(errno));
  }
  size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string reason = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw Error(ErrorCode::kIo, path + ": cannot write: " + reason);
    }
    written += static_cast<size_t>(n);
  }
  if ((sync == FileSync::kSync && ::fsync(fd) != 0) || ::close(fd) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw Error(ErrorCode::kIo, path + ": cannot write: " + reason);
  }
  CommitTemp(tmp, path, /*sync_file=*/false, /*sync_folder=*/sync == FileSync::kSync);
}

void RenameIntoPlace(const std::string& tmp, const std::string& path, FileSync sync) {
  CommitTemp(tmp, path, sync == FileSync::kSync, sync == FileSync::kSync);
}

void EnsureWritableDir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(ErrorCode::kIo, dir + ": cannot create directory: " + ec.message());
  if (!std::filesystem::is_directory(dir)) {
    throw Error(ErrorCode::kIo, dir + ": exists and is not a directory");
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    throw Error(ErrorCode::kIo, dir + ": not writable: " + std::strerror(errno));
  }
}

std::string ReadFileOrThrow(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorCode::kInput, path + ": cannot open: " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw Error(ErrorCode::kInput, path + ": read error");
  return ss.str();
}

}  // namespace stereobench
