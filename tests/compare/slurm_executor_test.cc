// `compare --executor slurm`: the sbatch script and task list, Slurm's state output, and end to end
// on a real one-node cluster (.ci/slurm-cluster.sh start): the same tables as the local executor,
// a task cancelled with scancel reported CANCELLED and rerun, a task over its --mem reported
// OUT_OF_MEMORY. Without a cluster the end-to-end tests skip, saying why; with
// STEREOBENCH_REQUIRE_SLURM=1 (CI) they fail instead.
#include "stereobench/host/slurm_executor.h"

#include "stereobench/host/compare.h"
#include "stereobench/host/experiment_config.h"
#include "stereobench/host/loader.h"
#include "tests/common/run_command.h"
#include "tests/compare/compare_support.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace stereobench {
namespace {

namespace fs = std::filesystem;

using Result = ::stereobench::test::CommandResult;
using compare_test::BuildDir;
using compare_test::Count;
using compare_test::FreshDir;
using compare_test::kSeq1;
using compare_test::kSeq2;
using compare_test::Slurp;

// The cluster's configuration: $SLURM_CONF, else the one .ci/slurm-cluster.sh writes by default.
std::string SlurmConf() {
  if (const char* c = std::getenv("SLURM_CONF"); c != nullptr && *c != '\0') return c;
  const char* dir = std::getenv("STEREOBENCH_SLURM_DIR");
  return std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp/stereobench-slurm") +
         "/etc/slurm.conf";
}

std::string SlurmEnv() { return "SLURM_CONF='" + SlurmConf() + "' "; }

// "" when a cluster answers with a node that can take jobs, else why not.
std::string ClusterProblem() {
  if (!fs::is_regular_file(SlurmConf())) {
    return "no cluster configuration at " + SlurmConf() +
           " (start one with `bash .ci/slurm-cluster.sh start`)";
  }
  // sinfo retries a controller that does not answer for about 20 s: 10 s is enough here.
  const Result r = ::stereobench::test::RunCommand(SlurmEnv() + "timeout 10 sinfo -h -N -o %T");
  if (r.exit_code != 0) return "sinfo failed with " + SlurmConf() + ": " + r.output;
  if (r.output.find("idle") == std::string::npos && r.output.find("mix") == std::string::npos &&
      r.output.find("alloc") == std::string::npos) {
    return "no node up (sinfo: " + r.output + ")";
  }
  return "";
}

#define REQUIRE_SLURM_CLUSTER()                                                       \
  do {                                                                                \
    const std::string problem = ClusterProblem();                                     \
    if (!problem.empty()) {                                                           \
      const char* required = std::getenv("STEREOBENCH_REQUIRE_SLURM");                \
      if (required != nullptr && std::string(required) == "1") {                      \
        FAIL() << "Slurm is required (STEREOBENCH_REQUIRE_SLURM=1) but: " << problem; \
      }                                                                               \
      GTEST_SKIP() << "Slurm cluster not available, skipping: " << problem;           \
    }                                                                                 \
  } while (0)

// `stereobench ARGS` with the build tree's synthetic cache and the cluster; output and exit code.
Result Stereobench(const std::string& args) {
  return compare_test::Stereobench(args, SlurmEnv() + "STEREOBENCH_SLURM_POLL_S=0.3 ");
}

// tables.csv without the tables whose numbers are times ("Runs": wall time per run, "Runtime per
// frame"): what must not depend on where the runs ran.
std::string TablesWithoutTimes(const std::string& csv) {
  std::stringstream in(csv), out;
  std::string line;
  bool keep = true;
  while (std::getline(in, line)) {
    if (line.rfind("# ", 0) == 0 && line.find("Units:") == std::string::npos) {
      keep = line != "# Runs" && line.rfind("# Runtime", 0) != 0;
    }
    if (keep) out << line << "\n";
  }
  return out.str();
}

const PluginRegistry& Registry() {
  static const PluginRegistry* registry = [] {
    auto* r = new PluginRegistry;
    r->Scan({BuildDir() + "/lib/stereobench/plugins"});
    return r;
  }();
  return *registry;
}

TEST(SlurmStates, SacctAndScontrolOutputGiveOneStatePerTask) {
  const auto sacct = ParseSacctStates(
      "12_0|COMPLETED|0:0\n12_1|CANCELLED by 0|0:15\n12_2|OUT_OF_MEMORY|0:125\n"
      "12_[3-5%2]|PENDING|0:0\n12_1.batch|CANCELLED|0:15\n");
  ASSERT_EQ(sacct.size(), 6u);
  EXPECT_EQ(sacct.at("12_1").state, "CANCELLED");
  EXPECT_EQ(sacct.at("12_1").exit_code, "0:15");
  EXPECT_EQ(sacct.at("12_2").state, "OUT_OF_MEMORY");
  EXPECT_EQ(sacct.at("12_4").state, "PENDING");
  EXPECT_TRUE(SlurmStateIsActive(sacct.at("12_5").state));
  EXPECT_FALSE(SlurmStateIsActive("TIMEOUT"));
  EXPECT_FALSE(SlurmStateIsActive("NODE_FAIL"));

  const auto sc = ParseScontrolStates(
      "JobId=14 ArrayJobId=12 ArrayTaskId=1 JobName=sb JobState=TIMEOUT Reason=TimeLimit "
      "ExitCode=0:15\n"
      "JobId=12 ArrayJobId=12 ArrayTaskId=2,4-5 JobState=PENDING Reason=Resources ExitCode=0:0\n"
      "JobId=9 JobName=plain JobState=COMPLETED ExitCode=0:0\n");
  ASSERT_EQ(sc.size(), 4u);
  EXPECT_EQ(sc.at("12_1").state, "TIMEOUT");
  EXPECT_EQ(sc.at("12_4").state, "PENDING");
  EXPECT_EQ(sc.count("12_3"), 0u);
  EXPECT_EQ(SlurmTimeLimit(1), "1");
  EXPECT_EQ(SlurmTimeLimit(60), "1");
  EXPECT_EQ(SlurmTimeLimit(61), "2");
}

TEST(SlurmSubmission, ScriptMapsTheLimitsAndEachTaskRunsTheLocalExecutorsChild) {
  const std::string dir = FreshDir("slurm_out", "script");
  std::ofstream(dir + "/e.yaml") << "name: script test\n"
                                 << "sequences: [ { spec: \"" << kSeq1 << "\", label: s1 } ]\n"
                                 << "variants:\n"
                                 << "  - " SB_SOURCE_DIR "/pipelines/encoder-only.yaml\n"
                                 << "  - " SB_SOURCE_DIR "/pipelines/first-slice.yaml\n"
                                 << "repeats: 2\n"
                                 << "executor: slurm\n"
                                 << "slurm:\n"
                                 << "  partition: short\n"
                                 << "  account: lab\n"
                                 << "  time_limit_s: 600\n"
                                 << "  memory_mb: 1000\n"
                                 << "  cpus_per_task: 2\n"
                                 << "  max_running: 3\n"
                                 << "  sbatch_flags: [ \"--qos=normal\", \"--requeue\" ]\n";
  const ExperimentConfig e = LoadExperiment(dir + "/e.yaml", Registry());
  EXPECT_EQ(e.executor, ExperimentExecutor::kSlurm);
  CompareOptions options;
  options.out_dir = dir + "/out";
  options.executable = STEREOBENCH_BINARY;
  options.frame_timeout_s = 2;
  SlurmCompareOptions slurm;
  slurm.slurm = e.slurm;
  const std::vector<CompareRun> runs = PlanCompareRuns(e, 2, options.out_dir, "rev");
  ASSERT_EQ(runs.size(), 4u);
  SlurmSubmission sub = BuildSlurmSubmission(e, runs, {1, 3}, options, slurm, 2);
  EXPECT_EQ(sub.task_file, options.out_dir + "/slurm/tasks-2.txt");
  for (const char* line :
       {"#SBATCH --array=0-1%3\n", "#SBATCH --partition=short\n", "#SBATCH --account=lab\n",
        "#SBATCH --cpus-per-task=2\n", "#SBATCH --time=10\n", "#SBATCH --mem=1000M\n",
        "#SBATCH --qos=normal\n", "#SBATCH --requeue\n", "#SBATCH --job-name=sb-script-test\n"}) {
    EXPECT_NE(sub.script.find(line), std::string::npos) << line << sub.script;
  }
  EXPECT_NE(sub.script.find("#SBATCH --output=" + options.out_dir + "/slurm/logs/%A_%a.out\n"),
            std::string::npos);
  EXPECT_NE(sub.script.find("exec '" STEREOBENCH_BINARY "' compare --slurm-task '" + sub.task_file +
                            "'\n"),
            std::string::npos)
      << sub.script;
  // Line i of the task list: run folder, key, frame-limit flag, then the local executor's argv
  // (with two CPUs per task the run keeps its second detection thread).
  std::vector<std::string> lines;
  std::stringstream ss(sub.tasks);
  for (std::string l; std::getline(ss, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 2u);
  for (size_t t = 0; t < 2; ++t) {
    const CompareRun& run = runs[t == 0 ? 1 : 3];
    CompareOptions local = options;
    const ChildOptions child = RunChildOptions(e, run, local, STEREOBENCH_BINARY, false);
    std::string expected = run.dir + "\t" + run.key + "\t1";
    for (const std::string& a : child.argv) expected += "\t" + a;
    EXPECT_EQ(lines[t], expected);
  }
  EXPECT_NE(lines[1].find("/runs/first-slice/s1/rep-2\t"), std::string::npos);
  EXPECT_EQ(lines[0].find("--detect-threads"), std::string::npos);

  // The command line's limits win over the file's: --run-timeout 61 -> 2 minutes, --jobs 5.
  options.run_timeout_s = 61;
  options.memory_limit_mb = 300;
  options.jobs = 5;
  slurm.slurm.cpus_per_task = 0;
  sub = BuildSlurmSubmission(e, runs, {0, 1, 2}, options, slurm, 1);
  EXPECT_NE(sub.script.find("#SBATCH --array=0-2%5\n"), std::string::npos) << sub.script;
  EXPECT_NE(sub.script.find("#SBATCH --time=2\n"), std::string::npos) << sub.script;
  EXPECT_NE(sub.script.find("#SBATCH --mem=300M\n"), std::string::npos) << sub.script;
  EXPECT_NE(sub.tasks.find("\t--detect-threads\t1"), std::string::npos);
  EXPECT_EQ(sub.tasks.find("--memory-limit"), std::string::npos);
}

TEST(SlurmCompare, DryRunPrintsTheScriptAndWritesNothing) {
  const std::string dir = FreshDir("slurm_out", "dry-run");
  std::ofstream(dir + "/e.yaml") << "name: dry\n"
                                 << "sequences: [ { spec: \"" << kSeq1 << "\", label: s1 } ]\n"
                                 << "variants: [ " SB_SOURCE_DIR "/pipelines/encoder-only.yaml ]\n";
  const Result r = Stereobench("compare " + dir + "/e.yaml --out " + dir +
                               "/out --executor slurm --dry-run --memory-limit-mb 512");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.rfind("#!/bin/bash\n", 0), 0u) << r.output;
  EXPECT_NE(r.output.find("#SBATCH --array=0-0\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("#SBATCH --mem=512M\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("# --dry-run: nothing submitted"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/out"));
  // The Slurm-only flags are refused with the local executor.
  const Result local = Stereobench("compare " + dir + "/e.yaml --out " + dir + "/out --no-wait");
  EXPECT_EQ(local.exit_code, 2) << local.output;
  EXPECT_NE(local.output.find("are for the Slurm executor"), std::string::npos) << local.output;
  const Result collect = Stereobench("compare --collect " + dir + "/nowhere");
  EXPECT_EQ(collect.exit_code, 2) << collect.output;
  EXPECT_NE(collect.output.find("no Slurm submission to collect"), std::string::npos)
      << collect.output;
}

// The error and count tables do not depend on the executor; a second invocation finds every run
// complete and submits nothing.
TEST(SlurmCompare, GivesTheSameTablesAsTheLocalExecutorAndARerunSkipsEveryRun) {
  REQUIRE_SLURM_CLUSTER();
  const std::string dir = FreshDir("slurm_out", "same-tables");
  std::ofstream(dir + "/e.yaml") << "name: same-tables\n"
                                 << "sequences:\n"
                                 << "  - { spec: \"" << kSeq1 << "\", label: s1 }\n"
                                 << "  - { spec: \"" << kSeq2 << "\", label: s2 }\n"
                                 << "variants:\n"
                                 << "  - " SB_SOURCE_DIR "/pipelines/encoder-only.yaml\n"
                                 << "  - " SB_SOURCE_DIR "/pipelines/first-slice.yaml\n"
                                 << "tables: [ paper_axis_errors, feature_counts, ate, rpe, "
                                    "runtime ]\n";
  const Result local = Stereobench("compare " + dir + "/e.yaml --out " + dir + "/local --jobs 2");
  ASSERT_EQ(local.exit_code, 0) << local.output;
  const std::string args = "compare " + dir + "/e.yaml --out " + dir + "/slurm --executor slurm";
  const Result slurm = Stereobench(args);
  ASSERT_EQ(slurm.exit_code, 0) << slurm.output;
  EXPECT_NE(slurm.output.find("submitted Slurm job "), std::string::npos) << slurm.output;
  EXPECT_EQ(Count(slurm.output, " ok "), 4u) << slurm.output;
  EXPECT_NE(slurm.output.find("runs       4 ok, 0 skipped, 0 failed"), std::string::npos);

  const std::string local_csv = Slurp(dir + "/local/tables.csv");
  const std::string slurm_csv = Slurp(dir + "/slurm/tables.csv");
  ASSERT_NE(local_csv.find("# Per-axis position error"), std::string::npos) << local_csv;
  ASSERT_NE(local_csv.find("# Stereo-matched features"), std::string::npos) << local_csv;
  EXPECT_EQ(TablesWithoutTimes(slurm_csv), TablesWithoutTimes(local_csv));
  // Each run was a task of the array, on this node.
  const std::string task = Slurp(dir + "/slurm/runs/first-slice/s2/slurm_task.txt");
  EXPECT_NE(task.find("reason: \n"), std::string::npos) << task;
  EXPECT_NE(task.find("job: "), std::string::npos) << task;

  const Result again = Stereobench(args);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(again.output.find("submitted"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("runs       0 ok, 4 skipped, 0 failed"), std::string::npos)
      << again.output;
  EXPECT_EQ(TablesWithoutTimes(Slurp(dir + "/slurm/tables.csv")), TablesWithoutTimes(local_csv));
}

// The run folder's Slurm task, "JOB_TASK", once the task list names it.
std::string TaskOf(const std::string& out, const std::string& run_dir) {
  std::ifstream subs(out + "/slurm/submissions.txt");
  std::string job, file, id;
  while (subs >> job >> file) {
    std::ifstream tasks(file);
    std::string line;
    for (int i = 0; std::getline(tasks, line); ++i) {
      if (line.rfind(run_dir + "\t", 0) == 0) id = job + "_" + std::to_string(i);
    }
  }
  return id;
}

TEST(SlurmCompare, ACancelledTaskIsReportedCancelledAndRerunByTheNextInvocation) {
  REQUIRE_SLURM_CLUSTER();
  const std::string dir = FreshDir("slurm_out", "cancel");
  const std::string out = dir + "/out";
  const std::string release = dir + "/release";
  // The run waits at its frame 3 until `release` exists.
  std::ofstream(dir + "/wait.yaml")
      << "name: wait\n"
      << "fusion: { plugin: compare_test_fusion, fail: wait_for_file, at_frame: 3, file: \""
      << release << "\" }\n";
  std::ofstream(dir + "/e.yaml") << "name: cancel\n"
                                 << "sequences: [ { spec: \"" << kSeq1 << "\", label: s1 } ]\n"
                                 << "variants:\n"
                                 << "  - " SB_SOURCE_DIR "/pipelines/encoder-only.yaml\n"
                                 << "  - wait.yaml\n"
                                 << "tables: [ ate ]\n"
                                 << "executor: slurm\n";
  const std::string args =
      "compare " + dir + "/e.yaml --out " + out + " --plugin-path " COMPARE_TEST_PLUGIN_DIR;
  const Result submitted = Stereobench(args + " --no-wait");
  ASSERT_EQ(submitted.exit_code, 0) << submitted.output;
  EXPECT_NE(submitted.output.find("--no-wait: 2 run(s) in Slurm"), std::string::npos)
      << submitted.output;
  EXPECT_FALSE(fs::exists(out + "/report.md"));

  // Cancelled mid-run: once its run has started (its log is there) and before it can end.
  const std::string run_dir = out + "/runs/wait/s1";
  const std::string task = TaskOf(out, run_dir);
  ASSERT_FALSE(task.empty()) << Slurp(out + "/slurm/submissions.txt");
  bool started = false;
  for (int i = 0; i < 1200 && !started; ++i) {
    started = fs::exists(run_dir + "/log.txt");
    if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(started);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const Result cancel = ::stereobench::test::RunCommand(SlurmEnv() + "scancel " + task);
  ASSERT_EQ(cancel.exit_code, 0) << cancel.output;

  const Result collected = Stereobench("compare --collect " + out);
  EXPECT_EQ(collected.exit_code, 1) << collected.output;
  // encoder-only: complete already (skipped), or still running, and then waited for (ok).
  EXPECT_TRUE(collected.output.find("runs       0 ok, 1 skipped, 1 failed") != std::string::npos ||
              collected.output.find("runs       1 ok, 0 skipped, 1 failed") != std::string::npos)
      << collected.output;
  EXPECT_NE(collected.output.find("CANCELLED (Slurm job " + task + ")"), std::string::npos)
      << collected.output;
  const std::string md = Slurp(out + "/report.md");
  EXPECT_NE(md.find("| wait | s1 | failed |"), std::string::npos) << md;
  EXPECT_NE(md.find("CANCELLED (Slurm job " + task + ")"), std::string::npos) << md;
  EXPECT_FALSE(fs::exists(run_dir + "/manifest.yaml"));
  EXPECT_TRUE(fs::exists(out + "/runs/encoder-only/s1/manifest.yaml"));

  // The next invocation runs the cancelled run again (now released) and nothing else.
  std::ofstream(release) << "go\n";
  const Result again = Stereobench(args);
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("rerun   " + run_dir + " (before: CANCELLED"), std::string::npos)
      << again.output;
  EXPECT_NE(again.output.find("submitted Slurm job "), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("1 run(s) as array tasks 0-0"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("runs       1 ok, 1 skipped, 0 failed"), std::string::npos)
      << again.output;
  EXPECT_NE(TaskOf(out, run_dir), task);
  EXPECT_TRUE(fs::exists(run_dir + "/manifest.yaml"));
  EXPECT_EQ(Slurp(out + "/report.md").find("CANCELLED"), std::string::npos);
}

TEST(SlurmCompare, ATaskOverItsMemoryIsReportedOutOfMemory) {
  REQUIRE_SLURM_CLUSTER();
  // With a memory cgroup per job (task/cgroup) the kernel kills the task and Slurm says
  // OUT_OF_MEMORY; where memory is only polled (OverMemoryKill) slurmstepd kills it, Slurm says
  // FAILED, and compare reads the reason from the task's log.
  const bool cgroup = Slurp(SlurmConf()).find("TaskPlugin=task/cgroup") != std::string::npos;
  const std::string dir = FreshDir("slurm_out", "memory");
  const std::string out = dir + "/out";
  std::ofstream(dir + "/alloc.yaml")
      << "name: alloc\n"
      << "fusion: { plugin: compare_test_fusion, fail: alloc, at_frame: 3, mb: 1200 }\n";
  std::ofstream(dir + "/e.yaml") << "name: memory\n"
                                 << "sequences: [ { spec: \"" << kSeq1 << "\", label: s1 } ]\n"
                                 << "variants: [ alloc.yaml ]\n"
                                 << "tables: [ ate ]\n";
  const Result r = Stereobench("compare " + dir + "/e.yaml --out " + out +
                               " --executor slurm --memory-limit-mb 400 --plugin-path " +
                               COMPARE_TEST_PLUGIN_DIR);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("OUT_OF_MEMORY (Slurm job "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(", --mem=400M)"), std::string::npos) << r.output;
  // The task's own log, shown under the failed run, has slurmstepd's word for it.
  EXPECT_NE(r.output.find(cgroup ? "oom-kill" : "xceeded job memory limit"), std::string::npos)
      << r.output;
  EXPECT_NE(Slurp(out + "/report.md").find("OUT_OF_MEMORY"), std::string::npos);
  EXPECT_FALSE(fs::exists(out + "/runs/alloc/s1/manifest.yaml"));
}

}  // namespace
}  // namespace stereobench
