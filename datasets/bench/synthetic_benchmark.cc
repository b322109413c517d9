// Speed of the synthetic generator: one stereo pair per iteration (two Render calls), and the
// whole GenerateSequence path (rendering + PNG encoding + writing).
#include "stereobench/datasets/synthetic.h"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

namespace {

using stereobench::datasets::ScenarioDefaults;
using stereobench::datasets::SyntheticOptions;

void BM_RenderStereoPair(benchmark::State& state, const char* scenario) {
  SyntheticOptions options = ScenarioDefaults(scenario, 1);
  options.width = static_cast<int>(state.range(0));
  options.height = static_cast<int>(state.range(0)) * 3 / 4;
  const stereobench::datasets::ScenarioPlan plan = stereobench::datasets::BuildScenario(options);
  const stereobench::StereoCalibration calib = stereobench::datasets::SyntheticCalibration(options);
  stereobench::datasets::SyntheticRenderer renderer(calib.rectified, options);
  Eigen::Isometry3d left_from_right = Eigen::Isometry3d::Identity();
  left_from_right.translation().x() = options.baseline_m;
  cv::Mat left, right;
  size_t k = 0;
  for (auto _ : state) {
    const int64_t t_ns = plan.frame_t_ns[k % plan.frame_t_ns.size()];
    const Eigen::Isometry3d world_from_left =
        stereobench::datasets::PlanPoseAt(plan, t_ns) * calib.robot_from_cam;
    renderer.Render(plan.world, world_from_left, 1.0, 2 * k, &left);
    renderer.Render(plan.world, world_from_left * left_from_right, 1.0, 2 * k + 1, &right);
    benchmark::DoNotOptimize(left.data);
    ++k;
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_RenderStereoPair, straight, "straight")->Arg(640)->Arg(320);
BENCHMARK_CAPTURE(BM_RenderStereoPair, loop, "loop")->Arg(640);
BENCHMARK_CAPTURE(BM_RenderStereoPair, corridor, "corridor")->Arg(640);
BENCHMARK_CAPTURE(BM_RenderStereoPair, lab_wall, "lab-wall")->Arg(640);

void BM_GenerateSequence(benchmark::State& state) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / "stereobench_synthetic_benchmark").string();
  SyntheticOptions options = ScenarioDefaults("straight", 1);
  options.frames = 20;
  double frames = 0;
  for (auto _ : state) {
    std::filesystem::remove_all(dir);
    const auto stats = stereobench::datasets::GenerateSequence(options, dir);
    frames += stats.frames;
  }
  std::filesystem::remove_all(dir);
  state.counters["frames_per_s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GenerateSequence)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
