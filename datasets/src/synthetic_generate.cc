// GenerateSequence: renders a scenario into the native format.
#include "stereobench/datasets/native_format.h"
#include "stereobench/datasets/synthetic.h"
#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <sys/file.h>
#include <sys/types.h>
#include <unistd.h>

namespace stereobench {
namespace datasets {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

uint64_t MixSeed(uint64_t seed, uint64_t frame, uint64_t side) {
  uint64_t h = seed * 0x9E3779B97F4A7C15ULL ^ (frame + 1) * 0xC2B2AE3D27D4EB4FULL ^
               (side + 1) * 0x165667B19E3779F9ULL;
  h ^= h >> 29;
  return h * 0xBF58476D1CE4E5B9ULL;
}

std::string OdometryNote(const SyntheticOptions& o) {
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "simulated encoders (%g ticks/rev, %g Hz): Gaussian noise %g ticks/sample, slip "
                "left %g right %g, scale error %g, bias %g/%g ticks/s, slip events %g/s of ~%g m",
                o.ticks_per_rev, o.odometry_hz, o.tick_noise_sigma, o.slip_left, o.slip_right,
                o.scale_error, o.bias_left_ticks_per_s, o.bias_right_ticks_per_s,
                o.slip_event_rate_hz, o.slip_event_m);
  std::string note = buf;
  if (o.scenario == "lab-wall") {
    note +=
        "; plus the per-step errors of the thesis's Table 2 (forward scale, heading drift and a "
        "sideways drift: dead reckoning reads x = 7/18/34/59 cm at locations 1-4 against the true "
        "0/6.5/12/18 cm)";
  }
  return note;
}

}  // namespace

GenerateStats GenerateSequence(const SyntheticOptions& options, const std::string& out_dir) {
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  const ScenarioPlan plan = BuildScenario(options);  // validates the options
  const StereoCalibration calib = SyntheticCalibration(options);
  const RobotModel robot = SyntheticRobot(options);

  NativeMetadata meta;
  meta.fields = {
      {"generator", "stereobench-synthetic"},
      {"generator_version", std::to_string(kSyntheticGeneratorVersion)},
      {"name", SyntheticSequenceName(options)},
      {"scenario", options.scenario},
      {"seed", std::to_string(options.seed)},
      {"cache_key", SyntheticCacheKey(options)},
      {"description", plan.description},
      {"groundtruth", "exact world_from_robot of the simulated robot"},
      {"odometry_simulated", "true"},
      {"odometry_note", OdometryNote(options)},
      {"notes", "images rendered by CPU ray casting of a procedurally textured world"},
  };
  const bool encoders = options.encoders != 0;
  if (!encoders) {
    // A vision-only sequence: no robot model, no odometry file (the runner then has no wheel
    // odometry, as kitti:...?simulate_encoders=false).
    for (auto& field : meta.fields) {
      if (field.first == "odometry_simulated") field.second = "false";
      if (field.first == "odometry_note") field.second = "no wheel encoders (encoders = 0)";
    }
  }
  meta.parameters = SyntheticOptionValues(options);
  NativeWriter writer(out_dir, calib, encoders ? std::optional<RobotModel>(robot) : std::nullopt,
                      meta);

  const int64_t last_t_ns = plan.frame_t_ns.back();
  // Without encoders the ground truth is still sampled at the encoder rate (and at each frame).
  std::vector<WheelOdometrySample> odometry = SimulateEncoders(plan, options, last_t_ns);
  size_t next_sample = 0;
  SyntheticRenderer renderer(calib.rectified, options);
  Eigen::Isometry3d left_from_right = Eigen::Isometry3d::Identity();
  left_from_right.translation().x() = options.baseline_m;
  const double phase = (options.seed % 1000) * 0.001 * 2.0 * M_PI;

  GenerateStats stats;
  cv::Mat left, right;
  for (size_t k = 0; k < plan.frame_t_ns.size(); ++k) {
    const int64_t t_ns = plan.frame_t_ns[k];
    // Encoder samples and ground truth up to this frame, ground truth at every sample time and
    // at the frame time.
    bool frame_pose_written = false;
    while (next_sample < odometry.size() && odometry[next_sample].t_ns <= t_ns) {
      const WheelOdometrySample& s = odometry[next_sample++];
      if (encoders) writer.AppendOdometry(s);
      writer.AppendGroundTruth({s.t_ns, PlanPoseAt(plan, s.t_ns)});
      frame_pose_written = s.t_ns == t_ns;
    }
    const Eigen::Isometry3d world_from_robot = PlanPoseAt(plan, t_ns);
    if (!frame_pose_written) writer.AppendGroundTruth({t_ns, world_from_robot});

    // The camera mount's shake moves the cameras, not the robot (identity without shake).
    const Eigen::Isometry3d world_from_left =
        world_from_robot * calib.robot_from_cam * CameraShake(options, t_ns);
    const double gain =
        1.0 + options.exposure_change * std::sin(2.0 * M_PI * t_ns * 1e-9 / 7.0 + phase);
    const auto render_start = std::chrono::steady_clock::now();
    renderer.Render(plan.world, world_from_left, gain, MixSeed(options.seed, k, 0), &left);
    renderer.Render(plan.world, world_from_left * left_from_right, gain,
                    MixSeed(options.seed, k, 1), &right);
    stats.render_seconds += Seconds(render_start);
    writer.AppendFrame(t_ns, left, right);
    ++stats.frames;
  }
  writer.Close();
  stats.seconds = Seconds(start);
  stats.cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  return stats;
}

}  // namespace datasets
}  // namespace stereobench

