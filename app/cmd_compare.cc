// `stereobench compare EXPERIMENT.yaml --out DIR`: every (variant, sequence, repeat) of an
// experiment as its own `stereobench run` process, then one report (report.md, report.html,
// tables.csv, tables.tex, plots, renders).
#include "cli.h"
#include "commands.h"
#include "git_revision.h"
#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"
#include "stereobench/host/compare.h"
#include "stereobench/host/experiment_config.h"
#include "stereobench/host/loader.h"
#include "stereobench/host/slurm_executor.h"
#include "stereobench/reports/experiment_report.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <unistd.h>
#include <utility>
#include <vector>

namespace stereobench {
namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: stereobench compare EXPERIMENT.yaml --out DIR [--jobs N] [--repeat N]\n"
    "                           [--plugin-path DIR]... [--run-timeout S]\n"
    "                           [--frame-timeout S] [--memory-limit-mb M]\n"
    "                           [--plot-format png|svg|pdf] [--quiet]\n"
    "  --jobs N             runs at the same time (default: the number of CPUs)\n"
    "  --repeat N           runs of every (variant, sequence) (default: the file's)\n"
    "  --run-timeout S      kill a run after S seconds (default: none)\n"
    "  --frame-timeout S    stop a run when one frame takes longer than S seconds\n"
    "                       (default: none); the report names the frame and plugin\n"
    "  --memory-limit-mb M  address-space limit of each run (default: none)\n"
    "  --plot-format F      png, svg or pdf: the files in DIR/plots/ (default png;\n"
    "                       pdf for a paper); report.html embeds PNG either way\n"
    "  --executor local|slurm  where the runs run (default: the file's, else local);\n"
    "                       slurm: one `sbatch --array` job, --run-timeout and\n"
    "                       --memory-limit-mb become --time and --mem, --jobs the\n"
    "                       array's throttle (docs/cluster.md)\n"
    "  --no-wait            (slurm) submit, print the job id and return\n"
    "  --dry-run            (slurm) print the sbatch script, submit nothing\n"
    "  stereobench compare --collect DIR [--no-wait]\n"
    "                       (slurm) wait for DIR's runs still queued, report the\n"
    "                       others with their Slurm state, write the report\n"
    "  DIR is locked while the compare runs (DIR/compare.lock, which names the\n"
    "  holder): a second compare into the same DIR is refused\n"
    "exit status: 0 all runs ok, 1 some runs failed (the report is written),\n"
    "             2 bad experiment file or option, or DIR in use by another compare\n"
    "             (the message names its pid, host, experiment and start time),\n"
    "             5 an output that cannot be written\n";

bool NewerOrSame(const std::string& a, const std::string& b) {
  std::error_code ec1, ec2;
  const auto ta = fs::last_write_time(a, ec1);
  const auto tb = fs::last_write_time(b, ec2);
  return !ec1 && !ec2 && ta >= tb;
}

// Renders each variant's run on every sequence with `stereobench render` (which execs the
// viewer); returns (caption, PNG path relative to `out_dir`) and adds a note for each one missing.
std::vector<std::pair<std::string, std::string>> RenderSequences(
    const ExperimentConfig& experiment, const CompareResult& result, const std::string& exe,
    const std::string& out_dir, bool quiet, std::vector<std::string>* notes) {
  std::vector<std::pair<std::string, std::string>> renders;
  const std::string viewer = (fs::path(exe).parent_path() / "stereobench-viewer").string();
  if (::access(viewer.c_str(), X_OK) != 0) {
    notes->push_back("Renders skipped: " + viewer +
                     " is not built (it needs STEREOBENCH_BUILD_VIEWER=ON, VTK and PCL)");
    return renders;
  }
  EnsureWritableDir(out_dir + "/renders");
  for (size_t s = 0; s < experiment.sequences.size(); ++s) {
    for (size_t v = 0; v < experiment.variants.size(); ++v) {
      const CompareRun* run = nullptr;
      for (int rep = 0; rep < result.repeats && run == nullptr; ++rep) {
        const CompareRun* r = result.Find(v, s, rep);
        if (r != nullptr && r->has_results()) run = r;
      }
      const std::string where =
          experiment.variants[v].label + " on " + experiment.sequences[s].label;
      if (run == nullptr) {
        notes->push_back("No render of " + where + ": its run failed");
        continue;
      }
      const std::string stem =
          experiment.variants[v].dir_name + "-" + experiment.sequences[s].dir_name;
      const std::string name = "renders/" + stem + ".png";
      const std::string png = out_dir + "/" + name;
      // A render at least as new as its run's manifest is still the render of that run.
      if (NewerOrSame(png, run->dir + "/manifest.yaml")) {
        renders.emplace_back("Render of " + where, name);
        continue;
      }
      ChildOptions child;
      child.argv = {exe, "render", run->dir, "--out", png};
      child.log_path = out_dir + "/renders/" + stem + ".log";
      child.timeout_s = 300;
      const ChildResult r = ChildProcess(std::move(child)).Wait();
      if (r.ok()) {
        renders.emplace_back("Render of " + where, name);
      } else {
        notes->push_back("Render of " + where + " failed: " + r.reason);
      }
      if (!quiet) {
        std::printf("render  %-40s %s %6.1f s\n", where.c_str(), r.ok() ? "ok" : "failed",
                    r.seconds);
        std::fflush(stdout);
      }
    }
  }
  return renders;
}

}  // namespace

