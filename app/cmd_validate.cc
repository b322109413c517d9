// `stereobench validate FILE... [--plugin-path DIR]...`: checks pipeline files against the
// installed plugins without running anything.
#include "cli.h"
#include "commands.h"
#include "stereobench/error.h"
#include "stereobench/host/dataset_spec.h"
#include "stereobench/host/loader.h"
#include "stereobench/host/pipeline_config.h"
#include "stereobench/host/runner.h"

#include <cstdio>
#include <string>
#include <vector>

namespace stereobench {
namespace {

constexpr const char* kUsage =
    "usage: stereobench validate FILE... [--dataset SPEC] [--plugin-path DIR]...\n"
    "  checks each pipeline file against the installed plugins; exit code 2 if any has errors\n"
    "  --dataset SPEC  also checks that the dataset meets what the pipeline's plugins need\n"
    "                  (wheel odometry, ...), as `run` does before its first frame\n";

}  // namespace

int CmdValidate(const Args& args) {
  std::vector<std::string> files;
  std::vector<std::string> plugin_dirs;
  std::string dataset_text;
  CommandLine cli("stereobench validate", kUsage);
  cli.Positionals("FILE", &files);
  cli.Value("--dataset", &dataset_text);
  cli.Repeated("--plugin-path", &plugin_dirs);
  if (const int rc = cli.Parse(args); rc >= 0) return rc;
  if (files.empty()) {
    std::fprintf(stderr, "stereobench validate: no pipeline file given\n%s", kUsage);
    return 2;
  }

  PluginRegistry registry;
  registry.Scan(PluginRegistry::DefaultSearchPath(plugin_dirs));
  // A refused plugin shows up later as "unknown plugin": say why it is missing.
  for (const std::string& refusal : registry.refusals()) {
    std::fprintf(stderr, "note: plugin refused: %s\n", refusal.c_str());
  }

  bool all_ok = true;
  for (const std::string& file : files) {
    try {
      const PipelineConfig pipeline = LoadPipeline(file, registry);
      if (!dataset_text.empty()) {
        const DatasetSpec dataset = ParseDatasetSpec(dataset_text, registry);
        const std::vector<std::string> unmet = CheckNeeds(pipeline, dataset, registry);
        if (!unmet.empty()) {
          for (const std::string& u : unmet)
            std::fprintf(stderr, "%s: %s\n", file.c_str(), u.c_str());
          all_ok = false;
          continue;
        }
        std::printf("%s: ok (%s) on %s\n", file.c_str(), pipeline.name.c_str(),
                    dataset_text.c_str());
        continue;
      }
      std::printf("%s: ok (%s)\n", file.c_str(), pipeline.name.c_str());
    } catch (const Error& e) {  // ConfigError: every diagnostic; Error: unreadable file
      std::fprintf(stderr, "%s\n", e.what());
      all_ok = false;
    }
  }
  return all_ok ? 0 : 2;
}

}  // namespace stereobench
