#include "stereobench/host/compare.h"

#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"
#include "stereobench/host_services.h"
#include "stereobench/plugin.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <ctime>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace stereobench {
namespace {

namespace fs = std::filesystem;

}  // namespace

std::string FileTail(const std::string& path, size_t max_bytes) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return "";
  const std::streamoff size = in.tellg();
  const std::streamoff start = size > static_cast<std::streamoff>(max_bytes)
                                   ? size - static_cast<std::streamoff>(max_bytes)
                                   : 0;
  in.seekg(start);
  std::string text(static_cast<size_t>(size - start), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  return text;
}

std::string LastLine(const std::string& text) {
  size_t end = text.find_last_not_of("\r\n \t");
  if (end == std::string::npos) return "";
  const size_t begin = text.rfind('\n', end);
  std::string line = text.substr(begin == std::string::npos ? 0 : begin + 1,
                                 end + 1 - (begin == std::string::npos ? 0 : begin + 1));
  if (line.size() > 300) line = line.substr(0, 297) + "...";
  return line;
}

namespace {

// What a process that ran out of address space leaves in its log: C++ (std::bad_alloc, also
// through std::terminate), OpenCV's and GDAL's allocators, glibc, the dynamic loader (a library
// that cannot be mapped: plugins are then refused) and errno texts. Matched case-insensitively.
bool LooksLikeOutOfMemory(const std::string& log_tail, std::string* what) {
  static const char* kPatterns[] = {
      "bad_alloc",     "insufficient memory", "failed to allocate",   "cannot allocate memory",
      "out of memory", "memory exhausted",    "failed to map segment"};
  std::string lower = log_tail;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* p : kPatterns) {
    if (lower.find(p) != std::string::npos) {
      *what = p;
      return true;
    }
  }
  return false;
}

std::string FormatSeconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", s);
  return buf;
}

uint64_t Fnv1a(const std::string& text, uint64_t hash = 14695981039346656037ull) {
  for (unsigned char c : text) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  return hash;
}

}  // namespace

bool RunIsComplete(const CompareRun& run) {
  std::error_code ec;
  if (!fs::is_regular_file(run.dir + "/manifest.yaml", ec)) return false;
  std::ifstream in(run.dir + "/run_key.txt");
  std::string key;
  return static_cast<bool>(in >> key) && key == run.key;
}

void PrepareRunFolder(const CompareRun& run) {
  EnsureWritableDir(run.dir);
  // The old manifest goes first, so that a half-done run is never taken for a complete one.
  std::error_code ec;
  fs::remove(run.dir + "/manifest.yaml", ec);
  WriteFileAtomic(run.dir + "/run_key.txt", run.key + "\n");
}

ChildOptions RunChildOptions(const ExperimentConfig& experiment, const CompareRun& run,
                             const CompareOptions& options, const std::string& exe,
                             bool single_thread) {
  const ExperimentVariant& variant = experiment.variants[run.variant];
  const ExperimentSequence& sequence = experiment.sequences[run.sequence];
  ChildOptions child;
  // --force: the folder holds the sweep's own log.txt and run_key.txt beside the run's files.
  child.argv = {exe,     "run",   variant.path, "--dataset", sequence.resolved_spec,
                "--out", run.dir, "--quiet",    "--force"};
  for (const std::string& d : options.plugin_dirs) {
    child.argv.push_back("--plugin-path");
    child.argv.push_back(d);
  }
  if (single_thread) {
    // Several runs already share the cores; a thread of each run's own for the right image's
    // detection would only contend with them (kim-table1 with 2 jobs on 2 cores: proposed
    // 24-28 against 22 ms a frame).
    child.argv.push_back("--detect-threads");
    child.argv.push_back("1");
  }
  child.log_path = run.dir + "/log.txt";
  if (options.frame_timeout_s > 0) {
    child.argv.push_back("--frame-timeout");
    child.argv.push_back(FormatSeconds(options.frame_timeout_s));
    child.frame_timeout = true;
  }
  child.timeout_s = options.run_timeout_s;
  child.memory_limit_mb = options.memory_limit_mb;
  return child;
}

