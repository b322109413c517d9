// `stereobench validate FILE... [--plugin-path DIR]...`: checks pipeline files against the
// installed plugins without running anything.
#include "commands.h"
#include "stereobench/error.h"
#include "stereobench/host/loader.h"
#include "stereobench/host/pipeline_config.h"

#include <cstdio>
#include <string>
#include <vector>

namespace stereobench {
namespace {

constexpr const char* kUsage =
    "usage: stereobench validate FILE... [--plugin-path DIR]...\n"
    "  checks each pipeline file against the installed plugins; exit code 2 if any has errors\n";

}  // namespace

int CmdValidate(const Args& args) {
  std::vector<std::string> files;
  std::vector<std::string> plugin_dirs;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (a == "--plugin-path") {
      if (i + 1 == args.size()) {
        std::fprintf(stderr, "stereobench validate: --plugin-path needs a directory\n%s", kUsage);
        return 2;
      }
      plugin_dirs.push_back(args[++i]);
    } else if (a.rfind("--plugin-path=", 0) == 0) {
      plugin_dirs.push_back(a.substr(a.find('=') + 1));
    } else if (a.size() > 1 && a[0] == '-') {
      std::fprintf(stderr, "stereobench validate: unknown option '%s'\n%s", a.c_str(), kUsage);
      return 2;
    } else {
      files.push_back(a);
    }
  }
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
      std::printf("%s: ok (%s)\n", file.c_str(), pipeline.name.c_str());
    } catch (const Error& e) {  // ConfigError: every diagnostic; Error: unreadable file
      std::fprintf(stderr, "%s\n", e.what());
      all_ok = false;
    }
  }
  return all_ok ? 0 : 2;
}

}  // namespace stereobench
