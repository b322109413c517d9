// `stereobench dataset SUBCOMMAND ...`: the dataset tools. Each subcommand is one entry of
// kSubcommands (name, one line for the usage, the function that takes the words after its
// name); the work itself is done by the datasets library (synthetic.h, native_format.h).
//
//   stereobench dataset synth --scenario NAME --seed N --out DIR [--frames N] [--width W]
//                             [--height H] [--key value ...]
//
// renders a synthetic sequence into DIR (native format) and prints the frames generated and the
// generation speed. Every generator option (synthetic.h, SyntheticOptions) can be given as
// --name value; --list-options prints them with their scenario defaults.
//
//   stereobench dataset info rosbag:BAG[?left=TOPIC&right=TOPIC&odometry=TOPIC&groundtruth=TOPIC]
//
// lists a bag's topics, types, counts and rates and the topics a run would read (rosbag.h,
// DescribeRosbag).
#include "cli.h"
#include "commands.h"
#include "stereobench/datasets/rosbag.h"
#include "stereobench/datasets/synthetic.h"
#include "stereobench/error.h"
#include "stereobench/host/dataset_spec.h"
#include "stereobench/host/loader.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace stereobench {
namespace {

constexpr const char kSynthUsage[] =
    "usage: stereobench dataset synth --scenario NAME --seed N --out DIR [--frames N]\n"
    "                                 [--width W] [--height H] [--key value ...]\n"
    "       stereobench dataset synth --scenario NAME --seed N --list-options\n"
    "  renders a synthetic sequence into DIR (native format); every generator option\n"
    "  (--list-options prints them with the scenario's defaults) is given as --key value\n"
    "scenarios: straight, lab-wall, loop, corridor, road-bend\n";

int Synth(const Args& args) {
  std::string scenario, out_dir;
  std::optional<std::string> seed_text;
  bool list = false;
  CommandLine cli("stereobench dataset synth", kSynthUsage);
  cli.Value("--scenario", &scenario);
  cli.Value("--seed", &seed_text);
  cli.Value("--out", &out_dir);
  cli.Flag("--list-options", &list);
  // Every other field of SyntheticOptions is an option of its own, by its field name.
  std::vector<std::string> keys;
  for (const auto& [key, value] : datasets::SyntheticOptionValues(datasets::SyntheticOptions{})) {
    if (key != "scenario" && key != "seed") keys.push_back(key);
  }
  std::vector<std::string> values(keys.size());  // sized first: the options point into it
  std::map<const CLI::Option*, std::string> generator_options;
  std::string names;
  for (size_t i = 0; i < keys.size(); ++i) {
    generator_options[cli.Value("--" + keys[i], &values[i])] = keys[i];
    names += (names.empty() ? "" : ", ") + keys[i];
  }
  cli.SetUnknownOptionNote("generator options: " + names);
  if (const int rc = cli.Parse(args); rc >= 0) return rc;

  if (scenario.empty()) return cli.UsageError("--scenario is required");
  uint64_t seed = 1;
  if (seed_text) {
    datasets::SyntheticOptions probe;
    datasets::SetSyntheticOption("seed", *seed_text, &probe);
    seed = probe.seed;
  }
  datasets::SyntheticOptions options = datasets::ScenarioDefaults(scenario, seed);
  // In the order given, as before: a later option may depend on an earlier one's range.
  for (const CLI::Option* given : cli.parse_order()) {
    const auto it = generator_options.find(given);
    if (it != generator_options.end()) {
      datasets::SetSyntheticOption(it->second, cli.Results(given).back(), &options);
    }
  }
  datasets::ValidateSyntheticOptions(options);
  if (list) {
    for (const auto& [key, value] : datasets::SyntheticOptionValues(options)) {
      std::printf("%s: %s\n", key.c_str(), value.c_str());
    }
    return 0;
  }
  if (out_dir.empty()) return cli.UsageError("--out DIR is required");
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
  const datasets::GenerateStats stats = datasets::GenerateSequence(options, out_dir);
  std::printf(
      "%s: %d frames generated (%dx%d stereo) in %.2f s: %.1f frames/s; one-core CPU "
      "time %.2f s: %.1f frames/s; rendering alone %.1f frames/s\n",
      out_dir.c_str(), stats.frames, options.width, options.height, stats.seconds,
      stats.frames / std::max(stats.seconds, 1e-9), stats.cpu_seconds,
      stats.frames / std::max(stats.cpu_seconds, 1e-9),
      stats.frames / std::max(stats.render_seconds, 1e-9));
  return 0;
}

constexpr const char kInfoUsage[] =
    "usage: stereobench dataset info rosbag:BAG[?left=TOPIC&right=TOPIC&odometry=TOPIC&"
    "groundtruth=TOPIC] [--plugin-path DIR]\n"
    "  lists the topics, types, counts and rates of a ROS 1 bag or a ROS 2 sqlite3 bag, and the\n"
    "  topics a rosbag: run would read (the keys steer that choice as they do for a run)\n";

int Info(const Args& args) {
  std::string spec_text;
  std::vector<std::string> plugin_dirs;
  CommandLine cli("stereobench dataset info", kInfoUsage);
  cli.Positional("SPEC", &spec_text);
  cli.Repeated("--plugin-path", &plugin_dirs);
  if (const int rc = cli.Parse(args); rc >= 0) return rc;
  if (spec_text.empty()) return cli.UsageError("a dataset spec is required (rosbag:BAG)");
  PluginRegistry registry;
  registry.Scan(PluginRegistry::DefaultSearchPath(plugin_dirs));
  // The spec as a run reads it: the rosbag source's declared keys, validated.
  const DatasetSpec spec = ParseDatasetSpec(spec_text, registry);
  if (spec.source_plugin != "rosbag") {
    return cli.UsageError("'" + spec_text + "': only rosbag: specs are listed (other datasets: " +
                          "run `stereobench validate PIPELINE --dataset SPEC`)");
  }
  datasets::RosbagOptions options;
  const std::pair<const char*, std::string*> topics[] = {
      {"left", &options.left},
      {"right", &options.right},
      {"left_info", &options.left_info},
      {"right_info", &options.right_info},
      {"odometry", &options.odometry},
      {"groundtruth", &options.groundtruth},
      {"groundtruth_file", &options.groundtruth_file}};
  for (const auto& [key, value] : topics) {
    if (spec.params.Has(key)) *value = spec.params.GetString(key);
  }
  std::fputs(datasets::DescribeRosbag(spec.location, options).c_str(), stdout);
  return 0;
}

struct Subcommand {
  const char* name;
  const char* synopsis;  // its line in `stereobench dataset --help`
  int (*run)(const Args& args);
};

// The dataset subcommands, in the order of the usage text. A new one is a function and a line.
const Subcommand kSubcommands[] = {
    {"synth", "synth --scenario NAME --seed N --out DIR  render a synthetic sequence", &Synth},
    {"info", "info rosbag:BAG                           a bag's topics, types, counts, rates",
     &Info},
};

std::string Usage() {
  std::string usage = "usage: stereobench dataset SUBCOMMAND [OPTIONS]\n\nsubcommands:\n";
  for (const Subcommand& s : kSubcommands) usage += std::string("  ") + s.synopsis + "\n";
  usage += "\n`stereobench dataset SUBCOMMAND --help` lists its options\n";
  return usage;
}

}  // namespace

int CmdDataset(const Args& args) {
  if (args.empty()) {
    std::fputs(Usage().c_str(), stderr);
    return 2;
  }
  if (args[0] == "--help" || args[0] == "-h") {
    std::fputs(Usage().c_str(), stdout);
    return 0;
  }
  for (const Subcommand& s : kSubcommands) {
    if (args[0] != s.name) continue;
    try {
      return s.run(Args(args.begin() + 1, args.end()));
    } catch (const Error& e) {
      // Each error keeps its code: a bad option or value is 2 (kConfig), an unreadable input 3,
      // an output that cannot be written 5 (docs/usage.md).
      std::fprintf(stderr, "stereobench dataset %s: %s\n", s.name, e.what());
      return e.exit_code();
    }
  }
  std::string names;
  for (const Subcommand& s : kSubcommands)
    names += (names.empty() ? "" : ", ") + std::string(s.name);
  std::fprintf(stderr, "stereobench dataset: unknown subcommand '%s' (expected %s)\n%s",
               args[0].c_str(), names.c_str(), Usage().c_str());
  return 2;
}

}  // namespace stereobench