int CmdCompare(const Args& raw_args) {
  if (raw_args.size() == 2 && raw_args[0] == "--slurm-task") return RunSlurmArrayTask(raw_args[1]);
  // "--collect=DIR" as "--collect DIR", which ExpandCollectArgs looks for.
  Args args;
  for (const std::string& a : raw_args) {
    if (a.rfind("--collect=", 0) == 0) {
      args.push_back("--collect");
      args.push_back(a.substr(std::string("--collect=").size()));
    } else {
      args.push_back(a);
    }
  }
  SlurmCompareOptions slurm;
  CommandLine cli("stereobench compare", kUsage);
  bool help = false;
  for (const std::string& a : args) help = help || a == "--help" || a == "-h";
  // --help needs no saved command to expand.
  slurm.collect = !help && ExpandCollectArgs(&args);
  // The flags after --collect DIR override the saved ones.
  if (slurm.collect) cli.AllowRepeats();
  std::optional<ExperimentExecutor> executor;
  std::string experiment_file;
  CompareOptions options;
  bool quiet = false, no_wait = false;
  std::optional<std::string> jobs_text, repeat_text, run_timeout_text, frame_timeout_text,
      memory_text, plot_format_text, executor_text;
  cli.Positional("EXPERIMENT", &experiment_file);
  cli.Value("--out", &options.out_dir);
  cli.Value("--jobs", &jobs_text);
  cli.Value("--repeat", &repeat_text);
  cli.Repeated("--plugin-path", &options.plugin_dirs);
  cli.Value("--run-timeout", &run_timeout_text);
  cli.Value("--frame-timeout", &frame_timeout_text);
  cli.Value("--memory-limit-mb", &memory_text);
  cli.Value("--plot-format", &plot_format_text);
  cli.Value("--executor", &executor_text);
  cli.Flag("--quiet,-q", &quiet);
  cli.Flag("--no-wait", &no_wait);
  cli.Flag("--dry-run", &slurm.dry_run);
  // Shown in the usage; consumed by ExpandCollectArgs before the parse.
  std::string collect_dir;
  cli.Value("--collect", &collect_dir);
  if (const int rc = cli.Parse(args); rc >= 0) return rc;
  if (no_wait) slurm.wait = false;

  int64_t n = 0;
  if (jobs_text) {
    if (!ParseIntegerFlag("compare", "--jobs", *jobs_text, 1, &n)) return 2;
    options.jobs = static_cast<int>(n);
  }
  if (repeat_text) {
    if (!ParseIntegerFlag("compare", "--repeat", *repeat_text, 1, &n)) return 2;
    options.repeats = static_cast<int>(n);
  }
  if (run_timeout_text && !ParseNumberFlag("compare", "--run-timeout", *run_timeout_text, 0.001,
                                           &options.run_timeout_s)) {
    return 2;
  }
  if (frame_timeout_text && !ParseNumberFlag("compare", "--frame-timeout", *frame_timeout_text,
                                             0.001, &options.frame_timeout_s)) {
    return 2;
  }
  if (memory_text) {
    if (!ParseIntegerFlag("compare", "--memory-limit-mb", *memory_text, 1, &n)) return 2;
    options.memory_limit_mb = n;
  }
  PlotFormat plot_format = PlotFormat::kPng;
  if (plot_format_text) {
    try {
      plot_format = ParsePlotFormat(*plot_format_text);
    } catch (const Error& e) {
      std::fprintf(stderr, "stereobench compare: --plot-format: %s\n", e.what());
      return 2;
    }
  }
  if (executor_text) {
    if (*executor_text != "local" && *executor_text != "slurm") {
      return cli.UsageError("--executor: expected local or slurm, got '" + *executor_text + "'");
    }
    executor = *executor_text == "slurm" ? ExperimentExecutor::kSlurm : ExperimentExecutor::kLocal;
  }
  if (experiment_file.empty() || options.out_dir.empty()) {
    return cli.UsageError("EXPERIMENT and --out are required");
  }

  PluginRegistry registry;
  registry.Scan(PluginRegistry::DefaultSearchPath(options.plugin_dirs));
  for (const std::string& r : registry.refusals()) {
    std::fprintf(stderr, "warning: plugin refused: %s\n", r.c_str());
  }
  const ExperimentConfig experiment = LoadExperiment(experiment_file, registry);
  if (!executor) executor = experiment.executor;
  if (*executor == ExperimentExecutor::kLocal && (slurm.collect || !slurm.wait || slurm.dry_run)) {
    std::fprintf(stderr,
                 "stereobench compare: --collect, --no-wait and --dry-run are for the "
                 "Slurm executor (--executor slurm, or executor: slurm in %s)\n",
                 experiment_file.c_str());
    return 2;
  }
  // Held until the report is written: runs, renders and report are this sweep's alone.
  std::optional<OutputFolderLock> lock;
  if (!slurm.dry_run) {
    lock.emplace(options.out_dir, "'" + experiment.name + "' (" + experiment_file + ")");
  }

  options.git_revision = STEREOBENCH_GIT_REVISION;
  options.executable = SelfExecutable();
  const int repeats = options.repeats > 0 ? options.repeats : experiment.repeats;
  const size_t jobs = options.jobs > 0 ? static_cast<size_t>(options.jobs)
                                       : std::max(1u, std::thread::hardware_concurrency());
  if (!quiet && !slurm.dry_run) {
    const std::string where = *executor == ExperimentExecutor::kSlurm
                                  ? std::string("in a Slurm job array")
                                  : std::to_string(jobs) + " at a time";
    std::printf("experiment %s: %zu variants x %zu sequences x %d repeat(s), %s\n",
                experiment.name.c_str(), experiment.variants.size(), experiment.sequences.size(),
                repeats, where.c_str());
    std::fflush(stdout);
  }
  options.on_finished = [&](const CompareRun& run, size_t done, size_t total) {
    if (quiet) return;
    std::string where = experiment.sequences[run.sequence].label;
    if (repeats > 1) where += " rep " + std::to_string(run.repeat + 1);
    std::printf("[%zu/%zu] %-24s %-24s %-7s %6.1f s%s%s\n", done, total,
                experiment.variants[run.variant].label.c_str(), where.c_str(), ToString(run.state),
                run.seconds, run.reason.empty() ? "" : "  ", run.reason.c_str());
    std::fflush(stdout);
  };
  CompareResult result;
  if (*executor == ExperimentExecutor::kSlurm) {
    slurm.slurm = experiment.slurm;
    slurm.quiet = quiet;
    slurm.progress_bar = !quiet && ::isatty(STDOUT_FILENO) != 0;
    if (const char* poll = std::getenv("STEREOBENCH_SLURM_POLL_S")) {
      slurm.poll_s = std::max(0.1, std::atof(poll));
    }
    for (const std::string& a : args) {
      if (a != "--no-wait" && a != "--dry-run") slurm.command_args.push_back(a);
    }
    if (!RunCompareSlurm(experiment, options, slurm, &result)) return 0;
  } else {
    result = RunCompare(experiment, options);
  }

  std::string command_line = "stereobench compare";
  for (const std::string& a : args) command_line += " " + a;
  ExperimentReportOptions report_options;
  report_options.command_line = command_line;
  report_options.plot_format = plot_format;
  if (experiment.render) {
    report_options.renders = RenderSequences(experiment, result, options.executable,
                                             options.out_dir, quiet, &report_options.notes);
  }
  const ExperimentReport report = BuildExperimentReport(experiment, result, report_options);
  WriteExperimentReport(report, options.out_dir, command_line);

  const size_t failed = result.count(RunState::kFailed);
  if (!quiet) {
    std::printf("runs       %zu ok, %zu skipped, %zu failed in %.1f s\n",
                result.count(RunState::kOk), result.count(RunState::kSkipped), failed,
                result.wall_s);
    std::printf("report     %s/report.md, report.html, tables.csv, tables.tex, results.csv\n",
                options.out_dir.c_str());
  }
  return failed == 0 ? 0 : 1;
}

}  // namespace stereobench
