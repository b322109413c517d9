// Per-frame cost of each first-slice plugin on synthetic textured frames at 640x480 and
// 1241x376 (KITTI's size), loaded through the real plugin loader like the host does.
// Arguments: width, height[, feature count]. Runs with cv::setNumThreads(1).
#include "stereobench/kinematics.h"
#include "test_util.h"

#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

namespace stereobench {
namespace {

using test::Make;

constexpr double kBenchDisparity = 20.5;

// Features on a regular grid covering the image (at least `n`, truncated to `n`), keeping the
// block matcher's search range inside the image.
FeatureSet GridFeatures(int width, int height, int n, int margin_left) {
  FeatureSet fs;
  const int usable_w = width - margin_left - 10, usable_h = height - 20;
  const double step = std::sqrt(static_cast<double>(usable_w) * usable_h / n);
  int64_t id = 0;
  for (double y = 10; y < height - 10 && static_cast<int>(fs.size()) < n; y += step) {
    for (double x = margin_left; x < width - 10 && static_cast<int>(fs.size()) < n; x += step) {
      Feature f;
      f.id = id++;
      f.left = cv::Point2f(static_cast<float>(x), static_cast<float>(y));
      fs.features.push_back(f);
    }
  }
  return fs;
}

void SizeArgs(benchmark::internal::Benchmark* b, std::vector<int64_t> counts) {
  for (int64_t n : counts) {
    b->Args({640, 480, n});
    b->Args({1241, 376, n});
  }
  b->Unit(benchmark::kMicrosecond);
}

void BM_ShiTomasi(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int n = static_cast<int>(state.range(2));
  const cv::Mat img = test::MultiScaleTexture(w, h, 1);
  ParamValues p;
  p.Set("max_features", int64_t{n});
  if (n > 25) p.Set("min_distance_px", 8.0);
  auto det = Make<Detector>("shi_tomasi", p);
  FeatureSet fs;
  for (auto _ : state) {
    fs.clear();
    det->Detect(img, cv::Mat(), n, &fs);
    benchmark::DoNotOptimize(fs.features.data());
  }
  state.counters["features"] = static_cast<double>(fs.size());
}
BENCHMARK(BM_ShiTomasi)->Apply([](auto* b) { SizeArgs(b, {25, 1000}); });

void RunBlockMatching(benchmark::State& state, const ParamValues& p, bool predicted) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int n = static_cast<int>(state.range(2));
  StereoCalibration calib;
  StereoFrame frame;
  frame.left = test::MultiScaleTexture(w, h, 2);
  frame.right = test::Shifted(frame.left, -kBenchDisparity, 0, cv::INTER_LANCZOS4);
  frame.calibration = &calib;
  auto bm = Make<StereoMatcher>("block_matching", p);
  // Features from x = 140 on, so the whole 1..128 px range lies inside the right image.
  FeatureSet fs = GridFeatures(w, h, n, 140);
  if (predicted) {
    for (Feature& f : fs.features)
      f.predicted_disparity_px = static_cast<float>(kBenchDisparity + 2);
  }
  StereoInput in;
  in.frame = &frame;
  int matched = 0;
  for (auto _ : state) {
    for (Feature& f : fs.features) f.has_right = false;
    bm->Match(in, &fs);
    benchmark::ClobberMemory();
  }
  for (const Feature& f : fs.features) matched += f.has_right;
  state.counters["features"] = static_cast<double>(fs.size());
  state.counters["matched"] = matched;
}

void BM_BlockMatching(benchmark::State& state, const char* cost) {
  ParamValues p;
  p.Set("cost", std::string(cost));
  RunBlockMatching(state, p, false);
}
BENCHMARK_CAPTURE(BM_BlockMatching, sad, "sad")->Apply([](auto* b) { SizeArgs(b, {1000}); });
BENCHMARK_CAPTURE(BM_BlockMatching, ssd, "ssd")->Apply([](auto* b) { SizeArgs(b, {1000}); });
BENCHMARK_CAPTURE(BM_BlockMatching, ncc, "ncc")->Apply([](auto* b) { SizeArgs(b, {1000}); });
BENCHMARK_CAPTURE(BM_BlockMatching, census, "census")->Apply([](auto* b) { SizeArgs(b, {1000}); });

void BM_BlockMatchingNoLr(benchmark::State& state) {
  ParamValues p;
  p.Set("lr_check", false);
  RunBlockMatching(state, p, false);
}
BENCHMARK(BM_BlockMatchingNoLr)->Apply([](auto* b) { SizeArgs(b, {1000}); });

void BM_BlockMatchingPredicted(benchmark::State& state) {
  RunBlockMatching(state, ParamValues{}, true);
}
BENCHMARK(BM_BlockMatchingPredicted)->Apply([](auto* b) { SizeArgs(b, {1000}); });

void BM_LkPyramid(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int n = static_cast<int>(state.range(2));
  const cv::Mat prev = test::MultiScaleTexture(w, h, 3);
  const cv::Mat cur = test::Shifted(prev, 4.5, -1.5);
  FeatureSet before = GridFeatures(w, h, n, 20);
  auto lk = Make<Tracker>("lk_pyramid");
  TrackInput in;
  in.prev_image = &prev;
  in.image = &cur;
  in.prev = &before;
  FeatureSet after;
  for (auto _ : state) {
    after.clear();
    lk->Track(in, &after);
    benchmark::DoNotOptimize(after.features.data());
  }
  state.counters["features"] = static_cast<double>(before.size());
  state.counters["tracked"] = static_cast<double>(after.size());
}
BENCHMARK(BM_LkPyramid)->Apply([](auto* b) { SizeArgs(b, {25, 1000}); });

// prev/cur 3D features with 30% gross outliers under a known motion.
void PointScene(int n, FeatureSet* prev, FeatureSet* cur) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> ux(-3, 3), uz(2, 10), off(0.5, 2);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).matrix();
  t.translation() = Eigen::Vector3d(0.05, 0, 0.4);
  for (int i = 0; i < n; ++i) {
    Feature f;
    f.id = i;
    f.has_point = true;
    f.cam_point = Eigen::Vector3d(ux(rng), ux(rng) / 3, uz(rng));
    cur->features.push_back(f);
    f.cam_point = t * f.cam_point;
    if (i % 10 < 3) f.cam_point.x() += off(rng);
    prev->features.push_back(f);
  }
}

