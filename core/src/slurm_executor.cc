#include "stereobench/host/slurm_executor.h"

#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"
#include "stereobench/host_services.h"
#include "strings.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace stereobench {
namespace {

using internal::Trim;

namespace fs = std::filesystem;

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

struct CommandOutput {
  int exit_code = -1;
  std::string out;
};

// Runs `command` through /bin/sh; stdout (and stderr when `with_stderr`) captured.
CommandOutput Shell(const std::string& command, bool with_stderr) {
  CommandOutput r;
  FILE* pipe = ::popen((command + (with_stderr ? " 2>&1" : " 2>/dev/null")).c_str(), "r");
  if (pipe == nullptr) return r;
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0) r.out.append(buffer, n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::vector<std::string> SplitDroppingTrailingEmpty(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::string cell;
  std::stringstream ss(text);
  while (std::getline(ss, cell, sep)) out.push_back(cell);
  return out;
}

// "3", "4-6", "1,3,5-7%2" -> the task ids.
std::vector<long> ExpandTaskRange(std::string text) {
  std::vector<long> ids;
  if (!text.empty() && text.front() == '[') text = text.substr(1);
  if (!text.empty() && text.back() == ']') text.pop_back();
  text = text.substr(0, text.find('%'));
  for (const std::string& part : SplitDroppingTrailingEmpty(text, ',')) {
    char* end = nullptr;
    const long a = std::strtol(part.c_str(), &end, 10);
    if (end == part.c_str()) continue;
    long b = a;
    if (*end == '-') b = std::strtol(end + 1, nullptr, 10);
    for (long i = a; i <= b && i - a < 1000000; ++i) ids.push_back(i);
  }
  return ids;
}

std::string FirstWord(const std::string& s) {
  const std::string t = Trim(s);
  return t.substr(0, t.find(' '));
}

// "key: value" lines.
std::map<std::string, std::string> ReadFields(const std::string& path) {
  std::map<std::string, std::string> fields;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const size_t colon = line.find(": ");
    if (colon != std::string::npos) fields[line.substr(0, colon)] = line.substr(colon + 2);
  }
  return fields;
}

std::string SlurmDir(const std::string& out_dir) { return out_dir + "/slurm"; }

struct PastTask {
  std::string job;  // "12_3"
  std::string log;  // the task's own output
};

// Run folder -> its latest task, from DIR/slurm/submissions.txt and the task lists.
std::map<std::string, PastTask> ReadPastTasks(const std::string& out_dir,
                                              std::vector<std::string>* jobs, int* submissions) {
  std::map<std::string, PastTask> past;
  std::ifstream in(SlurmDir(out_dir) + "/submissions.txt");
  std::string line;
  *submissions = 0;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string job, task_file;
    if (!(ls >> job >> task_file)) continue;
    // Job ids go into squeue/sacct/scontrol command lines: digits only, whatever the file holds.
    if (job.empty() || !std::all_of(job.begin(), job.end(),
                                    [](unsigned char c) { return std::isdigit(c) != 0; })) {
      continue;
    }
    ++*submissions;
    jobs->push_back(job);
    std::ifstream tasks(task_file);
    std::string task;
    for (int i = 0; std::getline(tasks, task); ++i) {
      const std::string dir = task.substr(0, task.find('\t'));
      const std::string id = job + "_" + std::to_string(i);
      past[dir] = {id, SlurmDir(out_dir) + "/logs/" + id + ".out"};
    }
  }
  return past;
}

