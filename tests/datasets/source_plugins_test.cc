// The `native` and `synthetic` source plugins, loaded through the real plugin loader.
#include "stereobench/datasets/native_format.h"
#include "stereobench/datasets/synthetic.h"
#include "stereobench/error.h"
#include "stereobench/host/loader.h"
#include "stereobench/kinematics.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

namespace stereobench {
namespace {

namespace fs = std::filesystem;
using testing_util::SmallOptions;
using testing_util::TempDir;

PluginRegistry& Registry() {
  static PluginRegistry* reg = [] {
    auto* r = new PluginRegistry;
    r->Scan({testing_util::BuildDir() + "/lib/stereobench/plugins"});
    return r;
  }();
  return *reg;
}

TEST(NativeSourcePlugin, ReplaysAGeneratedSequence) {
  TempDir tmp;
  const datasets::SyntheticOptions o = SmallOptions("straight", 5, 5);
  datasets::GenerateSequence(o, tmp / "seq");
  ParamValues params;
  params.Set("on_error", std::string("skip"));
  auto source = Registry().Create<Source>("native", params, DefaultHostServices());
  source->Open(tmp / "seq");
  const SequenceInfo& info = source->Info();
  EXPECT_EQ(info.name, "straight-seed5");
  EXPECT_EQ(info.num_frames, 5);
  EXPECT_TRUE(info.has_groundtruth);
  EXPECT_TRUE(info.odometry_simulated);
  EXPECT_FALSE(info.odometry_note.empty());
  ASSERT_TRUE(info.robot.has_value());
  EXPECT_EQ(info.robot->wheel_base_m, o.wheel_base_m);
  EXPECT_EQ(info.calibration.rectified.width, 160);
  EXPECT_EQ(info.metadata.at("path"), fs::absolute(tmp / "seq").lexically_normal().string());
  SourceFrame frame;
  int n = 0;
  int64_t prev_t = std::numeric_limits<int64_t>::min();
  WheelOdometrySample last{};
  while (source->Next(&frame)) {
    EXPECT_EQ(frame.frame.left.size(), cv::Size(160, 120));
    EXPECT_EQ(frame.frame.right.type(), CV_8UC1);
    EXPECT_EQ(frame.frame.calibration->rectified.fx, info.calibration.rectified.fx);
    ASSERT_TRUE(frame.world_from_robot_gt.has_value());
    for (const auto& s : frame.odometry) {
      EXPECT_GT(s.t_ns, prev_t);
      EXPECT_LE(s.t_ns, frame.frame.t_ns);
    }
    if (n > 0) {
      // 5 encoder samples per 10 Hz frame; their motion is the frame-to-frame motion of the
      // ground truth (4 cm) scaled by this seed's encoder over-count (the feature-map paper's
      // experiment 5: 548 mm over the 4 m run, 13.7 %), within the counting noise.
      EXPECT_EQ(frame.odometry.size(), 5u);
      const Eigen::Isometry3d motion = IntegrateOdometry(*info.robot, last, frame.odometry);
      EXPECT_NEAR(motion.translation().x(), 0.04 * (1 + o.scale_error), 0.002);
    }
    if (!frame.odometry.empty()) last = frame.odometry.back();
    prev_t = frame.frame.t_ns;
    ++n;
  }
  EXPECT_EQ(n, 5);
  EXPECT_TRUE(source->Skipped().empty());
}

TEST(NativeSourcePlugin, ReportsTheBadFile) {
  TempDir tmp;
  datasets::GenerateSequence(SmallOptions("straight", 1, 2), tmp / "seq");
  fs::remove(tmp / "seq/left/000001.png");
  auto source = Registry().Create<Source>("native", ParamValues{}, DefaultHostServices());
  try {
    source->Open(tmp / "seq");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frames.csv:3"), std::string::npos) << e.what();
  }
}

TEST(SyntheticSourcePlugin, GeneratesOnceThenReadsFromTheCache) {
  TempDir cache;
  ParamValues params;
  params.Set("frames", int64_t{3});
  params.Set("width", int64_t{160});
  params.Set("height", int64_t{120});
  params.Set("cache_dir", cache.path());
  auto source = Registry().Create<Source>("synthetic", params, DefaultHostServices());
  source->Open("straight?seed=2&image_noise_sigma=0");
  const SequenceInfo& info = source->Info();
  EXPECT_EQ(info.name, "straight-seed2");
  EXPECT_EQ(info.num_frames, 3);
  EXPECT_EQ(info.metadata.at("scenario"), "straight");
  EXPECT_EQ(info.metadata.at("seed"), "2");
  EXPECT_EQ(info.metadata.at("generator_version"),
            std::to_string(datasets::kSyntheticGeneratorVersion));
  EXPECT_EQ(info.metadata.at("parameters.image_noise_sigma"), "0");
  EXPECT_TRUE(info.odometry_simulated);
  const std::string path = info.metadata.at("path");
  EXPECT_EQ(fs::path(path).parent_path(), fs::path(cache.path()) / "synthetic");
  SourceFrame frame;
  int n = 0;
  while (source->Next(&frame)) {
    ASSERT_TRUE(frame.world_from_robot_gt.has_value());
    // 0.4 m/s along x.
    EXPECT_NEAR(frame.world_from_robot_gt->translation().x(), 0.04 * n, 1e-9);
    ++n;
  }
  EXPECT_EQ(n, 3);

  // A second source with the same options reuses the directory; nothing temporary is left.
  const auto mtime = fs::last_write_time(fs::path(path) / "frames.csv");
  auto again = Registry().Create<Source>("synthetic", params, DefaultHostServices());
  again->Open("straight?seed=2&image_noise_sigma=0");
  EXPECT_EQ(again->Info().metadata.at("path"), path);
  EXPECT_EQ(fs::last_write_time(fs::path(path) / "frames.csv"), mtime);
  int entries = 0;
  for (const auto& e : fs::directory_iterator(fs::path(cache.path()) / "synthetic")) {
    EXPECT_EQ(e.path().filename().string().rfind(".tmp-", 0), std::string::npos) << e.path();
    ++entries;
  }
  EXPECT_EQ(entries, 1);

  // Another seed is another sequence.
  params.Set("seed", int64_t{3});
  auto other = Registry().Create<Source>("synthetic", params, DefaultHostServices());
  other->Open("lab-wall");
  EXPECT_EQ(other->Info().name, "lab-wall-seed3");
  EXPECT_NE(other->Info().metadata.at("path"), path);
}

// Two runs generating the same sequence at once, next to the leftovers of a killed run: both get
// the same complete sequence and nothing half-written is ever used.
TEST(SyntheticCache, ConcurrentAndKilledRunsNeverSeeHalfASequence) {
  TempDir cache;
  const datasets::SyntheticOptions o = SmallOptions("loop", 7, 3);
  const std::string leaf =
      datasets::SyntheticSequenceName(o) + "-" + datasets::SyntheticCacheKey(o);
  const fs::path killed = fs::path(cache.path()) / "synthetic" / (".tmp-" + leaf + "-1-0");
  fs::create_directories(killed / "left");
  testing_util::WriteAll((killed / "frames.csv").string(), "t_ns,left,right\n0,left/0");
  std::string paths[2];
  bool generated[2] = {false, false};
  std::thread a(
      [&] { paths[0] = datasets::EnsureSyntheticSequence(o, cache.path(), &generated[0]); });
  std::thread b(
      [&] { paths[1] = datasets::EnsureSyntheticSequence(o, cache.path(), &generated[1]); });
  a.join();
  b.join();
  EXPECT_EQ(paths[0], paths[1]);
  EXPECT_EQ(fs::path(paths[0]).filename().string(), leaf);
  // The generation lock: one of the two rendered it, the other waited and used it.
  EXPECT_NE(generated[0], generated[1]);
  datasets::NativeReader reader(paths[0]);
  EXPECT_EQ(reader.frames().size(), 3u);
  EXPECT_TRUE(reader.skipped().empty());
  // Only the final directory and the killed run's leftover remain.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(fs::path(cache.path()) / "synthetic")) {
    EXPECT_TRUE(e.path() == fs::path(paths[0]) || e.path() == killed) << e.path();
    ++entries;
  }
  EXPECT_EQ(entries, 2);
  // Once there, it is not generated again.
  bool again = true;
  EXPECT_EQ(datasets::EnsureSyntheticSequence(o, cache.path(), &again), paths[0]);
  EXPECT_FALSE(again);
}

TEST(SyntheticSourcePlugin, RejectsUnknownScenarioAndOptions) {
  TempDir cache;
  ParamValues params;
  params.Set("cache_dir", cache.path());
  auto source = Registry().Create<Source>("synthetic", params, DefaultHostServices());
  try {
    source->Open("maze");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("straight, lab-wall, loop, corridor"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(source->Open("loop?fov=3"), Error);
  EXPECT_THROW(source->Open("loop?frames"), Error);
}

}  // namespace
}  // namespace stereobench
