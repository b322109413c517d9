// Shared helpers of the source-plugin tests: the real plugin loader, the real data folder, a
// temporary directory for constructed inputs, and a logger that records what plugins log.
#ifndef STEREOBENCH_TESTS_SOURCES_SOURCE_TEST_SUPPORT_H_
#define STEREOBENCH_TESTS_SOURCES_SOURCE_TEST_SUPPORT_H_

#include "stereobench/error.h"
#include "stereobench/host/loader.h"
#include "stereobench/host_services.h"
#include "stereobench/interfaces.h"
#include "stereobench/params.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace stereobench {
namespace testing_support {

inline std::string BuildDir() {
  const char* env = std::getenv("STEREOBENCH_BUILD_DIR");
  return env != nullptr && env[0] != '\0' ? env : STEREOBENCH_TEST_BUILD_DIR;
}

// STEREOBENCH_DATA, else the shared/data folder beside the repository.
inline std::string DataDir() {
  const char* env = std::getenv("STEREOBENCH_DATA");
  if (env != nullptr && env[0] != '\0') return env;
  return std::string(STEREOBENCH_TEST_SOURCE_DIR) + "/../shared/data";
}

inline bool DataRequired() {
  const char* env = std::getenv("STEREOBENCH_REQUIRE_DATA");
  return env != nullptr && std::string(env) == "1";
}

// Skips the test (or fails it when STEREOBENCH_REQUIRE_DATA=1) unless `path` exists.
#define SB_REQUIRE_DATA_PATH(path)                                                        \
  do {                                                                                    \
    if (!std::filesystem::exists(path)) {                                                 \
      if (::stereobench::testing_support::DataRequired()) {                               \
        FAIL() << "real data missing: " << (path) << " (STEREOBENCH_REQUIRE_DATA=1)";     \
      }                                                                                   \
      GTEST_SKIP() << "real data missing: " << (path) << " (set STEREOBENCH_DATA to the " \
                   << "shared/data folder)";                                              \
    }                                                                                     \
  } while (0)

inline const PluginRegistry& Registry() {
  static const PluginRegistry* registry = [] {
    auto* r = new PluginRegistry;
    r->Scan({BuildDir() + "/lib/stereobench/plugins"});
    return r;
  }();
  return *registry;
}

// Records every message logged through it.
class RecordingLogger : public Logger {
 public:
  void Log(LogLevel level, const std::string& message) override {
    messages.push_back({level, message});
  }
  std::vector<std::pair<LogLevel, std::string>> messages;
  bool Contains(LogLevel level, const std::string& part) const {
    for (const auto& [l, m] : messages) {
      if (l == level && m.find(part) != std::string::npos) return true;
    }
    return false;
  }
};

struct RecordingHost {
  RecordingLogger logger;
  HostServices services{&logger, &SteadyNowNs};
};

inline PluginInstance<Source> MakeSource(const std::string& name, const ParamValues& params,
                                         const HostServices& host) {
  return Registry().Create<Source>(name, params, host);
}

// A fresh directory under the system temp folder, removed with everything in it at the end.
class TempDir {
 public:
  TempDir() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "stereobench_sources_XXXXXX").string();
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    if (mkdtemp(buffer.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = buffer.data();
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

inline void WriteText(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

// A small gray image with a deterministic pattern.
inline cv::Mat PatternImage(int width, int height, int seed) {
  cv::Mat image(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) image.at<uint8_t>(y, x) = (x * 7 + y * 13 + seed * 31) % 256;
  }
  return image;
}

inline void WritePng(const std::string& path, const cv::Mat& image) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  ASSERT_TRUE(cv::imwrite(path, image)) << path;
}

// Runs `f` and returns the message of the stereobench::Error(kInput) it throws ("" otherwise,
// with a test failure).
inline std::string InputErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInput) << e.what();
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected stereobench::Error, got " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "expected an error, nothing was thrown";
  return "";
}

// Reads every frame of an opened source.
inline std::vector<SourceFrame> ReadAll(Source* source) {
  std::vector<SourceFrame> frames;
  SourceFrame frame;
  while (source->Next(&frame)) frames.push_back(frame);
  return frames;
}

}  // namespace testing_support
}  // namespace stereobench

#endif  // STEREOBENCH_TESTS_SOURCES_SOURCE_TEST_SUPPORT_H_