// The states of every task of `jobs`: squeue for the queued and running ones, then sacct, or
// scontrol where sacct has nothing (no accounting storage).
std::map<std::string, SlurmTaskState> QueryStates(const std::vector<std::string>& jobs) {
  std::map<std::string, SlurmTaskState> states;
  if (jobs.empty()) return states;
  std::string list;
  for (const std::string& j : jobs) list += (list.empty() ? "" : ",") + j;
  const CommandOutput sacct =
      Shell("sacct -n -P -X -j " + list + " -o JobID,State,ExitCode", false);
  if (sacct.exit_code == 0) states = ParseSacctStates(sacct.out);
  if (states.empty()) {
    for (const std::string& j : jobs) {
      const CommandOutput sc = Shell("scontrol -o show job " + j, false);
      if (sc.exit_code == 0) {
        for (auto& [k, v] : ParseScontrolStates(sc.out)) states[k] = v;
      }
    }
  }
  // squeue is the controller's live view: it wins for the tasks it still lists.
  const CommandOutput squeue = Shell("squeue -h -r -j " + list + " -o '%i|%T'", false);
  if (squeue.exit_code == 0) {
    for (const std::string& row : SplitDroppingTrailingEmpty(squeue.out, '\n')) {
      const size_t bar = row.find('|');
      if (bar == std::string::npos) continue;
      const std::string id = Trim(row.substr(0, bar));
      const std::string state = FirstWord(row.substr(bar + 1));
      const size_t underscore = id.find('_');
      if (underscore == std::string::npos) continue;
      for (long t : ExpandTaskRange(id.substr(underscore + 1))) {
        SlurmTaskState& s = states[id.substr(0, underscore) + "_" + std::to_string(t)];
        s.state = state;
      }
    }
  }
  return states;
}

// The last `lines` non-empty lines of a file.
std::vector<std::string> TailLines(const std::string& path, size_t lines) {
  std::vector<std::string> out;
  for (const std::string& l : SplitDroppingTrailingEmpty(FileTail(path, 8192), '\n')) {
    if (!Trim(l).empty()) out.push_back(l.size() > 300 ? l.substr(0, 297) + "..." : l);
  }
  if (out.size() > lines) out.erase(out.begin(), out.end() - static_cast<std::ptrdiff_t>(lines));
  return out;
}

// The outcome of a run whose task has ended, or that never ran in Slurm.
void Conclude(CompareRun* run, const std::string& job, const std::string& task_log,
              const SlurmTaskState* state, const SlurmCompareOptions& slurm,
              const CompareOptions& options) {
  std::error_code ec;
  if (RunIsComplete(*run)) {
    run->state = RunState::kOk;
    run->reason.clear();
  } else {
    run->state = RunState::kFailed;
    const std::map<std::string, std::string> task = ReadFields(run->dir + "/slurm_task.txt");
    const auto field = [&](const char* k) {
      const auto it = task.find(k);
      return it != task.end() && task.at("job") == job ? it->second : std::string();
    };
    const std::string task_reason = task.count("job") != 0 ? field("reason") : "";
    std::string name = state == nullptr || state->state.empty() ? "UNKNOWN" : state->state;
    std::string detail = "Slurm job " + job;
    // Where memory is enforced by polling (JobAcctGatherParams=OverMemoryKill, no cgroup),
    // slurmstepd kills the task but Slurm records it FAILED or CANCELLED; its log says why.
    if (name == "FAILED" || name == "CANCELLED") {
      std::string log = FileTail(task_log, 16384);
      std::transform(log.begin(), log.end(), log.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (log.find("exceeded job memory limit") != std::string::npos ||
          log.find("exceeded memory limit") != std::string::npos) {
        detail += ", Slurm state " + name + ", its log: exceeded memory limit";
        name = "OUT_OF_MEMORY";
      }
    }
    if (name == "TIMEOUT" && options.run_timeout_s + slurm.slurm.time_limit_s > 0) {
      detail += ", --time=" + SlurmTimeLimit(options.run_timeout_s > 0 ? options.run_timeout_s
                                                                       : slurm.slurm.time_limit_s);
    } else if (name == "OUT_OF_MEMORY") {
      const int64_t mb =
          options.memory_limit_mb > 0 ? options.memory_limit_mb : slurm.slurm.memory_mb;
      if (mb > 0) detail += ", --mem=" + std::to_string(mb) + "M";
    } else if (name != "CANCELLED" && state != nullptr && !state->exit_code.empty() &&
               state->exit_code != "0:0") {
      detail += ", exit code " + state->exit_code;
    }
    if (job.empty()) {
      run->reason = "not run in Slurm yet (no task of this folder's submissions ran it)";
    } else if (state == nullptr || state->state.empty()) {
      run->reason = "UNKNOWN (" + detail + ": neither squeue, sacct nor scontrol knows it)";
    } else if (SlurmStateIsActive(name)) {
      run->reason = name + " (" + detail + ": not finished)";
    } else {
      run->reason = name + " (" + detail + ")";
    }
    std::string last = task_reason;
    if (last.empty()) last = LastLine(FileTail(run->dir + "/log.txt", 4096));
    if (name == "COMPLETED" && task_reason.empty()) last = "the run wrote no manifest.yaml";
    if (!last.empty() && !job.empty()) run->reason += ": " + last;
  }
  const std::map<std::string, std::string> task = ReadFields(run->dir + "/slurm_task.txt");
  const auto seconds = task.find("seconds");
  if (seconds != task.end() && task.count("job") != 0 && task.at("job") == job) {
    run->seconds = std::strtod(seconds->second.c_str(), nullptr);
  }
}

void DrawBar(size_t done, size_t total, size_t running, size_t pending) {
  constexpr int kWidth = 30;
  const int filled = total == 0 ? kWidth : static_cast<int>(kWidth * done / total);
  std::printf("\r[%s%s] %zu/%zu runs, %zu running, %zu queued\033[K",
              std::string(static_cast<size_t>(filled), '#').c_str(),
              std::string(static_cast<size_t>(kWidth - filled), '.').c_str(), done, total, running,
              pending);
  std::fflush(stdout);
}

std::string SavedCommandPath(const std::string& out_dir) {
  return SlurmDir(out_dir) + "/command.txt";
}

}  // namespace

