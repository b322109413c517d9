// Crash-safe file output: content goes to "<path>.tmp.<pid>" and is renamed over `path` only once
// it is complete, so a killed run never leaves a file that looks whole. Every writer of project
// outputs uses these (core, datasets, reports, viewer): write to AtomicTempPath, then
// RenameIntoPlace, or WriteFileAtomic when the bytes are in memory.
#ifndef STEREOBENCH_HOST_ATOMIC_FILE_H_
#define STEREOBENCH_HOST_ATOMIC_FILE_H_

#include <string>
#include <string_view>

namespace stereobench {

// Whether an atomic write also waits for the disk. kSync: fsync of the file before the rename and
// of the folder after it, so that files reach the disk in the order they were written (a power loss
// keeps no later file without an earlier one). kNone: rename only, still safe against a killed
// process (the recorder's images, thousands a minute, use it unless asked for fsyncs).
enum class FileSync { kSync, kNone };

// The temporary name an atomic write of `path` uses: "<path>.tmp.<pid>", so that two processes
// writing the same file never share one, and a run folder knows its leftovers by the name.
std::string AtomicTempPath(const std::string& path);

// Writes `content` to `path` atomically (to AtomicTempPath(path), then renamed over `path`).
// Throws Error(kIo) naming the path and the system's reason on failure; the previous file at
// `path`, if any, is untouched and the temporary file removed.
void WriteFileAtomic(const std::string& path, std::string_view content,
                     FileSync sync = FileSync::kSync);

// The last step of an atomic write, for writers that can only write to a file name (VTK, PCL):
// renames the complete file `tmp` (from AtomicTempPath(path)) over `path`. With kSync `tmp` is
// fsynced first and the folder after. On failure removes `tmp` and throws Error(kIo) "path: cannot
// rename into place: reason" (or "path: cannot write: reason" when the fsync fails).
void RenameIntoPlace(const std::string& tmp, const std::string& path,
                     FileSync sync = FileSync::kSync);

// Creates `dir` and its parents; throws Error(kIo) naming it when that fails or when it is not
// writable.
void EnsureWritableDir(const std::string& dir);

// The whole file as a string; throws Error(kInput) naming the path when it cannot be read.
std::string ReadFileOrThrow(const std::string& path);

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_ATOMIC_FILE_H_
