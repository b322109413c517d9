// `stereobench plugins [--json] [--plugin-path DIR]...`: the installed plugins by kind with their
// parameters, and the files that were refused.
#include "cli.h"
#include "commands.h"
#include "stereobench/host/loader.h"
#include "stereobench/params.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace stereobench {
namespace {

// A number, or null where JSON has none (inf, NaN: an unbounded range).
nlohmann::ordered_json NumberOrNull(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

std::string RangeText(const StereobenchParamSpec& p) {
  if (p.type == SB_PARAM_ENUM) return "{" + std::string(p.choices ? p.choices : "") + "}";
  if (p.type != SB_PARAM_INT && p.type != SB_PARAM_DOUBLE) return "";
  const std::string expected = DescribeExpected(p);
  const size_t in = expected.find(" in ");
  if (in != std::string::npos) return expected.substr(in + 4);
  const size_t ge = expected.find(">=");
  if (ge != std::string::npos) return expected.substr(ge);
  const size_t le = expected.find("<=");
  return le != std::string::npos ? expected.substr(le) : "";
}

void PrintText(const PluginRegistry& registry) {
  for (uint32_t kind = SB_KIND_SOURCE; kind <= SB_KIND_FUSION; ++kind) {
    std::printf("%s:\n", KindName(kind));
    const auto infos = registry.OfKind(kind);
    if (infos.empty()) std::printf("  (none)\n");
    for (const StereobenchPluginInfo* info : infos) {
      std::printf("  %s %s — %s\n", info->name, info->version, info->description);
      if (!NeedsText(info->flags).empty()) {
        std::printf("      needs: %s\n", NeedsList(info->flags).c_str());
      }
      for (uint32_t i = 0; i < info->num_params; ++i) {
        const StereobenchParamSpec& p = info->params[i];
        const std::string unit = p.unit && *p.unit ? std::string(" ") + p.unit : "";
        std::printf("      %-24s %-6s = %-10s %-22s %s\n", p.name, ParamTypeName(p.type),
                    (FormatDefault(p) + unit).c_str(), RangeText(p).c_str(), p.doc);
      }
    }
  }
  if (!registry.refusals().empty()) {
    std::printf("refused:\n");
    for (const std::string& r : registry.refusals()) std::printf("  %s\n", r.c_str());
  }
}

void PrintJson(const PluginRegistry& registry) {
  using Json = nlohmann::ordered_json;
  Json plugins = Json::array();
  for (uint32_t kind = SB_KIND_SOURCE; kind <= SB_KIND_FUSION; ++kind) {
    for (const StereobenchPluginInfo* info : registry.OfKind(kind)) {
      Json parameters = Json::array();
      for (uint32_t i = 0; i < info->num_params; ++i) {
        const StereobenchParamSpec& p = info->params[i];
        Json param;
        param["name"] = p.name;
        param["type"] = ParamTypeName(p.type);
        if (p.type == SB_PARAM_BOOL) {
          param["default"] = p.default_number != 0;
        } else if (p.type == SB_PARAM_INT || p.type == SB_PARAM_DOUBLE) {
          param["default"] = NumberOrNull(p.default_number);
          param["min"] = NumberOrNull(p.min_value);
          param["max"] = NumberOrNull(p.max_value);
        } else {
          param["default"] = p.default_text ? p.default_text : "";
        }
        if (p.type == SB_PARAM_ENUM) param["choices"] = SplitChoices(p.choices);
        param["unit"] = p.unit ? p.unit : "";
        param["doc"] = p.doc ? p.doc : "";
        parameters.push_back(std::move(param));
      }
      Json plugin;
      plugin["kind"] = KindName(kind);
      plugin["name"] = info->name;
      plugin["version"] = info->version;
      plugin["description"] = info->description;
      plugin["path"] = registry.Library(kind, info->name)->path();
      plugin["flags"] = info->flags;
      plugin["needs"] = NeedsText(info->flags);
      plugin["parameters"] = std::move(parameters);
      plugins.push_back(std::move(plugin));
    }
  }
  Json out;
  out["plugins"] = std::move(plugins);
  out["refused"] = registry.refusals();
  out["search_path"] = registry.searched_dirs();
  // Text that is not UTF-8 (a plugin's description, a path) is replaced, not a thrown error.
  std::printf("%s\n", out.dump(2, ' ', false, Json::error_handler_t::replace).c_str());
}

}  // namespace

int CmdPlugins(const Args& args) {
  bool json = false;
  std::vector<std::string> extra_dirs;
  CommandLine cli("stereobench plugins",
                  "usage: stereobench plugins [--json] [--plugin-path DIR]...\n"
                  "  lists the plugins found, by kind, with their parameters (type, default,\n"
                  "  range, unit), and the files that were refused and why\n"
                  "  --json             the same as JSON\n"
                  "  --plugin-path DIR  also search DIR (first; may be repeated)\n");
  cli.Flag("--json", &json);
  cli.Repeated("--plugin-path", &extra_dirs);
  if (const int rc = cli.Parse(args); rc >= 0) return rc;
  PluginRegistry registry;
  registry.Scan(PluginRegistry::DefaultSearchPath(extra_dirs));
  if (json) {
    PrintJson(registry);
  } else {
    PrintText(registry);
  }
  return 0;
}

}  // namespace stereobench
