// `compare --executor slurm`: the runs of an experiment as one Slurm job array per invocation
// (sbatch --array), one task per (variant, sequence, repeat) still to do. Each task runs the child
// that the local executor runs (RunChildOptions in host/compare.h) into its own run folder, which
// it alone writes; the output folder must be on a file system that the nodes share.
//
// Layout, beside the local executor's (host/compare.h):
//   DIR/slurm/command.txt          the compare command (cwd, then one argument a line), for
//                                  `compare --collect DIR`
//   DIR/slurm/submissions.txt      one line per sbatch: "JOB_ID TASK_FILE"
//   DIR/slurm/tasks-N.txt          the N-th submission's task list: line i is array task i
//                                  (run folder, run key, frame-limit flag, child argv;
//                                  tab-separated)
//   DIR/slurm/job-N.sbatch         the script given to sbatch
//   DIR/slurm/logs/JOB_TASK.out    the task's own output (slurmstepd's messages: cancelled, OOM)
//   DIR/runs/.../slurm_task.txt    written by a task whose child ended: job, host, seconds,
//                                  reason
//
// A run is complete as for the local executor (manifest.yaml written last, run_key.txt equal):
// a task cancelled, pre-empted, requeued or killed part way leaves a folder without a manifest,
// which the next invocation runs again. A run that is not complete is reported with its task's
// Slurm state (TIMEOUT, OUT_OF_MEMORY, FAILED, CANCELLED, NODE_FAIL, ...) and the end of its log.
// States come from squeue while the task is queued or running, then from sacct, or, where Slurm
// keeps no accounting, from `scontrol show job` (which remembers a job for MinJobAge).
#ifndef STEREOBENCH_HOST_SLURM_EXECUTOR_H_
#define STEREOBENCH_HOST_SLURM_EXECUTOR_H_

#include "stereobench/host/compare.h"
#include "stereobench/host/experiment_config.h"

#include <map>
#include <string>
#include <vector>

namespace stereobench {

struct SlurmCompareOptions {
  // The experiment's `slurm:` block; CompareOptions::run_timeout_s, memory_limit_mb and jobs
  // (when > 0) take the place of its time_limit_s, memory_mb and max_running.
  SlurmExecutorOptions slurm;
  bool wait = true;      // false: submit, print the job id and return (--no-wait)
  bool dry_run = false;  // print the sbatch script and the task list; submit and write nothing
  bool collect = false;  // submit nothing: wait for what is queued, report the rest (--collect)
  bool quiet = false;    // no progress lines, no log tails
  bool progress_bar = false;  // a bar redrawn on stdout while waiting (stdout is a terminal)
  double poll_s = 2.0;        // squeue/sacct polling interval while waiting
  // The compare command, saved in DIR/slurm/command.txt for --collect (ignored when collecting).
  std::vector<std::string> command_args;
};

// A Slurm task's state as squeue, sacct or scontrol print it ("CANCELLED by 0" -> "CANCELLED").
struct SlurmTaskState {
  std::string state;
  std::string exit_code;  // "0:0", "4:0", "0:9"; "" when unknown
};
// Task states by "JOB_TASK" ("12_3") from `sacct -n -P -X -o JobID,State,ExitCode` output;
// array ranges ("12_[4-6%2]") give one entry per task.
std::map<std::string, SlurmTaskState> ParseSacctStates(const std::string& text);
// The same from `scontrol -o show job` output (ArrayJobId, ArrayTaskId, JobState, ExitCode).
std::map<std::string, SlurmTaskState> ParseScontrolStates(const std::string& text);
// True for the states of a task that has not ended (PENDING, RUNNING, COMPLETING, ...).
bool SlurmStateIsActive(const std::string& state);

// sbatch's --time for a limit of `seconds`: whole minutes, rounded up ("2" for 61 s).
std::string SlurmTimeLimit(double seconds);

// What a submission does: its tasks' runs (indices into `runs`) and the sbatch script.
struct SlurmSubmission {
  std::vector<size_t> runs;
  std::string task_file;
  std::string script_file;
  std::string tasks;   // the task list's text
  std::string script;  // the sbatch script's text
};
// The task list and script for `runs` (the n-th submission into options.out_dir).
SlurmSubmission BuildSlurmSubmission(const ExperimentConfig& experiment,
                                     const std::vector<CompareRun>& runs,
                                     const std::vector<size_t>& to_run,
                                     const CompareOptions& options,
                                     const SlurmCompareOptions& slurm, int n);

// The Slurm executor. Returns true with `result` filled (every run ok, skipped or failed with its
// reason) when the report can be written; false when it returned early (--dry-run, --no-wait),
// after printing what it did. Throws Error(kConfig) when sbatch refuses the job (its message),
// Error(kIo) when the output folder cannot be written.
bool RunCompareSlurm(const ExperimentConfig& experiment, const CompareOptions& options,
                     const SlurmCompareOptions& slurm, CompareResult* result);

// `compare --collect DIR [more flags]`: `args` with "--collect DIR" replaced by the command saved
// in DIR/slurm/command.txt (more flags after it); changes into the folder it was run from. Returns
// false when `args` has no --collect. Throws Error(kConfig) when DIR holds no saved command.
bool ExpandCollectArgs(std::vector<std::string>* args);

// The array task (`stereobench compare --slurm-task TASK_FILE`): runs line $SLURM_ARRAY_TASK_ID
// of the task list and returns the exit status of the task (0 when the run is ok).
int RunSlurmArrayTask(const std::string& task_file);

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_SLURM_EXECUTOR_H_
