// Small file helpers shared by the dataset-reader plugins (kitti, euroc). Header-only, compiled
// into each plugin: plugins never link one another.
#ifndef STEREOBENCH_PLUGINS_COMMON_SOURCE_FILES_H_
#define STEREOBENCH_PLUGINS_COMMON_SOURCE_FILES_H_

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

namespace stereobench {

// "file:line", the place an error message names.
inline std::string Where(const std::string& file, int line) {
  return file + ":" + std::to_string(line);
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
