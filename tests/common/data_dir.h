// The real stereo data the tests read (../shared/data beside the source tree, or
// $STEREOBENCH_DATA).
#ifndef STEREOBENCH_TESTS_COMMON_DATA_DIR_H_
#define STEREOBENCH_TESTS_COMMON_DATA_DIR_H_

#include <cstdlib>
#include <string>

namespace stereobench {
namespace test {

// Needs STEREOBENCH_SOURCE_DIR defined by the test's CMakeLists.
inline std::string DataDir() {
  const char* env = std::getenv("STEREOBENCH_DATA");
  return env && *env ? env : STEREOBENCH_SOURCE_DIR "/../shared/data";
}

}  // namespace test
}  // namespace stereobench

#endif  // STEREOBENCH_TESTS_COMMON_DATA_DIR_H_