std::map<std::string, SlurmTaskState> ParseSacctStates(const std::string& text) {
  std::map<std::string, SlurmTaskState> states;
  for (const std::string& row : SplitDroppingTrailingEmpty(text, '\n')) {
    const std::vector<std::string> cells = SplitDroppingTrailingEmpty(row, '|');
    if (cells.size() < 2) continue;
    const std::string id = Trim(cells[0]);
    const size_t underscore = id.find('_');
    if (underscore == std::string::npos || id.find('.') != std::string::npos) continue;
    SlurmTaskState s{FirstWord(cells[1]), cells.size() > 2 ? Trim(cells[2]) : ""};
    for (long t : ExpandTaskRange(id.substr(underscore + 1))) {
      states[id.substr(0, underscore) + "_" + std::to_string(t)] = s;
    }
  }
  return states;
}

std::map<std::string, SlurmTaskState> ParseScontrolStates(const std::string& text) {
  std::map<std::string, SlurmTaskState> states;
  for (const std::string& record : SplitDroppingTrailingEmpty(text, '\n')) {
    std::map<std::string, std::string> f;
    std::istringstream words(record);
    std::string word;
    while (words >> word) {
      const size_t eq = word.find('=');
      if (eq != std::string::npos) f.emplace(word.substr(0, eq), word.substr(eq + 1));
    }
    if (f.count("ArrayJobId") == 0 || f.count("ArrayTaskId") == 0 || f.count("JobState") == 0) {
      continue;
    }
    const SlurmTaskState s{f["JobState"], f["ExitCode"]};
    for (long t : ExpandTaskRange(f["ArrayTaskId"])) {
      states[f["ArrayJobId"] + "_" + std::to_string(t)] = s;
    }
  }
  return states;
}

bool SlurmStateIsActive(const std::string& state) {
  static const char* kActive[] = {"PENDING",     "RUNNING",   "CONFIGURING", "COMPLETING",
                                  "REQUEUED",    "RESIZING",  "SUSPENDED",   "REQUEUE_HOLD",
                                  "REQUEUE_FED", "SIGNALING", "STAGE_OUT",   "RESV_DEL_HOLD",
                                  "STOPPED"};
  return std::find(std::begin(kActive), std::end(kActive), state) != std::end(kActive);
}

std::string SlurmTimeLimit(double seconds) {
  return std::to_string(std::max<int64_t>(1, static_cast<int64_t>(std::ceil(seconds / 60.0))));
}

