// The sweep's parts: child processes (exit codes, signals, timeouts, memory limits), run keys,
// the run plan and the start order.
#include "stereobench/host/compare.h"
#include "stereobench/host/loader.h"
#include "tests/compare/compare_support.h"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

namespace stereobench {
namespace {

namespace fs = std::filesystem;
using compare_test::Slurp;

std::string TempDir(const std::string& name) {
  const char* build = std::getenv("STEREOBENCH_BUILD_DIR");
  const std::string dir = std::string(build ? build : SB_BINARY_DIR) + "/tests/compare_out/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

ChildResult RunSh(const std::string& script, const std::string& log, double timeout_s = 0) {
  ChildOptions o;
  o.argv = {"/bin/sh", "-c", script};
  o.log_path = log;
  o.timeout_s = timeout_s;
  return ChildProcess(std::move(o)).Wait();
}

TEST(ChildProcess, ExitCodeAndTheLogsLastLine) {
  const std::string dir = TempDir("child_exit");
  const ChildResult ok = RunSh("echo hello; echo to-stderr >&2", dir + "/ok.log");
  EXPECT_TRUE(ok.ok());
  EXPECT_EQ(ok.exit_code, 0);
  EXPECT_EQ(ok.reason, "");
  EXPECT_EQ(Slurp(dir + "/ok.log"), "hello\nto-stderr\n");  // stdout and stderr, in order

  const ChildResult bad =
      RunSh("echo first; echo 'stereobench run: bad thing' >&2; exit 4", dir + "/bad.log");
  EXPECT_FALSE(bad.ok());
  EXPECT_EQ(bad.status, ChildResult::Status::kExited);
  EXPECT_EQ(bad.exit_code, 4);
  EXPECT_EQ(bad.reason, "exit code 4: stereobench run: bad thing");
}

TEST(ChildProcess, SignalsAreNamed) {
  const std::string dir = TempDir("child_signal");
  const ChildResult segv = RunSh("kill -SEGV $$", dir + "/segv.log");
  EXPECT_EQ(segv.status, ChildResult::Status::kSignaled);
  EXPECT_EQ(segv.signal, SIGSEGV);
  EXPECT_EQ(segv.reason, "killed by SIGSEGV");
  const ChildResult abrt = RunSh("kill -ABRT $$", dir + "/abrt.log");
  EXPECT_EQ(abrt.reason, "killed by SIGABRT");
  EXPECT_EQ(SignalName(SIGKILL), "SIGKILL");
  EXPECT_EQ(SignalName(63), "signal 63");
}

TEST(ChildProcess, TimeoutKillsWithSigkill) {
  const std::string dir = TempDir("child_timeout");
  // `exec` so that the shell itself is the sleeping process that gets killed.
  const ChildResult r = RunSh("echo started; exec sleep 30", dir + "/t.log", 0.3);
  EXPECT_EQ(r.status, ChildResult::Status::kTimeout);
  EXPECT_EQ(r.signal, SIGKILL);
  EXPECT_EQ(r.reason, "timeout (killed with SIGKILL after 0.3 s)");
  EXPECT_EQ(Slurp(dir + "/t.log"), "started\n");
}

TEST(ChildProcess, MemoryLimitIsReportedAsMemory) {
  const std::string dir = TempDir("child_memory");
  ChildOptions o;
  o.argv = {COMPARE_ALLOC_HELPER, "512"};  // 512 MB under a 128 MB address-space limit
  o.log_path = dir + "/m.log";
  o.memory_limit_mb = 128;
  const ChildResult r = ChildProcess(o).Wait();
  EXPECT_EQ(r.status, ChildResult::Status::kMemory) << r.reason << "\n" << Slurp(o.log_path);
  EXPECT_EQ(r.reason.rfind("memory (over the 128 MB limit", 0), 0u) << r.reason;

  // The same allocation without the limit succeeds: the failure above is the limit's.
  o.memory_limit_mb = 0;
  EXPECT_TRUE(ChildProcess(o).Wait().ok());
}

TEST(ChildProcess, MissingProgramExits127) {
  const std::string dir = TempDir("child_missing");
  ChildOptions o;
  o.argv = {dir + "/no-such-program"};
  o.log_path = dir + "/x.log";
  const ChildResult r = ChildProcess(o).Wait();
  EXPECT_EQ(r.exit_code, 127);
  EXPECT_NE(r.reason.find("cannot execute"), std::string::npos) << r.reason;
}

const PluginRegistry& BuildPlugins() {
  static const PluginRegistry* registry = [] {
    auto* r = new PluginRegistry;
    const char* build = std::getenv("STEREOBENCH_BUILD_DIR");
    r->Scan({std::string(build ? build : SB_BINARY_DIR) + "/lib/stereobench/plugins"});
    return r;
  }();
  return *registry;
}

ExperimentConfig SmallExperiment() {
  return ParseExperiment(
      "name: plan\n"
      "sequences: [ \"synthetic:straight?seed=1\", \"synthetic:straight?seed=2\", "
      "synthetic:loop ]\n"
      "variants: [ pipelines/encoder-only.yaml, pipelines/first-slice.yaml ]\n",
      std::string(SB_SOURCE_DIR) + "/plan.yaml", BuildPlugins());
}

TEST(Compare, RunKeyChangesWithEveryInput) {
  const ExperimentConfig e = SmallExperiment();
  const PipelineConfig& p = e.variants[1].pipeline;
  const DatasetSpec& d = e.sequences[0].dataset;
  const std::string key = RunKey(p, d, "rev1");
  EXPECT_EQ(key.size(), 16u);
  EXPECT_EQ(key, RunKey(p, d, "rev1"));
  EXPECT_NE(key, RunKey(p, e.sequences[1].dataset, "rev1"));  // another seed
  EXPECT_NE(key, RunKey(e.variants[0].pipeline, d, "rev1"));  // another pipeline
  EXPECT_NE(key, RunKey(p, d, "rev2"));                       // another build
  PipelineConfig changed = p;
  changed.detector->params.Set("max_features", int64_t{401});
  EXPECT_NE(key, RunKey(changed, d, "rev1"));  // one parameter
}

TEST(Compare, PlanNamesFoldersAndRepeats) {
  const ExperimentConfig e = SmallExperiment();
  const std::vector<CompareRun> once = PlanCompareRuns(e, 1, "/out", "r");
  ASSERT_EQ(once.size(), 6u);
  EXPECT_EQ(once[0].dir, "/out/runs/encoder-only/straight-seed=1");
  EXPECT_EQ(once[5].dir, "/out/runs/first-slice/loop");
  const std::vector<CompareRun> twice = PlanCompareRuns(e, 2, "/out", "r");
  ASSERT_EQ(twice.size(), 12u);
  EXPECT_EQ(twice[1].dir, "/out/runs/encoder-only/straight-seed=1/rep-2");
  EXPECT_EQ(twice[1].repeat, 1);
  EXPECT_EQ(twice[0].key, twice[1].key);  // repeats of one run share its key
}

TEST(Compare, StartOrderSpreadsTheSequences) {
  const ExperimentConfig e = SmallExperiment();
  const std::vector<CompareRun> runs = PlanCompareRuns(e, 2, "/out", "r");  // 2 x 3 x 2
  const std::vector<size_t> order = StartOrder(runs, e.sequences.size());
  ASSERT_EQ(order.size(), runs.size());
  EXPECT_EQ(std::set<size_t>(order.begin(), order.end()).size(), runs.size());  // a permutation
  // Every window of 3 consecutive starts covers all 3 sequences.
  for (size_t i = 0; i + 3 <= order.size(); i += 3) {
    std::set<size_t> sequences;
    for (size_t k = i; k < i + 3; ++k) sequences.insert(runs[order[k]].sequence);
    EXPECT_EQ(sequences.size(), 3u) << "starts " << i << "..";
  }
}

}  // namespace
}  // namespace stereobench
