// Crash-safe file output: content goes to "<path>.tmp.<pid>" and is renamed over `path` only once
// it is complete, so a killed run never leaves a file that looks whole.
#ifndef STEREOBENCH_HOST_ATOMIC_FILE_H_
#define STEREOBENCH_HOST_ATOMIC_FILE_H_

#include <string>

namespace stereobench {

// Writes `content` to `path` atomically (write, fsync, rename, fsync of the folder, so that files
// reach the disk in the order they were written). Throws Error(kIo) naming the
// path and the system's reason on failure; the previous file at `path`, if any, is untouched.
void WriteFileAtomic(const std::string& path, const std::string& content);

// Creates `dir` and its parents; throws Error(kIo) naming it when that fails or when it is not
// writable.
void EnsureWritableDir(const std::string& dir);

// The whole file as a string; throws Error(kInput) naming the path when it cannot be read.
std::string ReadFileOrThrow(const std::string& path);

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_ATOMIC_FILE_H_