namespace stereobench {
namespace datasets {

std::string DefaultSyntheticCacheDir() {
  if (const char* d = std::getenv("STEREOBENCH_CACHE_DIR"); d != nullptr && *d != '\0') return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d != nullptr && *d != '\0') {
    return std::string(d) + "/stereobench";
  }
  if (const char* d = std::getenv("HOME"); d != nullptr && *d != '\0') {
    return std::string(d) + "/.cache/stereobench";
  }
  return "/tmp/stereobench-cache";
}

namespace {

namespace fs = std::filesystem;

// A generation's temporary folder left by a writer that is gone is removed once it has not been
// written for this long (or at once when its writer's pid is known dead, on this host).
constexpr auto kStaleTemporaryAge = std::chrono::hours(1);

std::string ThisHost() {
  char name[256] = {0};
  if (::gethostname(name, sizeof(name) - 1) != 0) return "";
  return name;
}

// The `key: value` of NativeWriter's INCOMPLETE marker (native_format.cc) inside `dir`, or "".
std::string MarkerField(const fs::path& dir, const std::string& key) {
  std::ifstream in(dir / "INCOMPLETE");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ": ", 0) == 0) return line.substr(key.size() + 2);
  }
  return "";
}

bool ProcessGone(const std::string& pid_text) {
  char* end = nullptr;
  const long pid = std::strtol(pid_text.c_str(), &end, 10);
  if (pid_text.empty() || *end != '\0' || pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

// Removes the ".tmp-*" folders of `parent` that killed generations left behind: those whose
// writer (named by the INCOMPLETE marker the writer puts in first) was a process of this host
// that no longer exists, and any not written for kStaleTemporaryAge. A generation in progress
// (its process alive, its frames.csv growing) is left alone.
void RemoveStaleTemporaries(const fs::path& parent) {
  std::error_code ec;
  const std::string host = ThisHost();
  const auto now = fs::file_time_type::clock::now();
  for (const fs::directory_entry& e : fs::directory_iterator(parent, ec)) {
    if (e.path().filename().string().rfind(".tmp-", 0) != 0) continue;
    std::error_code e_ec;
    if (!e.is_directory(e_ec)) continue;
    bool stale = !host.empty() && MarkerField(e.path(), "writer_host") == host &&
                 ProcessGone(MarkerField(e.path(), "writer_pid"));
    if (!stale) {
      auto newest = fs::last_write_time(e.path(), e_ec);
      if (e_ec) continue;
      for (const char* file : {"frames.csv", "INCOMPLETE"}) {
        std::error_code f_ec;
        const auto t = fs::last_write_time(e.path() / file, f_ec);
        if (!f_ec && t > newest) newest = t;
      }
      stale = now - newest > kStaleTemporaryAge;
    }
    if (stale) fs::remove_all(e.path(), e_ec);
  }
}

// An exclusive flock(2) on <cache>/locks/<leaf>.lock while it lives; none (and no error) where
// the lock file cannot be made or locked.
class GenerationLock {
 public:
  GenerationLock(const fs::path& dir, const std::string& leaf) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    fd_ = ::open((dir / (leaf + ".lock")).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) return;
    int r;
    do {
      r = ::flock(fd_, LOCK_EX);
    } while (r != 0 && errno == EINTR);
    if (r != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~GenerationLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  GenerationLock(const GenerationLock&) = delete;
  GenerationLock& operator=(const GenerationLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace

std::string EnsureSyntheticSequence(const SyntheticOptions& options, const std::string& cache_root,
                                    bool* generated) {
  ValidateSyntheticOptions(options);
  if (generated != nullptr) *generated = false;
  const fs::path parent = fs::path(cache_root) / "synthetic";
  const std::string leaf = SyntheticSequenceName(options) + "-" + SyntheticCacheKey(options);
  const fs::path final_dir = parent / leaf;
  if (fs::is_regular_file(final_dir / "frames.csv")) return final_dir.string();
  EnsureWritableDir(parent.string());
  // One generation at a time per sequence: a second process (a parallel run, an array task on
  // another node of a shared cache) waits for the first and then uses its sequence instead of
  // rendering it again. The lock is advisory and released by the system however its holder ends;
  // where the file system has no locks the atomic rename below still keeps readers safe.
  const GenerationLock lock(fs::path(cache_root) / "locks", leaf);
  if (fs::is_regular_file(final_dir / "frames.csv")) return final_dir.string();
  RemoveStaleTemporaries(parent);
  // A unique temporary name per process and call; a killed run leaves only a ".tmp-" directory
  // that no reader ever opens, and that a later generation removes (RemoveStaleTemporaries).
  static std::atomic<int> counter{0};
  const fs::path tmp_dir = parent / (".tmp-" + leaf + "-" + std::to_string(::getpid()) + "-" +
                                     std::to_string(counter++));
  std::error_code ec;
  fs::remove_all(tmp_dir, ec);
  try {
    GenerateSequence(options, tmp_dir.string());
  } catch (...) {
    fs::remove_all(tmp_dir, ec);
    throw;
  }
  if (std::rename(tmp_dir.c_str(), final_dir.c_str()) != 0) {
    const int err = errno;
    fs::remove_all(tmp_dir, ec);
    // Another process finished the same sequence first: use theirs (identical by construction).
    if (fs::is_regular_file(final_dir / "frames.csv")) return final_dir.string();
    throw Error(ErrorCode::kIo, final_dir.string() +
                                    ": cannot move the generated sequence into "
                                    "place: " +
                                    std::strerror(err));
  }
  if (generated != nullptr) *generated = true;
  return final_dir.string();
}

}  // namespace datasets
}  // namespace stereobench
