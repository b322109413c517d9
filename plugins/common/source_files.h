// Small file helpers shared by the dataset-reader plugins (kitti, euroc). Header-only, compiled
// into each plugin: plugins never link one another.
#ifndef STEREOBENCH_PLUGINS_COMMON_SOURCE_FILES_H_
#define STEREOBENCH_PLUGINS_COMMON_SOURCE_FILES_H_

#include "stereobench/error.h"
#include "stereobench/text_table.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace stereobench {

// "file:line", the place an error message names.
inline std::string Where(const std::string& file, int line) {
  return file + ":" + std::to_string(line);
}

// For files whose rows are numbered by their position (KITTI's times.txt and poses/NN.txt: line k
// is frame k-1): ReadTextTable skips blank and '#' lines, which would shift every later row to
// the frame before its own. Throws Error(kInput) "file:line: ..." at the first such line before
// the last row (blank lines at the very end are harmless).
inline void ExpectConsecutiveLines(const std::string& file, const std::vector<TextRow>& rows,
                                   const char* what) {
  int expected = 1;
  for (const TextRow& row : rows) {
    if (row.line != expected) {
      throw Error(ErrorCode::kInput,
                  Where(file, expected) + ": blank line (or a comment): expected " + what +
                      " on every line, as the line's position numbers the frame (a skipped "
                      "line would shift every later frame by one)");
    }
    ++expected;
  }
}

// The largest |time| in seconds that still fits int64 nanoseconds (INT64_MAX is 9.22e18 ns).
constexpr double kMaxTimeSeconds = 9.2e9;

// `t_s` seconds as integer nanoseconds; throws Error(kInput) "where: ..." when it is not finite
// or out of the range of the nanosecond clock (llround would overflow).
inline int64_t SecondsToNs(double t_s, const std::string& where, const std::string& text) {
  if (!std::isfinite(t_s) || !(std::fabs(t_s) < kMaxTimeSeconds)) {
    throw Error(ErrorCode::kInput, where + ": time " + text +
                                       " s is out of range: expected a finite time with |t| < " +
                                       "9.2e9 s (int64 nanoseconds)");
  }
  return std::llround(t_s * 1e9);
}

// FNV-1a of a file's bytes, as 16 hex digits: the dataset identity recorded in the manifest.
inline std::string HashFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  uint64_t h = 1469598103934665603ull;
  for (std::istreambuf_iterator<char> it(in), end; it != end; ++it) {
    h ^= static_cast<unsigned char>(*it);
    h *= 1099511628211ull;
  }
  char text[32];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(h));
  return text;
}

}  // namespace stereobench

#endif  // STEREOBENCH_PLUGINS_COMMON_SOURCE_FILES_H_
