// End to end: `stereobench compare` on tiny synthetic sequences through the real program, the
// real plugins and a test plugin that crashes or hangs.
#include "stereobench/host/metrics.h"
#include "stereobench/host/trajectory_io.h"
#include "tests/common/run_command.h"
#include "tests/compare/compare_support.h"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace stereobench {
namespace {

namespace fs = std::filesystem;

using Result = ::stereobench::test::CommandResult;
using compare_test::BuildDir;
using compare_test::Count;
using compare_test::CsvTable;
using compare_test::FreshDir;
using compare_test::kSeq1;
using compare_test::kSeq2;
using compare_test::Slurp;
using compare_test::SplitCsv;
using compare_test::Stereobench;

TEST(CompareCommand, ReportHoldsTheSameNumbersEverywhereAndARerunSkipsEveryRun) {
  const std::string dir = FreshDir("compare_out", "two_variants");
  const std::string out = dir + "/out";
  std::ofstream(dir + "/e.yaml") << "name: e2e\n"
                                 << "sequences:\n"
                                 << "  - { spec: \"" << kSeq1 << "\", label: s1 }\n"
                                 << "  - { spec: \"" << kSeq2 << "\", label: s2 }\n"
                                 << "variants:\n"
                                 << "  - " SB_SOURCE_DIR "/pipelines/encoder-only.yaml\n"
                                 << "  - " SB_SOURCE_DIR "/pipelines/first-slice.yaml\n"
                                 << "tables: [ paper_axis_errors, feature_counts, ate, rpe, "
                                    "kitti_drift, runtime, thesis_locations, thesis_statistics ]\n";
  const Result first = Stereobench("compare " + dir + "/e.yaml --out " + out + " --jobs 2");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_EQ(Count(first.output, " ok "), 4u) << first.output;
  EXPECT_NE(first.output.find("runs       4 ok, 0 skipped, 0 failed"), std::string::npos);

  for (const char* f :
       {"report.md", "report.html", "tables.csv", "tables.tex", "plots/trajectories-s1.png",
        "plots/errors-s2.png", "plots/matched-s1.png", "plots/time-per-stage.png",
        "runs/first-slice/s2/manifest.yaml", "runs/first-slice/s2/log.txt"}) {
    EXPECT_TRUE(fs::is_regular_file(out + "/" + f)) << f;
  }
  const std::string md = Slurp(out + "/report.md");
  const std::string csv = Slurp(out + "/tables.csv");
  const std::string tex = Slurp(out + "/tables.tex");
  const std::string html = Slurp(out + "/report.html");

  // The ATE of first-slice on s1, computed here from its run folder, is the table's number.
  const std::string run = out + "/runs/first-slice/s1";
  const AteResult ate =
      ComputeAte(ReadTrajectory(run + "/groundtruth.tum"), ReadTrajectory(run + "/trajectory.tum"));
  char rmse[32];
  std::snprintf(rmse, sizeof(rmse), "%.4f", ate.translation_m.rmse);
  const auto ate_rows = CsvTable(csv, "Absolute trajectory error");
  bool found = false;
  for (const auto& row : ate_rows) {
    if (row.size() > 2 && row[0] == "s1" && row[1] == "first-slice") {
      EXPECT_EQ(row[2], rmse);
      found = true;
    }
  }
  EXPECT_TRUE(found) << csv;
  EXPECT_NE(md.find("| first-slice | " + std::string(rmse) + " |"), std::string::npos) << md;

  // The stereo-matched total of first-slice on s2 is the sum of frames.csv's matched column.
  const std::vector<double> matched =
      ReadCsvColumn(out + "/runs/first-slice/s2/frames.csv", "matched");
  double total = 0;
  for (double m : matched) total += m;
  const auto count_rows = CsvTable(csv, "Stereo-matched features (Kim et al., Table 2 layout)");
  ASSERT_EQ(count_rows.size(), 3u);  // header, s1, s2 (encoder-only has no stereo stage)
  EXPECT_EQ(count_rows[0][1], "first-slice: Mean/frame");
  EXPECT_EQ(count_rows[2][0], "s2");
  EXPECT_EQ(count_rows[2][2], std::to_string(static_cast<int64_t>(total)));

  // Every number of every table reads the same in the four files.
  size_t numbers = 0;
  std::stringstream ss(csv);
  std::string line;
  while (std::getline(ss, line)) {
    if (line.empty() || line[0] == '#') continue;
    for (const std::string& cell : SplitCsv(line)) {
      char* end = nullptr;
      std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0' || cell.find('.') == std::string::npos) continue;
      ++numbers;
      EXPECT_NE(md.find(" " + cell + " |"), std::string::npos) << cell;
      EXPECT_NE(tex.find(cell), std::string::npos) << cell;
      EXPECT_NE(html.find(">" + cell + "<"), std::string::npos) << cell;
    }
  }
  EXPECT_GT(numbers, 100u);
  // Captions state units, alignment, averaging and the run count.
  EXPECT_NE(md.find("Alignment: SE(3) Umeyama"), std::string::npos);
  EXPECT_NE(md.find("Runs: 1."), std::string::npos);
  EXPECT_NE(md.find("10 %, 20 %, ..., 80 % of the"), std::string::npos);  // short path
  EXPECT_NE(md.find("Odometry of s1"), std::string::npos);                // simulated encoders
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);      // plots embedded

