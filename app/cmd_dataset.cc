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
//
//   stereobench dataset import SPEC --out DIR [--frames N] [--force] [--plugin-path D]
//   stereobench dataset export native:DIR --format kitti|euroc|rosbag --out OUT [--force]
//
// convert any readable dataset into the native format, and a native sequence into the KITTI,
// EuRoC or ROS 1 bag layout (dataset_convert.h); both write a temporary folder beside the output
// and rename it at the end.
#include "cli.h"
#include "commands.h"
#include "stereobench/datasets/dataset_convert.h"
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
    "scenarios: straight, lab-wall, loop, corridor, road-bend, rough-road\n";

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

constexpr const char kImportUsage[] =
    "usage: stereobench dataset import SPEC --out DIR [--frames N] [--force] [--plugin-path D]\n"
    "  reads SPEC through its source plugin, as `stereobench run` does, and writes it into DIR\n"
    "  in the native format: rectified images (PNG), calib.yaml, robot.yaml and odometry.csv\n"
    "  (wheel ticks, when the source has them), groundtruth.csv (when it has ground truth),\n"
    "  frames.csv, and metadata.yaml (the spec, whether the odometry was simulated, the frame of\n"
    "  the trajectory files). A run on DIR gives the trajectory of a run on SPEC.\n"
    "  --frames N  the first N frames only\n"
    "  --force     replace a DIR that is not empty\n"
    "  DIR is written as a temporary folder beside it and renamed at the end.\n";

// The source of `spec`, opened as a run opens it (runner.cc: the registry's instance, Open on
// the location); a failure names the plugin, as a run's does.
PluginInstance<Source> OpenSource(const DatasetSpec& spec, const PluginRegistry& registry) {
  PluginInstance<Source> source =
      registry.Create<Source>(spec.source_plugin, spec.params, DefaultHostServices());
  try {
    source->Open(spec.location);
  } catch (const Error& e) {
    if (e.code() != ErrorCode::kInput && e.code() != ErrorCode::kConfig) {
      throw Error(ErrorCode::kPlugin,
                  "source plugin '" + spec.source_plugin + "' failed: " + e.what());
    }
    throw Error(e.code(), "source plugin '" + spec.source_plugin + "': " + e.what());
  } catch (const std::exception& e) {
    throw Error(ErrorCode::kPlugin,
                "source plugin '" + spec.source_plugin + "' failed: " + e.what());
  }
  return source;
}

// The existing folder a spec reads (native, kitti, euroc, a bag's folder), to keep --out out of it.
std::vector<InputLocation> SpecInputs(const DatasetSpec& spec) {
  std::error_code ec;
  if (spec.location.empty() || !std::filesystem::exists(spec.location, ec)) return {};
  std::filesystem::path p(spec.location);
  if (!std::filesystem::is_directory(p, ec)) p = p.parent_path();
  return {{"the dataset " + spec.text, p.string()}};
}

int Import(const Args& args) {
  std::string spec_text, out_dir;
  std::vector<std::string> plugin_dirs;
  std::optional<std::string> frames_text;
  bool force = false;
  CommandLine cli("stereobench dataset import", kImportUsage);
  cli.Positional("SPEC", &spec_text);
  cli.Value("--out", &out_dir);
  cli.Value("--frames", &frames_text);
  cli.Flag("--force", &force);
  cli.Repeated("--plugin-path", &plugin_dirs);
  if (const int rc = cli.Parse(args); rc >= 0) return rc;
  if (spec_text.empty()) return cli.UsageError("a dataset spec is required");
  if (out_dir.empty()) return cli.UsageError("--out DIR is required");
  datasets::ImportOptions options;
  options.spec = spec_text;
  if (frames_text &&
      !ParseIntegerFlag("dataset import", "--frames", *frames_text, 1, &options.max_frames)) {
    return 2;
  }
  PluginRegistry registry;
  registry.Scan(PluginRegistry::DefaultSearchPath(plugin_dirs));
  const DatasetSpec spec = ParseDatasetSpec(spec_text, registry);
  if (!spec.faults.values().empty()) {
    return cli.UsageError("'" + spec_text +
                          "': fault.* keys inject faults into a run; an import copies the "
                          "dataset as it is (leave them out)");
  }
  RefuseOutputOverlappingInputs("--out", out_dir, SpecInputs(spec));
  datasets::ImportStats stats;
  datasets::WriteFolderAtomically(out_dir, force, [&](const std::string& tmp) {
    PluginInstance<Source> source = OpenSource(spec, registry);
    try {
      stats = datasets::ImportToNative(source.get(), tmp, options);
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      // Not ours: what the source's Next threw beyond stereobench::Error.
      throw Error(ErrorCode::kPlugin,
                  "source plugin '" + spec.source_plugin + "' failed: " + e.what());
    }
  });
  for (const std::string& note : stats.notes) std::printf("note: %s\n", note.c_str());
  // The odometry the sequence had: wheel ticks, odometry poses (nav_msgs/Odometry), or none.
  const std::string odometry =
      stats.pose_odometry_samples > 0
          ? std::to_string(stats.pose_odometry_samples) + " odometry poses"
          : std::to_string(stats.odometry_samples) + " wheel odometry samples";
  std::printf("%s: %lld frames, %s, %lld ground-truth poses from %s\n", out_dir.c_str(),
              static_cast<long long>(stats.frames), odometry.c_str(),
              static_cast<long long>(stats.groundtruth_poses), spec_text.c_str());
  return 0;
}

