// Per-frame cost of the method plugins on synthetic textured images at 640x480 (VGA, the papers'
// robots) and 1241x376 (KITTI). Run: build/benchmarks/methods_benchmark
// (STEREOBENCH_BUILD_DIR=<build dir> when the binary is moved).
#include "methods_test_util.h"

#include <Eigen/Geometry>
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace stereobench {
namespace {

using methods_test::Create;
using methods_test::TexturedImage;

struct Size {
  int width, height;
  const char* label;
};
constexpr Size kSizes[] = {{640, 480, "640x480"}, {1241, 376, "1241x376"}};

StereoCalibration Calibration(const Size& s) {
  StereoCalibration c;
  c.rectified.fx = c.rectified.fy = s.width == 640 ? 500 : 718;
  c.rectified.cx = s.width / 2.0;
  c.rectified.cy = s.height / 2.0;
  c.rectified.baseline_m = s.width == 640 ? 0.12 : 0.54;
  c.rectified.width = s.width;
  c.rectified.height = s.height;
  return c;
}

// A left/right pair of a plane at a constant disparity, or two consecutive left views.
void Pair(const Size& s, int dx, int dy, cv::Mat* a, cv::Mat* b) {
  const cv::Mat big = TexturedImage(s.width + 64, s.height + 32, 31);
  *a = big(cv::Rect(0, 16, s.width, s.height)).clone();
  *b = big(cv::Rect(dx, 16 + dy, s.width, s.height)).clone();
}

FeatureSet Detect(const std::string& detector, const cv::Mat& image, int n = 1000) {
  auto det = Create<Detector>(detector);
  FeatureSet out;
  det->Detect(image, cv::Mat(), n, &out);
  return out;
}

void BM_Detect(benchmark::State& state, std::string name, Size s) {
  const cv::Mat image = TexturedImage(s.width, s.height, 7);
  auto det = Create<Detector>(name);
  FeatureSet out;
  for (auto _ : state) {
    out.clear();
    det->Detect(image, cv::Mat(), det->TargetCount(), &out);
    benchmark::DoNotOptimize(out.features.data());
  }
  state.counters["features"] = static_cast<double>(out.size());
}

// Resets the stereo state of `work` from `fresh` without reallocating.
void ResetStereo(const FeatureSet& fresh, FeatureSet* work) {
  for (size_t i = 0; i < fresh.size(); ++i) work->features[i].has_right = false;
}

int CountMatched(const FeatureSet& f) {
  int n = 0;
  for (const Feature& x : f.features) n += x.has_right;
  return n;
}

// search: global (the paper: every left descriptor against every right one) or row.
void BM_RowDescriptor(benchmark::State& state, Size s, const char* search) {
  cv::Mat left, right;
  Pair(s, 20, 0, &left, &right);
  const FeatureSet l = Detect("orb", left), r = Detect("orb", right);
  const StereoCalibration calib = Calibration(s);
  StereoFrame frame;
  frame.calibration = &calib;
  StereoInput in;
  in.frame = &frame;
  in.right_features = &r;
  ParamValues p;
  p.Set("search", std::string(search));
  auto matcher = Create<StereoMatcher>("row_descriptor", p);
  FeatureSet work = l;
  for (auto _ : state) {
    ResetStereo(l, &work);
    matcher->Match(in, &work);
  }
  state.counters["left"] = static_cast<double>(l.size());
  state.counters["right"] = static_cast<double>(r.size());
  state.counters["matched"] = CountMatched(work);
}

void BM_EpipolarPredicted(benchmark::State& state, Size s) {
  cv::Mat left, right;
  Pair(s, 20, 0, &left, &right);
  const FeatureSet l = Detect("fast", left), r = Detect("fast", right);
  const StereoCalibration calib = Calibration(s);
  StereoFrame frame;
  frame.calibration = &calib;
  StereoInput in;
  in.frame = &frame;
  in.right_features = &r;
  FeatureSet work = l;
  for (Feature& f : work.features) f.predicted_disparity_px = 20.5f;
  auto matcher = Create<StereoMatcher>("epipolar_predicted");
  for (auto _ : state) {
    ResetStereo(l, &work);
    matcher->Match(in, &work);
  }
  state.counters["left"] = static_cast<double>(l.size());
  state.counters["right"] = static_cast<double>(r.size());
  state.counters["matched"] = CountMatched(work);
}

void BM_DescriptorTracker(benchmark::State& state, Size s) {
  cv::Mat prev_image, image;
  Pair(s, 6, 3, &prev_image, &image);
  FeatureSet prev = Detect("orb", prev_image);
  const FeatureSet det = Detect("orb", image);
  for (size_t i = 0; i < prev.size(); ++i) prev.features[i].id = static_cast<int64_t>(i);
  const StereoCalibration calib = Calibration(s);
  TrackInput in;
  in.prev_image = &prev_image;
  in.image = &image;
  in.prev = &prev;
  in.detections = &det;
  in.calibration = &calib;
  auto tracker = Create<Tracker>("descriptor");
  FeatureSet out;
  for (auto _ : state) {
    out.clear();
    tracker->Track(in, &out);
  }
  state.counters["prev"] = static_cast<double>(prev.size());
  state.counters["tracked"] = static_cast<double>(out.size());
}

void BM_PnpRansac(benchmark::State& state, Size s) {
  // 1000 tracked features, 30 % outliers, as a front end at this image size would give.
  const StereoCalibration calib = Calibration(s);
  const PinholeStereo& k = calib.rectified;
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  motion.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY()).toRotationMatrix();
  motion.translation() = Eigen::Vector3d(0.02, 0, 0.5);
  const Eigen::Isometry3d cur_from_prev = motion.inverse();
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(-1, 1), uz(3, 30), u01(0, 1);
  std::normal_distribution<float> noise(0, 0.5f);
  FeatureSet prev, cur;
  while (cur.size() < 1000) {
    const Eigen::Vector3d p(u(gen) * 8, u(gen) * 3, uz(gen));
    const Eigen::Vector3d q = cur_from_prev * p;
    const cv::Point2f uv(static_cast<float>(k.fx * q.x() / q.z() + k.cx),
                         static_cast<float>(k.fy * q.y() / q.z() + k.cy));
    if (uv.x < 0 || uv.y < 0 || uv.x >= k.width || uv.y >= k.height) continue;
    Feature a;
    a.id = static_cast<int64_t>(prev.size());
    a.has_point = true;
    a.cam_point = p;
    prev.features.push_back(a);
    Feature b = a;
    b.tracked = true;
    b.left = u01(gen) < 0.3 ? cv::Point2f(static_cast<float>(u01(gen) * k.width),
                                          static_cast<float>(u01(gen) * k.height))
                            : uv + cv::Point2f(noise(gen), noise(gen));
    cur.features.push_back(b);
  }
  StereoFrame frame;
  frame.calibration = &calib;
  EstimatorInput in;
  in.frame = &frame;
  in.prev = &prev;
  in.cur = &cur;
  auto est = Create<Estimator>("pnp_ransac");
  MotionEstimate m;
  for (auto _ : state) {
    m = est->Estimate(in);
    benchmark::DoNotOptimize(m.cam_prev_from_cam_cur);
  }
  state.counters["inliers"] = m.inliers;
  state.counters["valid"] = m.valid;
}

#ifdef SB_METHODS_HAVE_ICP_MAP
// icp_map on a corridor drive: each iteration is one new frame (tracked points kept, lost ones
// replaced), so the map grows to its steady size as a run's would. The cost depends on the
// number of 3D points, not the image size: `points` per frame.
void BM_IcpMap(benchmark::State& state, int points) {
  std::mt19937 gen(8);
  std::uniform_real_distribution<double> ux(-3, 3), uy(-1.5, 1.5), uz(0, 200);
  std::vector<Eigen::Vector3d> world(60000);
  for (auto& w : world) w = Eigen::Vector3d(ux(gen), uy(gen), uz(gen));
  std::normal_distribution<double> noise(0, 0.01);
  auto est = Create<Estimator>("icp_map");
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  std::vector<int> kept;
  FeatureSet prev, cur;
  int valid = 0, frames = 0;
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.translation() = Eigen::Vector3d(0, 0, 0.2);
  for (auto _ : state) {
    state.PauseTiming();
    truth = truth * step;
    const Eigen::Isometry3d cam_from_first = truth.inverse();
    auto visible = [&](int i) {
      const Eigen::Vector3d p = cam_from_first * world[i];
      return p.z() > 0.5 && p.z() < 12 && std::abs(p.x()) < 0.8 * p.z() &&
             std::abs(p.y()) < 0.6 * p.z();
    };
    std::vector<int> chosen;
    std::vector<char> taken(world.size(), 0);
    for (int i : kept) {
      if (visible(i)) {
        chosen.push_back(i);
        taken[i] = 1;
      }
    }
    for (int i = 0; i < static_cast<int>(world.size()) && static_cast<int>(chosen.size()) < points;
         ++i) {
      if (!taken[i] && visible(i)) chosen.push_back(i);
    }
    kept = chosen;
    cur.clear();
    for (int i : chosen) {
      Feature f;
      f.id = i;
      f.has_point = true;
      f.cam_point = cam_from_first * world[i] + Eigen::Vector3d(noise(gen), noise(gen), noise(gen));
      cur.features.push_back(f);
    }
    EstimatorInput in;
    in.prev = &prev;
    in.cur = &cur;
    if (frames > 0) in.cam_prev_from_cam_cur_prior = step;
    state.ResumeTiming();
    const MotionEstimate m = est->Estimate(in);
    valid += m.valid;
    ++frames;
    state.PauseTiming();
    prev = cur;
    state.ResumeTiming();
  }
  state.counters["valid_fraction"] = frames ? static_cast<double>(valid) / frames : 0;
  state.counters["map_points"] = static_cast<double>(est->MapPoints().size());
}
#endif

void RegisterAll() {
  for (const Size& s : kSizes) {
    for (const char* name : {"orb", "fast", "akaze", "sift", "brisk"}) {
      benchmark::RegisterBenchmark((std::string("Detect/") + name + "/" + s.label).c_str(),
                                   BM_Detect, std::string(name), s)
          ->Unit(benchmark::kMillisecond);
    }
    for (const char* search : {"global", "row"}) {
      benchmark::RegisterBenchmark((std::string("RowDescriptor/") + search + "/" + s.label).c_str(),
                                   BM_RowDescriptor, s, search)
          ->Unit(benchmark::kMillisecond);
    }
    benchmark::RegisterBenchmark((std::string("EpipolarPredicted/") + s.label).c_str(),
                                 BM_EpipolarPredicted, s)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((std::string("DescriptorTracker/") + s.label).c_str(),
                                 BM_DescriptorTracker, s)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((std::string("PnpRansac/1000pts/") + s.label).c_str(),
                                 BM_PnpRansac, s)
        ->Unit(benchmark::kMillisecond);
  }
#ifdef SB_METHODS_HAVE_ICP_MAP
  for (int points : {500, 1500}) {
    benchmark::RegisterBenchmark(("IcpMap/" + std::to_string(points) + "pts").c_str(), BM_IcpMap,
                                 points)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(300);
  }
#endif
}

}  // namespace
}  // namespace stereobench

int main(int argc, char** argv) {
  stereobench::RegisterAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