  // A second invocation finds every run complete with the same key and runs nothing.
  const auto manifest_time = fs::last_write_time(run + "/manifest.yaml");
  const Result second = Stereobench("compare " + dir + "/e.yaml --out " + out + " --jobs 2");
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_EQ(Count(second.output, " skipped "), 4u) << second.output;
  EXPECT_NE(second.output.find("runs       0 ok, 4 skipped, 0 failed"), std::string::npos);
  EXPECT_EQ(fs::last_write_time(run + "/manifest.yaml"), manifest_time);
  EXPECT_EQ(CsvTable(Slurp(out + "/tables.csv"), "Absolute trajectory error"), ate_rows);
}

TEST(CompareCommand, CrashedAndHungRunsFailWithTheirReasonAndTheSweepGoesOn) {
  const std::string dir = FreshDir("compare_out", "crash");
  const std::string out = dir + "/out";
  std::ofstream(dir + "/e.yaml") << "name: crash\n"
                                 << "sequences: [ { spec: \"" << kSeq1 << "\", label: s1 } ]\n"
                                 << "variants:\n"
                                 << "  - " SB_SOURCE_DIR "/pipelines/encoder-only.yaml\n"
                                 << "  - " COMPARE_FIXTURE_DIR "/crash.yaml\n"
                                 << "  - " COMPARE_FIXTURE_DIR "/hang.yaml\n"
                                 << "  - " COMPARE_FIXTURE_DIR "/abort.yaml\n"
                                 << "  - " COMPARE_FIXTURE_DIR "/throw.yaml\n"
                                 << "tables: [ ate, runtime ]\n";
  const std::string args = "compare " + dir + "/e.yaml --out " + out +
                           " --jobs 3 --plugin-path " COMPARE_TEST_PLUGIN_DIR " --run-timeout ";
  // The crash and abort runs must reach their frame 3 within the run timeout: 6 s. Under ASan
  // with the slow unwinder (CI's sanitize pass) they take about 1.5 s alone and ran past a 2 s
  // timeout on the loaded 2-core machine once; the hang run costs the full timeout.
  const Result r = Stereobench(args + "6");
  EXPECT_EQ(r.exit_code, 1) << r.output;  // some runs failed; the report is written
  EXPECT_NE(r.output.find("runs       1 ok, 0 skipped, 4 failed"), std::string::npos) << r.output;

  const std::string md = Slurp(out + "/report.md");
  EXPECT_NE(md.find("| crash | s1 | failed |"), std::string::npos) << md;
  EXPECT_NE(md.find("killed by SIGSEGV"), std::string::npos) << md;
  EXPECT_NE(md.find("| hang | s1 | failed |"), std::string::npos) << md;
  EXPECT_NE(md.find("timeout (killed with SIGKILL after 6 s)"), std::string::npos) << md;
  EXPECT_NE(md.find("| abort | s1 | failed |"), std::string::npos) << md;
  EXPECT_NE(md.find("killed by SIGABRT"), std::string::npos) << md;
  // An exception out of a plugin is caught at the call: the run stops with exit code 4 and says
  // which plugin failed at which frame.
  EXPECT_NE(md.find("| throw | s1 | failed |"), std::string::npos) << md;
  EXPECT_NE(md.find("exit code 4: stereobench run: fusion plugin 'compare_test_fusion' failed at "
                    "frame 3: thrown on purpose"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("Failed run: crash on s1: killed by SIGSEGV (log: runs/crash/s1/log.txt)"),
            std::string::npos)
      << md;
  // The crash happened in the run, at frame 3: its folder has a log but no manifest.
  EXPECT_TRUE(fs::is_regular_file(out + "/runs/crash/s1/log.txt"));
  EXPECT_FALSE(fs::exists(out + "/runs/crash/s1/manifest.yaml"));

  // encoder-only's numbers are in the tables; the failed variants read "failed".
  const auto ate = CsvTable(Slurp(out + "/tables.csv"), "Absolute trajectory error");
  ASSERT_EQ(ate.size(), 6u);  // header + 5 variants
  EXPECT_EQ(ate[1][1], "encoder-only");
  char* end = nullptr;
  std::strtod(ate[1][2].c_str(), &end);
  EXPECT_TRUE(!ate[1][2].empty() && *end == '\0') << ate[1][2];
  EXPECT_EQ(ate[2][1], "crash");
  EXPECT_EQ(ate[2][2], "failed");
  EXPECT_EQ(ate[3][2], "failed");

  // A re-run keeps the complete run and retries the failed ones.
  const Result again = Stereobench(args + "1");
  EXPECT_EQ(again.exit_code, 1) << again.output;
  EXPECT_NE(again.output.find("runs       0 ok, 1 skipped, 4 failed"), std::string::npos)
      << again.output;
  EXPECT_NE(Slurp(out + "/report.md").find("timeout (killed with SIGKILL after 1 s)"),
            std::string::npos);
}

// The per-frame limit stops a run whose plugin hangs within one frame, long before any run
// timeout would, and the report names the frame and the plugin; a run whose frames are all
// quicker than the limit is not touched.
TEST(CompareCommand, FrameTimeoutStopsAHungPluginAndNamesIt) {
  const std::string dir = FreshDir("compare_out", "frame-timeout");
  const std::string out = dir + "/out";
  std::ofstream(dir + "/e.yaml") << "name: frame-timeout\n"
                                 << "sequences: [ { spec: \"" << kSeq1 << "\", label: s1 } ]\n"
                                 << "variants:\n"
                                 << "  - " SB_SOURCE_DIR "/pipelines/encoder-only.yaml\n"
                                 << "  - " COMPARE_FIXTURE_DIR "/hang.yaml\n"
                                 << "tables: [ ate ]\n";
  const auto start = std::chrono::steady_clock::now();
  const Result r = Stereobench("compare " + dir + "/e.yaml --out " + out +
                               " --jobs 2 --plugin-path " COMPARE_TEST_PLUGIN_DIR
                               " --frame-timeout 1 --run-timeout 120");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("runs       1 ok, 0 skipped, 1 failed"), std::string::npos) << r.output;
  const std::string md = Slurp(out + "/report.md");
  EXPECT_NE(md.find("| hang | s1 | failed |"), std::string::npos) << md;
  EXPECT_NE(md.find("timeout (frame 3 ran past the 1 s frame limit (--frame-timeout) in fusion "
                    "plugin 'compare_test_fusion')"),
            std::string::npos)
      << md;
  EXPECT_FALSE(fs::exists(out + "/runs/hang/s1/manifest.yaml"));
  EXPECT_TRUE(fs::is_regular_file(out + "/runs/encoder-only/s1/manifest.yaml"));
  // The hung plugin sleeps 600 s and the run limit is 120 s: the frame limit ended it.
  EXPECT_LT(seconds, 60.0);
}