std::string SignalName(int signal) {
  switch (signal) {
    case SIGSEGV:
      return "SIGSEGV";
    case SIGABRT:
      return "SIGABRT";
    case SIGBUS:
      return "SIGBUS";
    case SIGFPE:
      return "SIGFPE";
    case SIGILL:
      return "SIGILL";
    case SIGKILL:
      return "SIGKILL";
    case SIGTERM:
      return "SIGTERM";
    case SIGINT:
      return "SIGINT";
    case SIGHUP:
      return "SIGHUP";
    case SIGPIPE:
      return "SIGPIPE";
    case SIGQUIT:
      return "SIGQUIT";
    case SIGTRAP:
      return "SIGTRAP";
    case SIGXCPU:
      return "SIGXCPU";
    case SIGXFSZ:
      return "SIGXFSZ";
    case SIGSYS:
      return "SIGSYS";
    default:
      return "signal " + std::to_string(signal);
  }
}

std::string SelfExecutable() {
  char self[4096];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) throw Error(ErrorCode::kInternal, "cannot locate the running executable");
  self[n] = '\0';
  return self;
}

ChildProcess::ChildProcess(ChildOptions options) : options_(std::move(options)) {
  if (options_.argv.empty()) throw Error(ErrorCode::kInternal, "ChildProcess: empty argv");
  // Everything the child needs is prepared before fork: after it, only async-signal-safe calls.
  int log_fd = -1;
  if (!options_.log_path.empty()) {
    log_fd = ::open(options_.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (log_fd < 0) {
      throw Error(ErrorCode::kIo,
                  options_.log_path + ": cannot open the log: " + std::strerror(errno));
    }
  }
  const int null_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  std::vector<char*> argv;
  for (std::string& a : options_.argv) argv.push_back(a.data());
  argv.push_back(nullptr);
  rlimit limit{};
  limit.rlim_cur = limit.rlim_max = static_cast<rlim_t>(options_.memory_limit_mb) * 1024 * 1024;
  const bool set_limit = options_.memory_limit_mb > 0;
  const pid_t parent = ::getpid();

  start_ns_ = SteadyNowNs();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // The child dies with the sweep (a killed `compare` leaves no runs behind).
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    if (null_fd >= 0) ::dup2(null_fd, 0);
    if (log_fd >= 0) {
      ::dup2(log_fd, 1);
      ::dup2(log_fd, 2);
    }
    if (set_limit) ::setrlimit(RLIMIT_AS, &limit);
    ::execv(argv[0], argv.data());
    static const char kMessage[] = "stereobench compare: cannot execute the run program\n";
    [[maybe_unused]] const ssize_t w = ::write(2, kMessage, sizeof(kMessage) - 1);
    ::_exit(127);
  }
  const int fork_errno = errno;
  if (log_fd >= 0) ::close(log_fd);
  if (null_fd >= 0) ::close(null_fd);
  if (pid < 0)
    throw Error(ErrorCode::kIo, std::string("fork failed: ") + std::strerror(fork_errno));
  pid_ = pid;
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
}

bool ChildProcess::Poll(ChildResult* result) {
  if (pid_ <= 0) return false;
  int status = 0;
  rusage usage{};
  pid_t r = ::wait4(pid_, &status, WNOHANG, &usage);
  if (r == 0 && options_.timeout_s > 0 && (SteadyNowNs() - start_ns_) * 1e-9 > options_.timeout_s) {
    ::kill(pid_, SIGKILL);
    killed_for_timeout_ = true;
    r = ::wait4(pid_, &status, 0, &usage);
  }
  if (r == 0) return false;
  if (r < 0 && errno == EINTR) return false;
  pid_ = -1;
  *result = Finish(status, usage.ru_maxrss);
  return true;
}

ChildResult ChildProcess::Wait() {
  ChildResult result;
  while (!Poll(&result)) {
    const timespec pause{0, 10'000'000};
    ::nanosleep(&pause, nullptr);
  }
  return result;
}