SlurmSubmission BuildSlurmSubmission(const ExperimentConfig& experiment,
                                     const std::vector<CompareRun>& runs,
                                     const std::vector<size_t>& to_run,
                                     const CompareOptions& options,
                                     const SlurmCompareOptions& slurm, int n) {
  SlurmSubmission sub;
  sub.runs = to_run;
  const std::string dir = SlurmDir(options.out_dir);
  sub.task_file = dir + "/tasks-" + std::to_string(n) + ".txt";
  sub.script_file = dir + "/job-" + std::to_string(n) + ".sbatch";
  const std::string exe = options.executable.empty() ? SelfExecutable() : options.executable;
  const SlurmExecutorOptions& s = slurm.slurm;
  // The task's child has its own cores only when it was given more than one.
  const bool single_thread = s.cpus_per_task <= 1;
  CompareOptions child_options = options;
  child_options.run_timeout_s = 0;    // Slurm's --time
  child_options.memory_limit_mb = 0;  // Slurm's --mem
  for (size_t i : to_run) {
    const CompareRun& run = runs[i];
    const ChildOptions child = RunChildOptions(experiment, run, child_options, exe, single_thread);
    std::vector<std::string> fields = {run.dir, run.key, child.frame_timeout ? "1" : "0"};
    fields.insert(fields.end(), child.argv.begin(), child.argv.end());
    std::string line;
    for (const std::string& f : fields) {
      if (f.find_first_of("\t\n\r") != std::string::npos) {
        throw Error(ErrorCode::kConfig, "'" + f +
                                            "': a path with a tab or a line break cannot go into "
                                            "a Slurm task list");
      }
      line += (line.empty() ? "" : "\t") + f;
    }
    sub.tasks += line + "\n";
  }
  const double time_s = options.run_timeout_s > 0 ? options.run_timeout_s : s.time_limit_s;
  const int64_t mem = options.memory_limit_mb > 0 ? options.memory_limit_mb : s.memory_mb;
  const int throttle = options.jobs > 0 ? options.jobs : s.max_running;
  char cwd[4096] = ".";
  if (::getcwd(cwd, sizeof(cwd)) == nullptr) std::snprintf(cwd, sizeof(cwd), ".");
  std::string array = "0-" + std::to_string(to_run.empty() ? 0 : to_run.size() - 1);
  if (throttle > 0) array += "%" + std::to_string(throttle);
  std::ostringstream sc;
  sc << "#!/bin/bash\n"
     << "# stereobench compare: experiment '" << experiment.name << "', " << to_run.size()
     << " run(s), one array task each.\n"
     << "# Task i runs line i of the task list (" << sub.task_file << ").\n"
     << "#SBATCH --job-name=sb-" << SafeFolderName(experiment.name) << "\n"
     << "#SBATCH --array=" << array << "\n"
     << "#SBATCH --ntasks=1\n"
     << "#SBATCH --chdir=" << cwd << "\n"
     << "#SBATCH --output=" << dir << "/logs/%A_%a.out\n";
  if (!s.partition.empty()) sc << "#SBATCH --partition=" << s.partition << "\n";
  if (!s.account.empty()) sc << "#SBATCH --account=" << s.account << "\n";
  if (s.cpus_per_task > 0) sc << "#SBATCH --cpus-per-task=" << s.cpus_per_task << "\n";
  if (time_s > 0) {
    sc << "# --time in whole minutes, from "
       << (options.run_timeout_s > 0 ? "--run-timeout" : "slurm.time_limit_s") << "\n"
       << "#SBATCH --time=" << SlurmTimeLimit(time_s) << "\n";
  }
  if (mem > 0) {
    sc << "# --mem from " << (options.memory_limit_mb > 0 ? "--memory-limit-mb" : "slurm.memory_mb")
       << "\n#SBATCH --mem=" << mem << "M\n";
  }
  for (const std::string& f : s.sbatch_flags) sc << "#SBATCH " << f << "\n";
  sc << "exec " << ShellQuote(exe) << " compare --slurm-task " << ShellQuote(sub.task_file) << "\n";
  sub.script = sc.str();
  return sub;
}

