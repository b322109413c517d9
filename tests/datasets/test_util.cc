#include "test_util.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace stereobench {
namespace testing_util {

TempDir::TempDir() {
  std::string tmpl = (std::filesystem::temp_directory_path() / "sb_datasets_XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = tmpl;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

datasets::SyntheticOptions SmallOptions(const std::string& scenario, uint64_t seed, int frames) {
  datasets::SyntheticOptions o = datasets::ScenarioDefaults(scenario, seed);
  o.width = 160;
  o.height = 120;
  o.frames = frames;
  return o;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

void WriteAll(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

std::string BuildDir() {
  const char* env = std::getenv("STEREOBENCH_BUILD_DIR");
  return env != nullptr && *env != '\0' ? env : STEREOBENCH_TEST_BUILD_DIR;
}

}  // namespace testing_util
}  // namespace stereobench