TEST(CompareCommand, RepeatsGiveMeanAndStdAndRendersAreEmbedded) {
  const std::string dir = FreshDir("compare_out", "repeats");
  const std::string out = dir + "/out";
  std::ofstream(dir + "/e.yaml") << "name: repeats\n"
                                 << "sequences: [ { spec: \"" << kSeq1 << "\", label: s1 } ]\n"
                                 << "variants: [ " SB_SOURCE_DIR "/pipelines/encoder-only.yaml ]\n"
                                 << "tables: [ ate ]\n"
                                 << "render: true\n";
  const Result r = Stereobench("compare " + dir + "/e.yaml --out " + out + " --repeat 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string rep1 = out + "/runs/encoder-only/s1/rep-1";
  ASSERT_TRUE(fs::is_regular_file(rep1 + "/manifest.yaml"));
  ASSERT_TRUE(fs::is_regular_file(out + "/runs/encoder-only/s1/rep-2/manifest.yaml"));

  // Both repeats are the same deterministic run: the cell is its RMSE with a spread of zero.
  const AteResult ate = ComputeAte(ReadTrajectory(rep1 + "/groundtruth.tum"),
                                   ReadTrajectory(rep1 + "/trajectory.tum"));
  char cell[64];
  std::snprintf(cell, sizeof(cell), "%.4f (0.0000)", ate.translation_m.rmse);
  const auto rows = CsvTable(Slurp(out + "/tables.csv"), "Absolute trajectory error");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1][2], cell);
  const std::string md = Slurp(out + "/report.md");
  EXPECT_NE(md.find("with 2 repeats each cell is mean (std) over the repeats"), std::string::npos);
  EXPECT_NE(md.find("Runs: 2."), std::string::npos);

  // The render of the first sequence's run, when the viewer is built.
  if (fs::exists(BuildDir() + "/bin/stereobench-viewer")) {
    EXPECT_TRUE(fs::is_regular_file(out + "/renders/encoder-only-s1.png")) << r.output;
    EXPECT_NE(md.find("(renders/encoder-only-s1.png)"), std::string::npos);
    EXPECT_NE(Slurp(out + "/report.html").find("Render of encoder-only on s1"), std::string::npos);
  } else {
    EXPECT_NE(md.find("Renders skipped"), std::string::npos);
  }
}

