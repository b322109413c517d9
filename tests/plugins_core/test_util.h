// Shared helpers of the plugins_core tests: the plugin registry and synthetic images.
#ifndef STEREOBENCH_TESTS_PLUGINS_CORE_TEST_UTIL_H_
#define STEREOBENCH_TESTS_PLUGINS_CORE_TEST_UTIL_H_

#include "stereobench/host/loader.h"
#include "stereobench/host_services.h"
#include "stereobench/interfaces.h"
#include "stereobench/params.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdlib>
#include <string>

namespace stereobench {
namespace test {

// The build tree's plugins: STEREOBENCH_BUILD_DIR (set by ctest) or the configured build dir.
inline const PluginRegistry& Registry() {
  static const PluginRegistry* registry = [] {
    auto* reg = new PluginRegistry();
    const char* env = std::getenv("STEREOBENCH_BUILD_DIR");
    const std::string build = env != nullptr ? env : STEREOBENCH_DEFAULT_BUILD_DIR;
    reg->Scan({build + "/lib/stereobench/plugins"});
    return reg;
  }();
  return *registry;
}

template <class T>
PluginInstance<T> Make(const std::string& name, const ParamValues& params = ParamValues{}) {
  return Registry().Create<T>(name, params, DefaultHostServices());
}

// Random texture blurred to a correlation length of a few pixels and stretched to 0..255.
inline cv::Mat Texture(int width, int height, uint64_t seed, double blur_sigma = 1.5) {
  cv::Mat noise(height, width, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::GaussianBlur(noise, noise, cv::Size(), blur_sigma);
  cv::Mat out;
  cv::normalize(noise, out, 0, 255, cv::NORM_MINMAX, CV_8U);
  return out;
}

// `image` translated by (dx, dy) px: out(x, y) = image(x - dx, y - dy), bilinear.
// Texture with structure at every scale from `finest_sigma` up (octaves of blurred noise, each of
// unit contrast), like natural images: coarse pyramid levels still carry signal.
inline cv::Mat MultiScaleTexture(int width, int height, uint64_t seed, double finest_sigma = 1.5) {
  cv::Mat sum(height, width, CV_32F, cv::Scalar(0));
  cv::RNG rng(seed);
  for (double sigma = finest_sigma; sigma < std::max(width, height) / 4.0; sigma *= 2) {
    cv::Mat noise(height, width, CV_32F);
    rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
    cv::GaussianBlur(noise, noise, cv::Size(), sigma);
    cv::Scalar mean, stddev;
    cv::meanStdDev(noise, mean, stddev);
    sum += (noise - mean[0]) / stddev[0];
  }
  cv::Mat out;
  cv::normalize(sum, out, 0, 255, cv::NORM_MINMAX, CV_8U);
  return out;
}

inline cv::Mat Shifted(const cv::Mat& image, double dx, double dy,
                       int interpolation = cv::INTER_LINEAR) {
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::Mat out;
  cv::warpAffine(image, out, m, image.size(), interpolation, cv::BORDER_REFLECT);
  return out;
}

}  // namespace test
}  // namespace stereobench

#endif  // STEREOBENCH_TESTS_PLUGINS_CORE_TEST_UTIL_H_
