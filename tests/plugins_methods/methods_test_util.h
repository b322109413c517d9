// Helpers shared by the method-plugin tests and benchmarks: the plugin registry (the real
// loader, scanning the build tree's plugin folder) and synthetic textured images.
#ifndef STEREOBENCH_TESTS_PLUGINS_METHODS_METHODS_TEST_UTIL_H_
#define STEREOBENCH_TESTS_PLUGINS_METHODS_METHODS_TEST_UTIL_H_

#include "stereobench/error.h"
#include "stereobench/host/loader.h"
#include "stereobench/host_services.h"
#include "stereobench/interfaces.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdint>
#include <cstdlib>
#include <string>

namespace stereobench {
namespace methods_test {

// The build tree: STEREOBENCH_BUILD_DIR (set by ctest), else the compile-time build dir.
inline std::string BuildDir() {
  const char* env = std::getenv("STEREOBENCH_BUILD_DIR");
  if (env != nullptr && *env != '\0') return env;
  return SB_METHODS_TEST_BUILD_DIR;
}

inline const PluginRegistry& Registry() {
  static const PluginRegistry* registry = [] {
    auto* r = new PluginRegistry;
    r->Scan({BuildDir() + "/lib/stereobench/plugins"});
    return r;
  }();
  return *registry;
}

// Host services that only print warnings and errors, so benchmarks and tests stay quiet.
inline const HostServices& QuietHost() {
  static StderrLogger logger(LogLevel::kWarning);
  static HostServices host = [] {
    HostServices h = DefaultHostServices();
    h.logger = &logger;
    return h;
  }();
  return host;
}

template <class T>
PluginInstance<T> Create(const std::string& name, const ParamValues& params = ParamValues{}) {
  return Registry().Create<T>(name, params, QuietHost());
}

// A gray image with texture at several scales and many sharp corners, deterministic by seed:
// smoothed noise (texture that makes descriptors distinctive) with random rectangles that raise
// or lower it by a random offset (corners for every detector, the texture kept inside them).
// `contrast` scales the deviation from mid-gray.
inline cv::Mat TexturedImage(int width, int height, uint64_t seed, double contrast = 1.0) {
  cv::RNG rng(seed);
  cv::Mat noise(height, width, CV_32F);
  rng.fill(noise, cv::RNG::UNIFORM, -60.0, 60.0);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.2);
  cv::Mat coarse(height / 8 + 1, width / 8 + 1, CV_32F);
  rng.fill(coarse, cv::RNG::UNIFORM, -30.0, 30.0);
  cv::resize(coarse, coarse, noise.size(), 0, 0, cv::INTER_CUBIC);
  noise += coarse;
  const int n_rects = width * height / 1500;
  for (int k = 0; k < n_rects; ++k) {
    const cv::Rect r(rng.uniform(0, width), rng.uniform(0, height), rng.uniform(4, 30),
                     rng.uniform(4, 30));
    cv::Mat roi = noise(r & cv::Rect(0, 0, width, height));
    roi += cv::Scalar(rng.uniform(-70.0, 70.0));
  }
  cv::Mat img;
  noise.convertTo(img, CV_8U, contrast, 128.0);
  return img;
}

}  // namespace methods_test
}  // namespace stereobench

#endif  // STEREOBENCH_TESTS_PLUGINS_METHODS_METHODS_TEST_UTIL_H_