ChildResult ChildProcess::Finish(int wait_status, int64_t max_rss_kb) {
  ChildResult r;
  r.seconds = (SteadyNowNs() - start_ns_) * 1e-9;
  r.max_rss_kb = max_rss_kb;
  const std::string tail =
      options_.log_path.empty() ? std::string() : FileTail(options_.log_path, 64 * 1024);
  if (killed_for_timeout_) {
    r.status = ChildResult::Status::kTimeout;
    r.signal = SIGKILL;
    r.reason = "timeout (killed with SIGKILL after " + FormatSeconds(options_.timeout_s) + " s)";
    return r;
  }
  if (WIFEXITED(wait_status)) {
    r.exit_code = WEXITSTATUS(wait_status);
    if (r.exit_code == 0) return r;
    if (options_.frame_timeout && r.exit_code == static_cast<int>(ErrorCode::kTimeout)) {
      // "stereobench run: frame 3 ran past the 2 s frame limit (--frame-timeout) in ...".
      std::string last = LastLine(tail);
      const size_t at = last.find("frame ");
      if (at != std::string::npos) last = last.substr(at);
      const size_t stop = last.rfind("; stopping");
      if (stop != std::string::npos) last.resize(stop);
      r.status = ChildResult::Status::kTimeout;
      r.reason = "timeout (" + (last.empty() ? std::string("frame limit") : last) + ")";
      return r;
    }
  } else if (WIFSIGNALED(wait_status)) {
    r.status = ChildResult::Status::kSignaled;
    r.signal = WTERMSIG(wait_status);
  }
  std::string what;
  if (options_.memory_limit_mb > 0 && LooksLikeOutOfMemory(tail, &what)) {
    r.status = ChildResult::Status::kMemory;
    r.reason =
        "memory (over the " + std::to_string(options_.memory_limit_mb) + " MB limit: " + what + ")";
    return r;
  }
  const std::string last = LastLine(tail);
  if (r.status == ChildResult::Status::kSignaled) {
    r.reason = "killed by " + SignalName(r.signal);
  } else {
    r.reason = "exit code " + std::to_string(r.exit_code);
    if (!last.empty()) r.reason += ": " + last;
  }
  return r;
}

RunManifestSummary ReadRunManifest(const std::string& run_dir) {
  const std::string path = run_dir + "/manifest.yaml";
  RunManifestSummary m;
  try {
    const YAML::Node root = YAML::LoadFile(path);
    if (const YAML::Node dataset = root["dataset"]) {
      if (dataset["name"]) m.dataset_name = dataset["name"].as<std::string>();
      if (dataset["odometry_note"]) m.odometry_note = dataset["odometry_note"].as<std::string>();
    }
    if (const YAML::Node r = root["result"]) {
      if (r["frames"]) m.frames = r["frames"].as<int64_t>();
      if (r["wall_s"]) m.wall_s = r["wall_s"].as<double>();
    }
  } catch (const YAML::Exception& e) {
    throw Error(ErrorCode::kInput, path + ": cannot read the run manifest: " + e.what());
  }
  return m;
}

