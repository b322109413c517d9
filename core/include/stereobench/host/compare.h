// Running an experiment (host/experiment_config.h): every (variant, sequence, repeat) as its own
// child process `stereobench run ... --quiet`, several at a time, with crash isolation.
//
// Layout of the output folder:
//   DIR/compare.lock                         held (flock) by the compare writing into DIR; it
//                                            says who that is (OutputFolderLock)
//   DIR/runs/<variant>/<sequence>[/rep-N]/   one run folder (manifest.yaml, trajectory.tum, ...)
//                                            plus log.txt (the child's stdout and stderr) and
//                                            run_key.txt (what the run was made from)
//
// A run whose folder holds manifest.yaml and a run_key.txt equal to the current key is skipped,
// so a re-run of an interrupted sweep resumes. The key hashes the resolved pipeline
// (PipelineToYaml), the canonical dataset spec (CanonicalDatasetSpec), the host's build
// fingerprint and the git revision.
//
// A child that exits non-zero, is killed by a signal, runs past the timeout (it is then killed
// with SIGKILL), spends longer than the frame limit on one frame (the child stops itself, naming
// the frame and plugin) or runs out of the memory limit (RLIMIT_AS) fails that run only; the
// sweep goes on, and the outcome names the reason.
#ifndef STEREOBENCH_HOST_COMPARE_H_
#define STEREOBENCH_HOST_COMPARE_H_

#include "stereobench/host/experiment_config.h"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace stereobench {

// "SIGSEGV", "SIGKILL", ...; "signal N" for others.
std::string SignalName(int signal);

// ---------------------------------------------------------------------------------------------
// Child processes.

struct ChildOptions {
  std::vector<std::string> argv;  // argv[0] is the program's path (execv, no PATH search)
  std::string log_path;           // stdout and stderr go here (truncated); "" = inherited
  double timeout_s = 0.0;         // wall-clock limit, s; 0 = none
  int64_t memory_limit_mb = 0;    // RLIMIT_AS of the child, MB; 0 = none
  // The child was given a per-frame limit (stereobench run --frame-timeout): its exit code 7
  // then reads as a timeout, with the frame and plugin from its log.
  bool frame_timeout = false;
};

struct ChildResult {
  enum class Status {
    kExited,    // exited by itself; see exit_code
    kSignaled,  // killed by a signal it did not ask for; see signal
    kTimeout,   // killed by us with SIGKILL after timeout_s, or stopped by its frame limit
    kMemory,    // failed and its log shows an allocation failure under memory_limit_mb
  };
  Status status = Status::kExited;
  int exit_code = -1;  // when kExited (127: exec failed)
  int signal = 0;      // when kSignaled
  double seconds = 0.0;
  int64_t max_rss_kb = 0;
  bool ok() const { return status == Status::kExited && exit_code == 0; }
  // "" when ok; else "exit code 4: <last line of the log>", "killed by SIGSEGV",
  // "timeout (killed after 5 s)", "memory (over the 512 MB limit: std::bad_alloc)".
  std::string reason;
};

// Starts a child (fork + execv); when this process dies the child gets SIGKILL. Between fork and
// exec only async-signal-safe calls are made. Throws Error(kIo) when the log cannot be opened or
// fork fails.
class ChildProcess {
 public:
  explicit ChildProcess(ChildOptions options);
  ~ChildProcess();  // kills and reaps a child still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // Non-blocking: returns true once the child has ended (killing it first when past its
  // timeout) and fills `result`.
  bool Poll(ChildResult* result);
  // Blocks until the child ends.
  ChildResult Wait();
  int pid() const { return pid_; }

 private:
  ChildResult Finish(int wait_status, int64_t max_rss_kb);

  ChildOptions options_;
  int pid_ = -1;
  int64_t start_ns_ = 0;
  bool killed_for_timeout_ = false;
};

// The path of the running executable (/proc/self/exe). Throws Error(kInternal) when unknown.
std::string SelfExecutable();

// What a report needs from a run folder's manifest.yaml (host/run_outputs.h).
struct RunManifestSummary {
  std::string dataset_name;   // dataset.name
  std::string odometry_note;  // dataset.odometry_note; "" when the odometry was not simulated
  int64_t frames = 0;         // result.frames
  double wall_s = 0.0;        // result.wall_s
};
// Throws Error(kInput) naming the file when it cannot be read or parsed.
RunManifestSummary ReadRunManifest(const std::string& run_dir);

// ---------------------------------------------------------------------------------------------
// The output folder's lock.

