// Internal to the datasets library: numbers written as text that reads back exactly.
#ifndef STEREOBENCH_DATASETS_SRC_NUMBER_TEXT_H_
#define STEREOBENCH_DATASETS_SRC_NUMBER_TEXT_H_

#include <cstdio>
#include <cstdlib>
#include <string>

namespace stereobench {
namespace datasets {
namespace internal {

// The shortest of %.15g..%.17g that reads back as `v`: exact, and 0.1 stays "0.1".
inline std::string ShortestExact(double v) {
  char buf[64];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

}  // namespace internal
}  // namespace datasets
}  // namespace stereobench

#endif  // STEREOBENCH_DATASETS_SRC_NUMBER_TEXT_H_