// Two compares into one --out at once wrote their runs and reports over each other: with two
// different experiments, report B showed A's numbers. The first holds the folder for the whole
// sweep (a lock on DIR/compare.lock); a second is refused before it runs anything, exit 2, with a
// message naming the holder, and has the folder once the holder has ended, however it ended.
TEST(CompareCommand, SecondCompareIntoABusyFolderIsRefusedAndNamesTheHolder) {
  const std::string dir = FreshDir("compare_out", "lock");
  const std::string out = dir + "/out";
  std::ofstream(dir + "/a.yaml") << "name: lock-a\n"
                                 << "sequences: [ { spec: \"" << kSeq1 << "\", label: s1 } ]\n"
                                 << "variants: [ " COMPARE_FIXTURE_DIR "/hang.yaml ]\n"
                                 << "tables: [ ate ]\n";
  std::ofstream(dir + "/b.yaml") << "name: lock-b\n"
                                 << "sequences: [ { spec: \"" << kSeq1 << "\", label: s1 } ]\n"
                                 << "variants: [ " SB_SOURCE_DIR "/pipelines/encoder-only.yaml ]\n"
                                 << "tables: [ ate ]\n";
  // A: its one run hangs in the fusion plugin at frame 3 until A is killed.
  const std::string a_command =
      "cd " SB_SOURCE_DIR " && STEREOBENCH_CACHE_DIR=" + BuildDir() +
      "/cache exec " STEREOBENCH_BINARY " compare " + dir + "/a.yaml --out " + out +
      " --plugin-path " COMPARE_TEST_PLUGIN_DIR " --run-timeout 120 > " + dir + "/a.log 2>&1";
  const pid_t a = ::fork();
  if (a == 0) {
    ::execl("/bin/sh", "sh", "-c", a_command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ASSERT_GT(a, 0);
  // A's run has started once its log exists; A holds the folder from before that.
  bool started = false;
  for (int i = 0; i < 600 && !started; ++i) {
    started = fs::exists(out + "/runs/hang/s1/log.txt");
    if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const Result b = started ? Stereobench("compare " + dir + "/b.yaml --out " + out) : Result{};
  ::kill(a, SIGKILL);
  int status = 0;
  ::waitpid(a, &status, 0);
  ASSERT_TRUE(started) << Slurp(dir + "/a.log");

  EXPECT_EQ(b.exit_code, 2) << b.output;
  char host[256] = "";
  ::gethostname(host, sizeof(host) - 1);
  EXPECT_NE(
      b.output.find(out + ": in use by another compare (pid " + std::to_string(a) + " on host " +
                    host + ", experiment 'lock-a' (" + dir + "/a.yaml), started 20"),
      std::string::npos)
      << b.output;
  EXPECT_NE(b.output.find("lock " + out + "/compare.lock"), std::string::npos) << b.output;
  // B ran nothing and wrote no report.
  EXPECT_FALSE(fs::exists(out + "/runs/encoder-only"));
  EXPECT_FALSE(fs::exists(out + "/report.md"));

  // A was killed, not ended cleanly: the folder is free all the same.
  const Result again = Stereobench("compare " + dir + "/b.yaml --out " + out);
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("runs       1 ok, 0 skipped, 0 failed"), std::string::npos)
      << again.output;
  EXPECT_NE(Slurp(out + "/report.md").find("encoder-only"), std::string::npos);
}

TEST(CompareCommand, ExperimentErrorsExitWith2AndTheirPositions) {
  const Result r = Stereobench("compare tests/compare/fixtures/errors.yaml --out " +
                               FreshDir("compare_out", "errors") + "/out");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("tests/compare/fixtures/errors.yaml:14:1: tabels: unknown key; did you "
                          "mean 'tables'?"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("tests/compare/fixtures/bad-pipeline.yaml:5:3: fusion.sourse"),
            std::string::npos)
      << r.output;
  const Result usage = Stereobench("compare --jobs 0");
  EXPECT_EQ(usage.exit_code, 2);
  EXPECT_NE(usage.output.find("--jobs: expected an integer >= 1, got '0'"), std::string::npos);
}

}  // namespace
}  // namespace stereobench