// One compare at a time in an output folder: two sweeps into one folder would write their runs
// and reports over each other (report B showing A's numbers). An exclusive flock(2) on
// DIR/compare.lock, held while the object lives (the system releases it when the process ends,
// however it ends), with the holder written into the file: "pid 1234 on host lab-pc, experiment
// 'kim-table1' (pipelines/experiments/kim-table1.yaml), started 2024-05-01T10:00:00Z".
class OutputFolderLock {
 public:
  // Creates `dir` when missing and takes the lock; `experiment` describes the holder's sweep.
  // Throws Error(kConfig) (exit 2) naming the holder when another process holds it, Error(kIo)
  // naming the lock file when it cannot be created, locked or written.
  OutputFolderLock(const std::string& dir, const std::string& experiment);
  ~OutputFolderLock();  // empties the file and releases the lock
  OutputFolderLock(const OutputFolderLock&) = delete;
  OutputFolderLock& operator=(const OutputFolderLock&) = delete;

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

// ---------------------------------------------------------------------------------------------
// The sweep.

enum class RunState { kOk, kFailed, kSkipped };
const char* ToString(RunState state);  // "ok", "failed", "skipped"

struct CompareRun {
  size_t variant = 0;   // index into ExperimentConfig::variants
  size_t sequence = 0;  // index into ExperimentConfig::sequences
  int repeat = 0;       // 0-based
  std::string dir;      // the run folder
  std::string key;      // RunKey(...)
  // After the sweep:
  RunState state = RunState::kFailed;
  std::string reason;    // why it failed; "" otherwise
  double seconds = 0.0;  // wall time of the child (0 when skipped)
  // The results are usable (ok, or skipped because already complete).
  bool has_results() const { return state != RunState::kFailed; }
};

struct CompareOptions {
  std::string out_dir;                   // created if missing
  int jobs = 0;                          // runs at the same time; 0 = the number of CPUs
  int repeats = 0;                       // overrides the experiment's repeats when > 0
  std::vector<std::string> plugin_dirs;  // passed on to every run as --plugin-path
  double run_timeout_s = 0.0;            // per run, s; 0 = none
  double frame_timeout_s = 0.0;          // per frame of a run (run --frame-timeout), s; 0 = none
  int64_t memory_limit_mb = 0;           // per run (RLIMIT_AS), MB; 0 = none
  std::string executable;                // the stereobench program; "" = SelfExecutable()
  std::string git_revision = "unknown";  // of this build: part of the run key
  // Called (on the calling thread) once per run as it finishes or is skipped, with the number
  // of runs done so far and in all.
  std::function<void(const CompareRun& run, size_t done, size_t total)> on_finished;
};

struct CompareResult {
  std::string out_dir;
  int repeats = 1;
  std::vector<CompareRun> runs;  // in plan order: variant-major, then sequence, then repeat
  double wall_s = 0.0;
  size_t count(RunState state) const;
  // The run of (variant, sequence, repeat), or null.
  const CompareRun* Find(size_t variant, size_t sequence, int repeat) const;
};

// Hex digest (64-bit FNV-1a, 16 hex digits) of the resolved pipeline, the canonical dataset
// spec, HostBuildFingerprint() and `git_revision`.
std::string RunKey(const PipelineConfig& pipeline, const DatasetSpec& dataset,
                   const std::string& git_revision);

// The runs of an experiment, in plan order, with their folders and keys (nothing is run).
std::vector<CompareRun> PlanCompareRuns(const ExperimentConfig& experiment, int repeats,
                                        const std::string& out_dir,
                                        const std::string& git_revision);

// The order in which planned runs start: round-robin over the sequences, so that the first
// `jobs` runs use different sequences where there are enough of them. Indices into `runs`.
std::vector<size_t> StartOrder(const std::vector<CompareRun>& runs, size_t num_sequences);

// The run folder holds manifest.yaml and a run_key.txt equal to run.key: its results are whole.
bool RunIsComplete(const CompareRun& run);

// Readies a run's folder for its child: creates it, removes an old manifest.yaml first (so that
// a half-done run never reads as complete) and writes run_key.txt.
void PrepareRunFolder(const CompareRun& run);

// The child of one run, as every executor starts it: `EXE run PIPELINE --dataset SPEC --out DIR
// --quiet --force [--plugin-path D]... [--detect-threads 1] [--frame-timeout S]`, its log
// DIR/log.txt, with options.run_timeout_s and options.memory_limit_mb. `single_thread` adds
// --detect-threads 1 (the run shares its cores with other runs).
ChildOptions RunChildOptions(const ExperimentConfig& experiment, const CompareRun& run,
                             const CompareOptions& options, const std::string& exe,
                             bool single_thread);

// The last `max_bytes` of a file ("" when it cannot be read), and the last non-empty line of a
// text (cut to 300 bytes).
std::string FileTail(const std::string& path, size_t max_bytes);
std::string LastLine(const std::string& text);

// Runs every planned run that is not already complete, up to options.jobs at a time. A run starts
// only when no other run of its sequence is running, unless a run of that sequence has already
// finished (so each synthetic sequence is generated once, by the first run that needs it).
// Throws Error only for problems of the sweep itself (output folder, fork); a failing run is an
// outcome.
CompareResult RunCompare(const ExperimentConfig& experiment, const CompareOptions& options);

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_COMPARE_H_