OutputFolderLock::OutputFolderLock(const std::string& dir, const std::string& experiment)
    : path_(dir + "/compare.lock") {
  EnsureWritableDir(dir);
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw Error(ErrorCode::kIo, path_ + ": cannot open the lock file: " + std::strerror(errno));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int lock_errno = errno;
    // The holder wrote who it is right after taking the lock.
    std::string holder(4096, '\0');
    const ssize_t n = ::pread(fd_, holder.data(), holder.size(), 0);
    holder.resize(n > 0 ? static_cast<size_t>(n) : 0);
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
    ::close(fd_);
    fd_ = -1;
    if (lock_errno != EWOULDBLOCK) {
      throw Error(ErrorCode::kIo, path_ + ": cannot lock: " + std::strerror(lock_errno));
    }
    throw Error(ErrorCode::kConfig,
                dir + ": in use by another compare (" +
                    (holder.empty() ? std::string("it has not said who it is yet") : holder) +
                    "; lock " + path_ + "): wait for it to end, or choose another --out");
  }
  char host[256] = "unknown";
  if (::gethostname(host, sizeof(host)) != 0) std::snprintf(host, sizeof(host), "unknown");
  host[sizeof(host) - 1] = '\0';
  char started[64];
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  ::gmtime_r(&now, &utc);
  std::strftime(started, sizeof(started), "%Y-%m-%dT%H:%M:%SZ", &utc);
  const std::string text = "pid " + std::to_string(::getpid()) + " on host " + host +
                           ", experiment " + experiment + ", started " + started + "\n";
  const auto fail = [this](const char* what) {
    const std::string reason = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw Error(ErrorCode::kIo, path_ + ": cannot " + what + ": " + reason);
  };
  if (::ftruncate(fd_, 0) != 0) fail("write the lock file");
  size_t written = 0;
  while (written < text.size()) {
    const ssize_t w =
        ::pwrite(fd_, text.data() + written, text.size() - written, static_cast<off_t>(written));
    if (w < 0 && errno == EINTR) continue;
    if (w == 0) errno = EIO;
    if (w <= 0) fail("write the lock file");
    written += static_cast<size_t>(w);
  }
}

OutputFolderLock::~OutputFolderLock() {
  if (fd_ < 0) return;
  // Emptied while still held: whoever takes it next writes itself in.
  [[maybe_unused]] const int truncated = ::ftruncate(fd_, 0);
  ::close(fd_);
}

const char* ToString(RunState state) {
  switch (state) {
    case RunState::kOk:
      return "ok";
    case RunState::kSkipped:
      return "skipped";
    default:
      return "failed";
  }
}

size_t CompareResult::count(RunState state) const {
  return static_cast<size_t>(std::count_if(
      runs.begin(), runs.end(), [state](const CompareRun& r) { return r.state == state; }));
}

const CompareRun* CompareResult::Find(size_t variant, size_t sequence, int repeat) const {
  for (const CompareRun& r : runs) {
    if (r.variant == variant && r.sequence == sequence && r.repeat == repeat) return &r;
  }
  return nullptr;
}