bool RunCompareSlurm(const ExperimentConfig& experiment, const CompareOptions& options,
                     const SlurmCompareOptions& slurm, CompareResult* result) {
  const int64_t start_ns = SteadyNowNs();
  result->out_dir = options.out_dir;
  result->repeats = options.repeats > 0 ? options.repeats : experiment.repeats;
  result->runs =
      PlanCompareRuns(experiment, result->repeats, options.out_dir, options.git_revision);
  const size_t total = result->runs.size();
  size_t done = 0;
  const auto finished = [&](const CompareRun& run, const std::vector<std::string>& tail) {
    ++done;
    if (slurm.progress_bar) std::printf("\r\033[K");
    if (options.on_finished) options.on_finished(run, done, total);
    if (!slurm.quiet) {
      for (const std::string& l : tail) std::printf("         | %s\n", l.c_str());
      std::fflush(stdout);
    }
  };
  const auto tail_of = [&](const CompareRun& run, const PastTask& task) {
    std::vector<std::string> lines;
    if (run.state != RunState::kFailed || slurm.quiet) return lines;
    for (const std::string& path : {run.dir + "/log.txt", task.log}) {
      const std::vector<std::string> t = TailLines(path, 4);
      if (t.empty()) continue;
      lines.push_back(path + ":");
      lines.insert(lines.end(), t.begin(), t.end());
    }
    return lines;
  };

  std::vector<std::string> jobs;
  int submissions = 0;
  std::map<std::string, PastTask> past = ReadPastTasks(options.out_dir, &jobs, &submissions);
  std::vector<size_t> incomplete;
  for (size_t i = 0; i < total; ++i) {
    CompareRun& run = result->runs[i];
    if (RunIsComplete(run)) {
      run.state = RunState::kSkipped;
      finished(run, {});
    } else {
      incomplete.push_back(i);
    }
  }
  std::map<std::string, SlurmTaskState> states;
  if (!incomplete.empty() && !jobs.empty()) states = QueryStates(jobs);
  const auto state_of = [&](const std::string& job) -> const SlurmTaskState* {
    const auto it = states.find(job);
    return it == states.end() ? nullptr : &it->second;
  };

  std::vector<size_t> waiting, to_submit;  // runs whose tasks are queued or running; to submit
  for (size_t i : incomplete) {
    CompareRun& run = result->runs[i];
    const auto p = past.find(run.dir);
    const SlurmTaskState* state = p == past.end() ? nullptr : state_of(p->second.job);
    if (state != nullptr && SlurmStateIsActive(state->state) && !slurm.dry_run) {
      waiting.push_back(i);
    } else if (slurm.collect) {
      Conclude(&run, p == past.end() ? "" : p->second.job, p == past.end() ? "" : p->second.log,
               state, slurm, options);
      finished(run, tail_of(run, p == past.end() ? PastTask{} : p->second));
    } else {
      if (p != past.end() && !slurm.quiet && !slurm.dry_run) {
        CompareRun before = run;
        Conclude(&before, p->second.job, p->second.log, state, slurm, options);
        std::printf("rerun   %s (before: %s)\n", run.dir.c_str(), before.reason.c_str());
      }
      to_submit.push_back(i);
    }
  }
  if (!waiting.empty() && !slurm.quiet) {
    std::printf("waiting for %zu run(s) already queued or running in Slurm\n", waiting.size());
  }

  if (!slurm.collect) {
    if (!slurm.dry_run) {
      // What --collect needs: where the command ran and its arguments.
      EnsureWritableDir(SlurmDir(options.out_dir) + "/logs");
      char cwd[4096] = ".";
      if (::getcwd(cwd, sizeof(cwd)) == nullptr) std::snprintf(cwd, sizeof(cwd), ".");
      std::string saved = std::string(cwd) + "\n";
      for (const std::string& a : slurm.command_args) saved += a + "\n";
      WriteFileAtomic(SavedCommandPath(options.out_dir), saved);
    }
    std::string job;
    if (!to_submit.empty()) {
      const SlurmSubmission sub = BuildSlurmSubmission(experiment, result->runs, to_submit, options,
                                                       slurm, submissions + 1);
      if (slurm.dry_run) {
        std::printf("%s", sub.script.c_str());
        std::printf("# --dry-run: nothing submitted. The task list %s would read:\n",
                    sub.task_file.c_str());
        for (const std::string& l : SplitDroppingTrailingEmpty(sub.tasks, '\n')) {
          if (l.empty()) continue;
          std::string shown = l;
          std::replace(shown.begin(), shown.end(), '\t', ' ');
          std::printf("#   %s\n", shown.c_str());
        }
        std::fflush(stdout);
        return false;
      }
      // Array indices run from 0 to MaxArraySize - 1: sbatch alone would only say "Invalid job
      // array specification".
      const CommandOutput config = Shell("scontrol show config", false);
      const size_t at = config.out.find("MaxArraySize");
      if (config.exit_code == 0 && at != std::string::npos) {
        const size_t eq = config.out.find('=', at);
        const long max_array =
            eq == std::string::npos ? 0 : std::strtol(config.out.c_str() + eq + 1, nullptr, 10);
        if (max_array > 0 && to_submit.size() > static_cast<size_t>(max_array)) {
          throw Error(ErrorCode::kConfig,
                      std::to_string(to_submit.size()) +
                          " runs to submit, but this cluster's MaxArraySize is " +
                          std::to_string(max_array) + " (array indices 0-" +
                          std::to_string(max_array - 1) +
                          "): split the experiment or ask for a larger MaxArraySize "
                          "(docs/cluster.md)");
        }
      }
      WriteFileAtomic(sub.task_file, sub.tasks);
      WriteFileAtomic(sub.script_file, sub.script);
      const CommandOutput r = Shell("sbatch --parsable " + ShellQuote(sub.script_file), true);
      job = Trim(r.out);
      job = job.substr(0, job.find(';'));  // "12;cluster"
      const bool numeric = !job.empty() && std::all_of(job.begin(), job.end(), [](unsigned char c) {
        return std::isdigit(c) != 0;
      });
      if (r.exit_code != 0 || !numeric) {
        throw Error(ErrorCode::kConfig, "sbatch refused the job array " + sub.script_file +
                                            " (exit " + std::to_string(r.exit_code) +
                                            "): " + Trim(r.out));
      }
      std::string lines;
      {
        std::ifstream in(SlurmDir(options.out_dir) + "/submissions.txt");
        lines.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      }
      WriteFileAtomic(SlurmDir(options.out_dir) + "/submissions.txt",
                      lines + job + " " + sub.task_file + "\n");
      jobs.push_back(job);
      for (size_t t = 0; t < to_submit.size(); ++t) {
        const std::string id = job + "_" + std::to_string(t);
        past[result->runs[to_submit[t]].dir] = {id,
                                                SlurmDir(options.out_dir) + "/logs/" + id + ".out"};
        waiting.push_back(to_submit[t]);
      }
      if (!slurm.quiet) {
        std::printf("submitted Slurm job %s: %zu run(s) as array tasks 0-%zu (%s)\n", job.c_str(),
                    to_submit.size(), to_submit.size() - 1, sub.script_file.c_str());
      }
    } else if (slurm.dry_run) {
      std::printf("# --dry-run: every run is complete or queued; nothing to submit\n");
      return false;
    }
    if (!slurm.wait) {
      if (slurm.quiet) {
        std::printf("%s\n", job.c_str());
      } else {
        std::printf(
            "--no-wait: %zu run(s) in Slurm; `stereobench compare --collect %s` waits for "
            "them and writes the report\n",
            waiting.size(), options.out_dir.c_str());
      }
      std::fflush(stdout);
      return false;
    }
  } else if (!slurm.wait) {
    for (size_t i : waiting) {
      CompareRun& run = result->runs[i];
      const PastTask& task = past[run.dir];
      Conclude(&run, task.job, task.log, state_of(task.job), slurm, options);
      finished(run, {});
    }
    waiting.clear();
  }
  std::fflush(stdout);

  // Wait: one line per run as its task ends. A task that no query knows (the controller busy
  // for a moment, or the job forgotten) is given up on after kMisses polls in a row, unless its
  // run is complete.
  constexpr int kMisses = 5;
  std::map<size_t, int> misses;
  while (!waiting.empty()) {
    const timespec pause{static_cast<time_t>(slurm.poll_s),
                         static_cast<long>(std::fmod(slurm.poll_s, 1.0) * 1e9)};
    ::nanosleep(&pause, nullptr);
    states = QueryStates(jobs);
    size_t running = 0;
    for (auto it = waiting.begin(); it != waiting.end();) {
      CompareRun& run = result->runs[*it];
      const PastTask& task = past[run.dir];
      const SlurmTaskState* state = state_of(task.job);
      if (state != nullptr && SlurmStateIsActive(state->state)) {
        if (state->state == "RUNNING") ++running;
        ++it;
        continue;
      }
      if (state == nullptr && !RunIsComplete(run) && ++misses[*it] < kMisses) {
        ++it;
        continue;
      }
      Conclude(&run, task.job, task.log, state, slurm, options);
      finished(run, tail_of(run, task));
      it = waiting.erase(it);
    }
    if (slurm.progress_bar && !waiting.empty()) {
      DrawBar(done, total, running, waiting.size() - running);
    }
  }
  if (slurm.progress_bar) std::printf("\r\033[K");
  std::fflush(stdout);
  result->wall_s = (SteadyNowNs() - start_ns) * 1e-9;
  return true;
}