void RunEstimator(benchmark::State& state, const char* name) {
  FeatureSet prev, cur;
  PointScene(static_cast<int>(state.range(0)), &prev, &cur);
  auto est = Make<Estimator>(name);
  EstimatorInput in;
  in.prev = &prev;
  in.cur = &cur;
  MotionEstimate m;
  for (auto _ : state) {
    m = est->Estimate(in);
    benchmark::DoNotOptimize(m.cam_prev_from_cam_cur);
  }
  state.counters["valid"] = m.valid;
  state.counters["inliers"] = m.inliers;
}
void BM_Rigid3d3d(benchmark::State& state) { RunEstimator(state, "rigid_3d3d"); }
void BM_MeanShift(benchmark::State& state) { RunEstimator(state, "mean_shift"); }
BENCHMARK(BM_Rigid3d3d)->Arg(25)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MeanShift)->Arg(25)->Arg(1000)->Unit(benchmark::kMicrosecond);

void RunFusion(benchmark::State& state, const char* name) {
  RobotModel robot{0.1, 0.5, 1000};
  auto fusion = Make<Fusion>(name);
  RobotMotionEstimate vision;
  vision.valid = true;
  vision.robot_prev_from_robot_cur.translation() = Eigen::Vector3d(0.06, 0, 0);
  std::vector<WheelOdometrySample> samples(10);
  int64_t t = 0, ticks = 0;
  bool first = true;
  for (auto _ : state) {
    for (auto& s : samples) {
      ticks += 10;
      t += 10'000'000;
      s = {t, ticks, ticks + 1};
    }
    FusionInput in;
    in.t_ns = t;
    in.first_frame = first;
    in.odometry = &samples;
    in.robot = &robot;
    in.vision = first ? nullptr : &vision;
    first = false;
    benchmark::DoNotOptimize(fusion->Update(in));
  }
}
void BM_DeadReckoning(benchmark::State& state) { RunFusion(state, "dead_reckoning"); }
void BM_Ekf(benchmark::State& state) { RunFusion(state, "ekf"); }
BENCHMARK(BM_DeadReckoning)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Ekf)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace stereobench

// One core, as the per-frame budgets are stated: OpenCV's worker threads would otherwise run
// parts of the filters and LK outside the main thread, whose CPU time is what is reported.
int main(int argc, char** argv) {
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