std::string RunKey(const PipelineConfig& pipeline, const DatasetSpec& dataset,
                   const std::string& git_revision) {
  // Separators keep "ab" + "c" apart from "a" + "bc".
  uint64_t h = Fnv1a("pipeline\n" + PipelineToYaml(pipeline));
  h = Fnv1a(std::string("\0dataset\n", 9) + CanonicalDatasetSpec(dataset), h);
  h = Fnv1a(std::string("\0build\n", 7) + HostBuildFingerprint(), h);
  h = Fnv1a(std::string("\0git\n", 5) + git_revision, h);
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::vector<CompareRun> PlanCompareRuns(const ExperimentConfig& experiment, int repeats,
                                        const std::string& out_dir,
                                        const std::string& git_revision) {
  std::vector<CompareRun> runs;
  for (size_t v = 0; v < experiment.variants.size(); ++v) {
    const ExperimentVariant& variant = experiment.variants[v];
    for (size_t s = 0; s < experiment.sequences.size(); ++s) {
      const ExperimentSequence& sequence = experiment.sequences[s];
      const std::string key = RunKey(variant.pipeline, sequence.dataset, git_revision);
      for (int r = 0; r < repeats; ++r) {
        CompareRun run;
        run.variant = v;
        run.sequence = s;
        run.repeat = r;
        run.dir = out_dir + "/runs/" + variant.dir_name + "/" + sequence.dir_name;
        if (repeats > 1) run.dir += "/rep-" + std::to_string(r + 1);
        run.key = key;
        runs.push_back(std::move(run));
      }
    }
  }
  return runs;
}

std::vector<size_t> StartOrder(const std::vector<CompareRun>& runs, size_t num_sequences) {
  // Queue per sequence in plan order, then take one from each sequence in turn.
  std::vector<std::vector<size_t>> by_sequence(num_sequences);
  for (size_t i = 0; i < runs.size(); ++i) {
    if (runs[i].sequence < num_sequences) by_sequence[runs[i].sequence].push_back(i);
  }
  std::vector<size_t> order;
  for (size_t round = 0; order.size() < runs.size(); ++round) {
    bool any = false;
    for (const std::vector<size_t>& q : by_sequence) {
      if (round < q.size()) {
        order.push_back(q[round]);
        any = true;
      }
    }
    if (!any) break;
  }
  return order;
}

CompareResult RunCompare(const ExperimentConfig& experiment, const CompareOptions& options) {
  const int64_t start_ns = SteadyNowNs();
  CompareResult result;
  result.out_dir = options.out_dir;
  result.repeats = options.repeats > 0 ? options.repeats : experiment.repeats;
  result.runs = PlanCompareRuns(experiment, result.repeats, options.out_dir, options.git_revision);
  EnsureWritableDir(options.out_dir);
  const std::string exe = options.executable.empty() ? SelfExecutable() : options.executable;
  const size_t jobs = options.jobs > 0 ? static_cast<size_t>(options.jobs)
                                       : std::max(1u, std::thread::hardware_concurrency());
  const size_t total = result.runs.size();
  size_t done = 0;

  std::vector<size_t> pending;
  for (size_t i : StartOrder(result.runs, experiment.sequences.size())) {
    CompareRun& run = result.runs[i];
    if (RunIsComplete(run)) {
      run.state = RunState::kSkipped;
      ++done;
      if (options.on_finished) options.on_finished(run, done, total);
    } else {
      pending.push_back(i);
    }
  }

  struct Running {
    size_t index;
    std::unique_ptr<ChildProcess> child;
  };
  std::vector<Running> running;
  std::vector<int> sequence_running(experiment.sequences.size(), 0);
  std::vector<bool> sequence_finished(experiment.sequences.size(), false);

  while (!pending.empty() || !running.empty()) {
    // Start what may start: a sequence runs once at a time until its first run has finished.
    while (running.size() < jobs) {
      const auto next = std::find_if(pending.begin(), pending.end(), [&](size_t i) {
        const size_t s = result.runs[i].sequence;
        return sequence_running[s] == 0 || sequence_finished[s];
      });
      if (next == pending.end()) break;
      const size_t i = *next;
      pending.erase(next);
      CompareRun& run = result.runs[i];
      PrepareRunFolder(run);
      ChildOptions child = RunChildOptions(experiment, run, options, exe, jobs > 1);
      running.push_back({i, std::make_unique<ChildProcess>(std::move(child))});
      ++sequence_running[run.sequence];
    }

    bool any_finished = false;
    for (size_t k = 0; k < running.size();) {
      ChildResult child_result;
      if (!running[k].child->Poll(&child_result)) {
        ++k;
        continue;
      }
      any_finished = true;
      CompareRun& run = result.runs[running[k].index];
      run.seconds = child_result.seconds;
      std::error_code ec;
      if (!child_result.ok()) {
        run.state = RunState::kFailed;
        run.reason = child_result.reason;
      } else if (!fs::is_regular_file(run.dir + "/manifest.yaml", ec)) {
        run.state = RunState::kFailed;
        run.reason = "exited with 0 but wrote no manifest.yaml";
      } else {
        run.state = RunState::kOk;
      }
      --sequence_running[run.sequence];
      sequence_finished[run.sequence] = true;
      ++done;
      if (options.on_finished) options.on_finished(run, done, total);
      running.erase(running.begin() + static_cast<std::ptrdiff_t>(k));
    }
    if (!any_finished && !running.empty()) {
      const timespec pause{0, 20'000'000};
      ::nanosleep(&pause, nullptr);
    }
  }
  result.wall_s = (SteadyNowNs() - start_ns) * 1e-9;
  return result;
}

}  // namespace stereobench
