#include "stereobench/host/dataset_spec.h"

#include "stereobench/error.h"
#include "stereobench/host/fault_injection.h"
#include "stereobench/host/loader.h"
#include "stereobench/host/pipeline_config.h"
#include "yaml_diagnostics.h"

#include <algorithm>
#include <filesystem>
#include <vector>

namespace stereobench {
namespace {

using internal::Join;

std::string OrClosest(const std::string& name, const std::vector<std::string>& candidates) {
  const std::string closest = ClosestName(name, candidates);
  return closest.empty() ? "" : "; did you mean '" + closest + "'?";
}

std::vector<std::string> Split(const std::string& text, char separator) {
  std::vector<std::string> items;
  size_t begin = 0;
  for (size_t end; (end = text.find(separator, begin)) != std::string::npos; begin = end + 1) {
    items.push_back(text.substr(begin, end - begin));
  }
  items.push_back(text.substr(begin));
  return items;
}

}  // namespace

using internal::Shown;

DatasetSpec ParseDatasetSpec(const std::string& text, const PluginCatalog& catalog) {
  const std::string where = "dataset '" + Shown(text) + "'";
  DatasetSpec spec;
  spec.text = text;
  // The file system stops a path at a NUL byte: "/\0x" would open "/" as a native folder. The
  // message shows it as \0, as what() is cut at the first NUL.
  if (text.find('\0') != std::string::npos) {
    std::string shown;
    for (char c : text) shown += c == '\0' ? std::string("\\0") : std::string(1, c);
    throw Error(ErrorCode::kConfig, "dataset '" + Shown(shown) + "': contains a NUL byte");
  }

  // NAME ends at the first ':' (or at '?' for a spec with no location: `synthetic?seed=2`).
  const size_t name_end = text.find_first_of(":?");
  const std::string name = text.substr(0, name_end);
  const bool names_source = catalog.Find(SB_KIND_SOURCE, name) != nullptr;
  std::string query;
  std::error_code ec;
  if (!names_source && std::filesystem::is_directory(text, ec)) {
    spec.source_plugin = "native";
    spec.location = text;
  } else if (name_end == std::string::npos && !names_source) {
    throw Error(ErrorCode::kConfig,
                where +
                    ": expected an existing directory or NAME:LOCATION[?key=value&...] with "
                    "NAME a source plugin (installed: " +
                    ListNames(catalog, SB_KIND_SOURCE) + ")");
  } else {
    spec.source_plugin = name;
    const size_t query_start = text.find('?', name_end);
    if (name_end != std::string::npos && text[name_end] == ':') {
      const size_t location_end = query_start == std::string::npos ? text.size() : query_start;
      spec.location = text.substr(name_end + 1, location_end - name_end - 1);
    }
    if (query_start != std::string::npos) query = text.substr(query_start + 1);
  }

  const StereobenchPluginInfo* info = catalog.Find(SB_KIND_SOURCE, spec.source_plugin);
  std::vector<std::string> names;
  for (const StereobenchPluginInfo* s : catalog.OfKind(SB_KIND_SOURCE)) names.push_back(s->name);
  if (const std::string too_long = internal::TooLongName(spec.source_plugin); !too_long.empty()) {
    throw Error(ErrorCode::kConfig, where + ": expected the name of a source plugin (installed: " +
                                        ListNames(catalog, SB_KIND_SOURCE) + "), got " + too_long);
  }
  if (info == nullptr) {
    throw Error(ErrorCode::kConfig, where + ": unknown source plugin '" + spec.source_plugin +
                                        "'; installed: " + ListNames(catalog, SB_KIND_SOURCE) +
                                        OrClosest(spec.source_plugin, names));
  }

  // Every problem of the query is collected, then reported at once.
  std::vector<std::string> declared;
  for (uint32_t i = 0; i < info->num_params; ++i) declared.push_back(info->params[i].name);
  std::vector<std::string> problems;
  for (const std::string& item : query.empty() ? std::vector<std::string>() : Split(query, '&')) {
    if (item.empty()) continue;  // "a=1&&b=2", a trailing '&'
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      problems.push_back("query item '" + Shown(item) + "': expected key=value");
      continue;
    }
    const std::string key = item.substr(0, eq);
    const std::string value = item.substr(eq + 1);
    const std::string shown_key = Shown(key);
    const std::string shown_value = Shown(value);
    if (const std::string too_long = internal::TooLongName(key); !too_long.empty()) {
      problems.push_back(shown_key + ": expected a parameter, got " + too_long);
      continue;
    }
    if (key.rfind("fault.", 0) == 0) {
      // Host-level fault injection, applied to any source.
      const std::string fault = key.substr(6);
      const std::vector<StereobenchParamSpec>& specs = FaultParamSpecs();
      std::vector<std::string> fault_names;
      const StereobenchParamSpec* fault_spec = nullptr;
      for (const StereobenchParamSpec& f : specs) {
        fault_names.push_back(f.name);
        if (fault == f.name) fault_spec = &f;
      }
      ParamValue parsed;
      std::string expected;
      if (fault_spec == nullptr) {
        problems.push_back(key + ": unknown fault (faults: " + Join(fault_names) + ")" +
                           OrClosest(fault, fault_names));
      } else if (spec.faults.Has(fault_spec->name)) {
        problems.push_back(key + ": given twice");
      } else if (!ParseParamValue(*fault_spec, value, &parsed, &expected)) {
        problems.push_back(key + ": expected " + expected + ", got '" + shown_value + "'");
      } else {
        spec.faults.Set(fault, std::move(parsed));
      }
      continue;
    }
    const auto it = std::find(declared.begin(), declared.end(), key);
    if (it == declared.end()) {
      std::string hint = OrClosest(key, declared);
      if (hint.empty()) {
        hint =
            declared.empty() ? " (it has no parameters)" : " (parameters: " + Join(declared) + ")";
      }
      problems.push_back(key + ": unknown parameter of source plugin '" + info->name + "'" + hint);
      continue;
    }
    if (spec.params.Has(key)) {
      problems.push_back(key + ": given twice");
      continue;
    }
    ParamValue parsed;
    std::string expected;
    if (!ParseParamValue(info->params[it - declared.begin()], value, &parsed, &expected)) {
      problems.push_back(key + ": expected " + expected + ", got '" + shown_value + "'");
      continue;
    }
    spec.params.Set(key, std::move(parsed));
  }
  if (!problems.empty()) {
    std::string message = where + ":";
    for (const std::string& p : problems) message += (problems.size() > 1 ? "\n  " : " ") + p;
    throw Error(ErrorCode::kConfig, message);
  }
  return spec;
}

std::string CanonicalDatasetSpec(const DatasetSpec& spec) {
  std::string out = spec.source_plugin + ":" + spec.location;
  char separator = '?';
  for (const auto& [key, value] : spec.params.values()) {  // std::map: sorted by key
    out += separator + key + "=" + FormatParamValueExact(value);
    separator = '&';
  }
  for (const auto& [key, value] : spec.faults.values()) {
    out += std::string(1, separator) + "fault." + key + "=" + FormatParamValueExact(value);
    separator = '&';
  }
  return out;
}

}  // namespace stereobench