constexpr const char kExportUsage[] =
    "usage: stereobench dataset export native:DIR --format kitti|euroc|rosbag --out OUT "
    "[--force]\n"
    "  writes a native sequence into OUT in another dataset's layout:\n"
    "  kitti   sequences/00/{image_0,image_1,calib.txt,times.txt}, poses/00.txt (camera 0 in\n"
    "          the first camera 0's frame; when every frame has ground truth)\n"
    "  euroc   mav0/cam0|cam1/{data/*.png,data.csv,sensor.yaml} (rectified, zero distortion,\n"
    "          T_BS), mav0/state_groundtruth_estimate0/data.csv\n"
    "  rosbag  sequence.bag (ROS 1, uncompressed, indexed): /stereo/left|right/image_raw (mono8)\n"
    "          and camera_info (rectified P), /wheel_ticks (Int64MultiArray), /groundtruth\n"
    "          (PoseStamped), /tf_static (base_link -> cam0); robot.yaml beside it\n"
    "  What a format cannot hold (wheel odometry in kitti and euroc) is dropped with a note;\n"
    "  the last line names the spec that reads OUT back.\n"
    "  --force  replace an OUT that is not empty\n";

int Export(const Args& args) {
  std::string spec_text, out_dir, format_text;
  bool force = false;
  std::vector<std::string> plugin_dirs;
  CommandLine cli("stereobench dataset export", kExportUsage);
  cli.Positional("SPEC", &spec_text);
  cli.Value("--format", &format_text);
  cli.Value("--out", &out_dir);
  cli.Flag("--force", &force);
  cli.Repeated("--plugin-path", &plugin_dirs);
  if (const int rc = cli.Parse(args); rc >= 0) return rc;
  if (spec_text.empty()) return cli.UsageError("a native sequence is required (native:DIR)");
  if (format_text.empty()) return cli.UsageError("--format kitti|euroc|rosbag is required");
  if (out_dir.empty()) return cli.UsageError("--out OUT is required");
  const datasets::ExportFormat format = datasets::ParseExportFormat(format_text);
  PluginRegistry registry;
  registry.Scan(PluginRegistry::DefaultSearchPath(plugin_dirs));
  const DatasetSpec spec = ParseDatasetSpec(spec_text, registry);
  if (spec.source_plugin != "native") {
    return cli.UsageError("'" + spec_text +
                          "': only native sequences are exported (import another dataset "
                          "first: stereobench dataset import SPEC --out DIR)");
  }
  if (!spec.params.values().empty() || !spec.faults.values().empty()) {
    return cli.UsageError("'" + spec_text + "': an export copies the folder as it is: no keys");
  }
  RefuseOutputOverlappingInputs("--out", out_dir, SpecInputs(spec));
  datasets::ExportStats stats;
  datasets::WriteFolderAtomically(out_dir, force, [&](const std::string& tmp) {
    stats = datasets::ExportNative(spec.location, format, tmp, out_dir);
  });
  for (const std::string& note : stats.notes) std::printf("note: %s\n", note.c_str());
  std::printf("%s: %lld frames as %s; read back with --dataset '%s'\n", out_dir.c_str(),
              static_cast<long long>(stats.frames), format_text.c_str(), stats.spec.c_str());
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
    {"import",
     "import SPEC --out DIR                     any readable dataset into the native "
     "format",
     &Import},
    {"export",
     "export native:DIR --format F --out OUT    a native sequence as kitti, euroc or "
     "rosbag",
     &Export},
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
