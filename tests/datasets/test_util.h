// Helpers shared by the datasets tests.
#ifndef STEREOBENCH_TESTS_DATASETS_TEST_UTIL_H_
#define STEREOBENCH_TESTS_DATASETS_TEST_UTIL_H_

#include "stereobench/datasets/synthetic.h"

#include <string>

namespace stereobench {
namespace testing_util {

// A fresh empty directory under the system temp dir, removed by the destructor.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& leaf) const { return path_ + "/" + leaf; }

 private:
  std::string path_;
};

// Small, fast options: 160x120, `frames` frames.
datasets::SyntheticOptions SmallOptions(const std::string& scenario, uint64_t seed, int frames);

std::string ReadAll(const std::string& path);
void WriteAll(const std::string& path, const std::string& text);
// The build directory (for the plugin folder): $STEREOBENCH_BUILD_DIR, else the compile-time one.
std::string BuildDir();

}  // namespace testing_util
}  // namespace stereobench

#endif  // STEREOBENCH_TESTS_DATASETS_TEST_UTIL_H_
