#include "stereobench/datasets/dataset_command.h"

#include "stereobench/datasets/rosbag.h"
#include "stereobench/datasets/synthetic.h"
#include "stereobench/error.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

namespace stereobench {
namespace datasets {
namespace {

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: stereobench dataset synth --scenario NAME --seed N --out DIR [--frames N]\n"
               "                                 [--width W] [--height H] [--key value ...]\n"
               "       stereobench dataset synth --scenario NAME --seed N --list-options\n"
               "       stereobench dataset info rosbag:BAG   (topics, types, counts, rates)\n"
               "scenarios: straight, lab-wall, loop, corridor, road-bend\n");
}

int Synth(const std::vector<std::string>& args) {
  std::string scenario, out_dir;
  uint64_t seed = 1;
  bool list = false;
  std::vector<std::pair<std::string, std::string>> overrides;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      PrintUsage(stdout);
      return 0;
    }
    if (a == "--list-options") {
      list = true;
      continue;
    }
    if (a.rfind("--", 0) != 0) {
      std::fprintf(stderr, "stereobench dataset synth: unexpected argument '%s'\n", a.c_str());
      PrintUsage(stderr);
      return 2;
    }
    std::string key = a.substr(2), value;
    const size_t eq = key.find('=');
    if (eq != std::string::npos) {
      value = key.substr(eq + 1);
      key = key.substr(0, eq);
    } else if (i + 1 < args.size()) {
      value = args[++i];
    } else {
      std::fprintf(stderr, "stereobench dataset synth: %s needs a value\n", a.c_str());
      return 2;
    }
    if (key == "scenario") {
      scenario = value;
    } else if (key == "out") {
      out_dir = value;
    } else if (key == "seed") {
      SyntheticOptions probe;
      SetSyntheticOption("seed", value, &probe);
      seed = probe.seed;
    } else {
      overrides.emplace_back(key, value);
    }
  }
  if (scenario.empty()) {
    std::fprintf(stderr, "stereobench dataset synth: --scenario is required\n");
    PrintUsage(stderr);
    return 2;
  }
  SyntheticOptions options = ScenarioDefaults(scenario, seed);
  for (const auto& [key, value] : overrides) SetSyntheticOption(key, value, &options);
  ValidateSyntheticOptions(options);
  if (list) {
    for (const auto& [key, value] : SyntheticOptionValues(options)) {
      std::printf("%s: %s\n", key.c_str(), value.c_str());
    }
    return 0;
  }
  if (out_dir.empty()) {
    std::fprintf(stderr, "stereobench dataset synth: --out DIR is required\n");
    PrintUsage(stderr);
    return 2;
  }
  if (std::filesystem::exists(std::filesystem::path(out_dir) / "frames.csv")) {
    // NativeWriter's marker (native_format.cc): the generation there did not finish.
    const bool incomplete = std::filesystem::exists(std::filesystem::path(out_dir) / "INCOMPLETE");
    std::fprintf(stderr,
                 "stereobench dataset synth: %s holds %s already: choose another --out or remove "
                 "it\n",
                 out_dir.c_str(),
                 incomplete ? "an incomplete sequence (an interrupted generation)" : "a sequence");
    return 2;
  }
  const GenerateStats stats = GenerateSequence(options, out_dir);
  std::printf(
      "%s: %d frames generated (%dx%d stereo) in %.2f s: %.1f frames/s; one-core CPU "
      "time %.2f s: %.1f frames/s; rendering alone %.1f frames/s\n",
      out_dir.c_str(), stats.frames, options.width, options.height, stats.seconds,
      stats.frames / std::max(stats.seconds, 1e-9), stats.cpu_seconds,
      stats.frames / std::max(stats.cpu_seconds, 1e-9),
      stats.frames / std::max(stats.render_seconds, 1e-9));
  return 0;
}

}  // namespace

int RunDatasetCommand(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    PrintUsage(args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  try {
    if (args[0] == "synth") return Synth(std::vector<std::string>(args.begin() + 1, args.end()));
    if (args[0] == "info") {
      return RunRosbagInfoCommand(std::vector<std::string>(args.begin() + 1, args.end()));
    }
    std::fprintf(stderr, "stereobench dataset: unknown subcommand '%s' (expected synth or info)\n",
                 args[0].c_str());
    PrintUsage(stderr);
    return 2;
  } catch (const Error& e) {
    std::fprintf(stderr, "stereobench dataset %s: %s\n", args[0].c_str(), e.what());
    return 2;
  }
}

}  // namespace datasets
}  // namespace stereobench
