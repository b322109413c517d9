// Helpers shared by the rosbag_*.cc files (not a public header).
#ifndef STEREOBENCH_DATASETS_SRC_ROSBAG_INTERNAL_H_
#define STEREOBENCH_DATASETS_SRC_ROSBAG_INTERNAL_H_

#include "stereobench/datasets/rosbag_file.h"

#include <cstdio>
#include <memory>
#include <string>

namespace stereobench {
namespace datasets {
namespace internal {

// `v` printed with `format` (default: 9 significant digits), for messages.
inline std::string Num(double v, const char* format = "%.9g") {
  char text[48];
  std::snprintf(text, sizeof(text), format, v);
  return text;
}

// `text` for a message: printable ASCII kept, other bytes as \xNN, cut at 200 characters.
std::string Printable(const std::string& text);

std::unique_ptr<BagFile> OpenRos1Bag(const std::string& path, const BagOpenOptions& options);
std::unique_ptr<BagFile> OpenRos2Bag(const std::string& path, const BagOpenOptions& options);

}  // namespace internal
}  // namespace datasets
}  // namespace stereobench

#endif  // STEREOBENCH_DATASETS_SRC_ROSBAG_INTERNAL_H_
