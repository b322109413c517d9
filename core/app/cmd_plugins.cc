// `stereobench plugins [--json] [--plugin-path DIR]...`: the installed plugins by kind with their
// parameters, and the files that were refused.
#include "commands.h"
#include "stereobench/host/loader.h"
#include "stereobench/params.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace stereobench {
namespace {

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

std::string JsonNumberOrNull(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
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
  std::string out = "{\n  \"plugins\": [";
  bool first_plugin = true;
  for (uint32_t kind = SB_KIND_SOURCE; kind <= SB_KIND_FUSION; ++kind) {
    for (const StereobenchPluginInfo* info : registry.OfKind(kind)) {
      out += first_plugin ? "\n" : ",\n";
      first_plugin = false;
      out += "    {\"kind\": " + JsonString(KindName(kind)) +
             ", \"name\": " + JsonString(info->name) +
             ", \"version\": " + JsonString(info->version) +
             ", \"description\": " + JsonString(info->description) +
             ", \"path\": " + JsonString(registry.Library(kind, info->name)->path()) +
             ", \"flags\": " + std::to_string(info->flags) + ", \"needs\": [";
      bool first_need = true;
      for (const std::string& n : NeedsText(info->flags)) {
        out += (first_need ? "" : ", ") + JsonString(n);
        first_need = false;
      }
      out += "], \"parameters\": [";
      for (uint32_t i = 0; i < info->num_params; ++i) {
        const StereobenchParamSpec& p = info->params[i];
        out += i ? ", " : "";
        out += "{\"name\": " + JsonString(p.name) +
               ", \"type\": " + JsonString(ParamTypeName(p.type)) + ", \"default\": ";
        if (p.type == SB_PARAM_BOOL) {
          out += p.default_number != 0 ? "true" : "false";
        } else if (p.type == SB_PARAM_INT || p.type == SB_PARAM_DOUBLE) {
          out += JsonNumberOrNull(p.default_number) +
                 ", \"min\": " + JsonNumberOrNull(p.min_value) +
                 ", \"max\": " + JsonNumberOrNull(p.max_value);
        } else {
          out += JsonString(p.default_text ? p.default_text : "");
        }
        if (p.type == SB_PARAM_ENUM) {
          out += ", \"choices\": [";
          const auto choices = SplitChoices(p.choices);
          for (size_t c = 0; c < choices.size(); ++c)
            out += (c ? ", " : "") + JsonString(choices[c]);
          out += "]";
        }
        out += ", \"unit\": " + JsonString(p.unit ? p.unit : "") +
               ", \"doc\": " + JsonString(p.doc ? p.doc : "") + "}";
      }
      out += "]}";
    }
  }
  out += "\n  ],\n  \"refused\": [";
  for (size_t i = 0; i < registry.refusals().size(); ++i) {
    out += (i ? ", " : "") + JsonString(registry.refusals()[i]);
  }
  out += "],\n  \"search_path\": [";
  for (size_t i = 0; i < registry.searched_dirs().size(); ++i) {
    out += (i ? ", " : "") + JsonString(registry.searched_dirs()[i]);
  }
  out += "]\n}\n";
  std::fputs(out.c_str(), stdout);
}

}  // namespace

int CmdPlugins(const Args& args) {
  bool json = false;
  std::vector<std::string> extra_dirs;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--json") {
      json = true;
    } else if (args[i] == "--plugin-path" && i + 1 < args.size()) {
      extra_dirs.push_back(args[++i]);
    } else {
      std::fprintf(stderr, "usage: stereobench plugins [--json] [--plugin-path DIR]...\n");
      return 2;
    }
  }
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
