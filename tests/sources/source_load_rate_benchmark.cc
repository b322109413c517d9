// Load rate of the source plugins: frames per second of Source::Next() on the real sequences
// (PNG decoding of both images, plus rectification for EuRoC), and a bare cv::imread baseline.
//
//   STEREOBENCH_DATA=/path/to/shared/data build/benchmarks/sources_load_rate_benchmark
//
// items_per_second is frames/s. Sequences are reopened (untimed) when they run out. Argument: the
// milliseconds of work the caller does per frame (a busy wait standing in for the pipeline). The
// sources decode on the caller's thread (two threads per pair); decoding ahead is the host's
// prefetch (run/bench --prefetch N), not measured here.
#include "stereobench/host/loader.h"
#include "stereobench/host_services.h"
#include "stereobench/interfaces.h"

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace stereobench {
namespace {

std::string DataDir() {
  const char* env = std::getenv("STEREOBENCH_DATA");
  if (env != nullptr && env[0] != '\0') return env;
  return std::string(STEREOBENCH_TEST_SOURCE_DIR) + "/../shared/data";
}

const PluginRegistry& Registry() {
  static const PluginRegistry* registry = [] {
    auto* r = new PluginRegistry;
    const char* env = std::getenv("STEREOBENCH_BUILD_DIR");
    r->Scan({std::string(env != nullptr ? env : STEREOBENCH_TEST_BUILD_DIR) +
             "/lib/stereobench/plugins"});
    return r;
  }();
  return *registry;
}

class QuietLogger : public Logger {
 public:
  void Log(LogLevel, const std::string&) override {}
};

void RunSource(benchmark::State& state, const std::string& plugin, const std::string& location) {
  if (!std::filesystem::exists(location)) {
    state.SkipWithError(("real data missing: " + location).c_str());
    return;
  }
  static QuietLogger logger;
  static const HostServices host{&logger, &SteadyNowNs};
  ParamValues params;
  const int64_t work_ns = state.range(0) * 1000000;
  auto source = Registry().Create<Source>(plugin, params, host);
  source->Open(location);
  SourceFrame frame;
  int64_t frames = 0;
  for (auto _ : state) {
    if (!source->Next(&frame)) {
      state.PauseTiming();
      source->Open(location);
      state.ResumeTiming();
      if (!source->Next(&frame)) break;
    }
    benchmark::DoNotOptimize(frame.frame.left.data);
    ++frames;
    for (const int64_t start = SteadyNowNs(); SteadyNowNs() - start < work_ns;) {
    }
  }
  state.SetItemsProcessed(frames);
  state.counters["width"] = source->Info().calibration.rectified.width;
  state.counters["height"] = source->Info().calibration.rectified.height;
}

void BM_KittiNext(benchmark::State& state) {
  RunSource(state, "kitti", DataDir() + "/kitti-odometry/sequences/06");
}
void BM_EurocNext(benchmark::State& state) {
  RunSource(state, "euroc", DataDir() + "/euroc/V1_01_easy/mav0");
}

// The floor: decoding the two PNGs of a KITTI frame with nothing else.
void BM_KittiImreadPairOnly(benchmark::State& state) {
  const std::string dir = DataDir() + "/kitti-odometry/sequences/06";
  if (!std::filesystem::exists(dir)) {
    state.SkipWithError(("real data missing: " + dir).c_str());
    return;
  }
  int i = 0;
  for (auto _ : state) {
    char name[32];
    std::snprintf(name, sizeof(name), "/%06d.png", i);
    cv::Mat l = cv::imread(dir + "/image_0" + name, cv::IMREAD_GRAYSCALE);
    cv::Mat r = cv::imread(dir + "/image_1" + name, cv::IMREAD_GRAYSCALE);
    benchmark::DoNotOptimize(l.data);
    benchmark::DoNotOptimize(r.data);
    i = (i + 1) % 51;
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_KittiNext)
    ->ArgNames({"work_ms"})
    ->ArgsProduct({{0, 10}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_EurocNext)
    ->ArgNames({"work_ms"})
    ->ArgsProduct({{0, 10}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_KittiImreadPairOnly)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace stereobench

BENCHMARK_MAIN();