bool ExpandCollectArgs(std::vector<std::string>* args) {
  const auto at = std::find(args->begin(), args->end(), "--collect");
  if (at == args->end()) return false;
  if (at + 1 == args->end()) throw Error(ErrorCode::kConfig, "--collect: expected a folder");
  const std::string dir = *(at + 1);
  const std::string path = SavedCommandPath(dir);
  std::ifstream in(path);
  std::string cwd;
  if (!in || !std::getline(in, cwd)) {
    throw Error(ErrorCode::kConfig, "--collect " + dir + ": no Slurm submission to collect (" +
                                        path + " is missing: `compare --executor slurm --out " +
                                        dir + "` writes it)");
  }
  std::vector<std::string> expanded;
  std::string a;
  while (std::getline(in, a)) expanded.push_back(a);
  expanded.insert(expanded.end(), args->begin(), at);
  expanded.insert(expanded.end(), at + 2, args->end());
  if (::chdir(cwd.c_str()) != 0) {
    throw Error(ErrorCode::kConfig,
                "--collect " + dir + ": cannot change into " + cwd + ", where the compare ran");
  }
  *args = std::move(expanded);
  return true;
}

int RunSlurmArrayTask(const std::string& task_file) {
  const char* id_text = std::getenv("SLURM_ARRAY_TASK_ID");
  const char* job_text = std::getenv("SLURM_ARRAY_JOB_ID");
  if (id_text == nullptr || job_text == nullptr) {
    std::fprintf(stderr,
                 "stereobench compare --slurm-task: SLURM_ARRAY_TASK_ID is not set (this "
                 "runs as a task of the job array that compare submits)\n");
    return 2;
  }
  const long id = std::strtol(id_text, nullptr, 10);
  std::ifstream in(task_file);
  std::string line;
  for (long i = 0; i <= id && std::getline(in, line); ++i) {
  }
  const std::vector<std::string> fields = SplitDroppingTrailingEmpty(line, '\t');
  if (!in || fields.size() < 4) {
    std::fprintf(stderr, "stereobench compare --slurm-task: %s has no task %ld\n",
                 task_file.c_str(), id);
    return 2;
  }
  CompareRun run;
  run.dir = fields[0];
  run.key = fields[1];
  const std::string job = std::string(job_text) + "_" + id_text;
  PrepareRunFolder(run);
  std::error_code ec;
  fs::remove(run.dir + "/slurm_task.txt", ec);
  ChildOptions child;
  child.argv.assign(fields.begin() + 3, fields.end());
  child.frame_timeout = fields[2] == "1";
  child.log_path = run.dir + "/log.txt";
  char host[256] = "unknown";
  ::gethostname(host, sizeof(host) - 1);
  std::printf("stereobench: task %s on %s: %s\n", job.c_str(), host, run.dir.c_str());
  std::fflush(stdout);
  ChildResult r = ChildProcess(std::move(child)).Wait();
  if (r.ok() && !fs::is_regular_file(run.dir + "/manifest.yaml", ec)) {
    r.status = ChildResult::Status::kExited;
    r.exit_code = 1;
    r.reason = "exited with 0 but wrote no manifest.yaml";
  }
  char seconds[32];
  std::snprintf(seconds, sizeof(seconds), "%.3f", r.seconds);
  WriteFileAtomic(run.dir + "/slurm_task.txt", "job: " + job + "\nhost: " + host + "\nseconds: " +
                                                   seconds + "\nreason: " + r.reason + "\n");
  std::printf("stereobench: task %s %s in %s s%s%s\n", job.c_str(), r.ok() ? "ok" : "failed",
              seconds, r.reason.empty() ? "" : ": ", r.reason.c_str());
  if (r.ok()) return 0;
  if (r.status == ChildResult::Status::kExited && r.exit_code > 0) return r.exit_code;
  return r.status == ChildResult::Status::kSignaled ? 128 + r.signal : 1;
}

}  // namespace stereobench
