#include "stereobench/host/pipeline_config.h"

#include "stereobench/host/atomic_file.h"
#include "stereobench/host/loader.h"
#include "yaml_diagnostics.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdlib>
#include <map>
#include <sstream>

namespace stereobench {

std::string ConfigDiagnostic::ToString() const {
  std::string out =
      where.file + ":" + std::to_string(where.line) + ":" + std::to_string(where.column) + ": ";
  if (!key.empty()) out += key + ": ";
  return out + message;
}

namespace {

std::string JoinDiagnostics(const std::vector<ConfigDiagnostic>& diagnostics) {
  std::string out;
  for (const ConfigDiagnostic& d : diagnostics) out += (out.empty() ? "" : "\n") + d.ToString();
  return out;
}

}  // namespace

ConfigError::ConfigError(std::vector<ConfigDiagnostic> diagnostics)
    : Error(ErrorCode::kConfig, JoinDiagnostics(diagnostics)),
      diagnostics_(std::move(diagnostics)) {}

std::string FormatParamValueExact(const ParamValue& value) {
  const double* d = std::get_if<double>(&value);
  if (d == nullptr) return FormatParamValue(value);
  // Shortest text that parses back to the same double; ".0" keeps it a float for YAML readers.
  std::array<char, 64> buf;
  const std::to_chars_result r = std::to_chars(buf.data(), buf.data() + buf.size(), *d);
  std::string text(buf.data(), r.ptr);
  if (text.find_first_not_of("-0123456789") == std::string::npos) text += ".0";
  return text;
}

namespace {

// Counts the documents of a YAML text, up to `limit`, and the mark of the second one. Not
// YAML::LoadAll: in yaml-cpp 0.7 it never returns on a stray ',' at the start of a document
// (each parse yields one more empty document) and eats all memory.
class DocumentCounter : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++count_ == 2) second_ = mark;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}

  size_t count() const { return count_; }
  const YAML::Mark& second() const { return second_; }

 private:
  size_t count_ = 0;
  YAML::Mark second_ = YAML::Mark::null_mark();
};

// Throws YAML::Exception like YAML::Load.
size_t CountDocuments(const std::string& text, size_t limit, YAML::Mark* second) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentCounter counter;
  while (counter.count() < limit && parser.HandleNextDocument(counter)) {
  }
  *second = counter.second();
  return counter.count();
}

size_t EditDistance(const std::string& a, const std::string& b) {
  // Optimal string alignment: a swapped pair of letters ("fusoin") counts as one edit. Three rows
  // of the table (the swap looks two rows back), not the whole table.
  std::vector<size_t> before(b.size() + 1), previous(b.size() + 1), row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) previous[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      row[j] = std::min({previous[j] + 1, row[j - 1] + 1, previous[j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        row[j] = std::min(row[j], before[j - 2] + 1);
      }
    }
    std::swap(before, previous);
    std::swap(previous, row);
  }
  return previous[b.size()];
}

}  // namespace

std::string ClosestName(const std::string& name, const std::vector<std::string>& candidates) {
  // A long name is no typo of a short one, and its edit distance would cost its length times
  // each candidate's: no hint.
  if (name.size() > internal::kMaxSuggestedNameBytes) return "";
  std::string best;
  size_t best_distance = std::max<size_t>(1, name.size() / 3) + 1;
  for (const std::string& c : candidates) {
    if (c.size() > internal::kMaxSuggestedNameBytes) continue;
    // The distance is at least the difference in length.
    const size_t length_gap =
        c.size() > name.size() ? c.size() - name.size() : name.size() - c.size();
    if (length_gap >= best_distance) continue;
    const size_t distance = EditDistance(name, c);
    if (distance < best_distance) {
      best = c;
      best_distance = distance;
    }
  }
  return best;
}

namespace {

using internal::DidYouMean;
using internal::Found;
using internal::Join;
using internal::Shown;
using Diagnostics = std::vector<ConfigDiagnostic>;

// The largest pipeline text parsed (4 MiB).
constexpr size_t kMaxPipelineBytes = size_t{4} << 20;

constexpr std::array<const char*, 7> kTopLevelKeys = {
    "name", "description", "detector", "stereo", "tracker", "estimator", "fusion"};

// A stage as parsed; `info` is null when its plugin could not be resolved.
struct ParsedStage {
  StageConfig config;
  const StereobenchPluginInfo* info = nullptr;
  YAML::Mark mark;  // of the plugin name, where plugin-level requirement errors point
  std::string key;  // "stereo[1]"
};

class PipelineParser : public internal::YamlDiagnosticParser {
 public:
  PipelineParser(std::string file, const PluginCatalog& catalog)
      : YamlDiagnosticParser(std::move(file)), catalog_(catalog) {}

  PipelineConfig Parse(const std::string& text);

 private:
  std::optional<std::string> ParseString(const YAML::Node& key, const YAML::Node& value,
                                         const std::string& dotted);
  ParsedStage ParseStage(const YAML::Node& key, const YAML::Node& value, uint32_t kind,
                         const std::string& dotted);
  const StereobenchPluginInfo* ResolvePlugin(const YAML::Node& name_node, uint32_t kind,
                                             const std::string& dotted);
  void CheckRequirements(const std::map<std::string, YAML::Node>& stage_keys,
                         const std::optional<ParsedStage>& detector,
                         const std::vector<ParsedStage>& stereo,
                         const std::optional<ParsedStage>& tracker,
                         const std::optional<ParsedStage>& estimator);

  const PluginCatalog& catalog_;
};

std::optional<std::string> PipelineParser::ParseString(const YAML::Node& key,
                                                       const YAML::Node& value,
                                                       const std::string& dotted) {
  if (!value.IsScalar()) {
    Report(ValueMark(key, value), dotted, "expected a string, got " + Found(value));
    return std::nullopt;
  }
  return value.Scalar();
}

const StereobenchPluginInfo* PipelineParser::ResolvePlugin(const YAML::Node& name_node,
                                                           uint32_t kind,
                                                           const std::string& dotted) {
  const std::string kind_name = KindName(kind);
  if (!name_node.IsScalar() || name_node.Scalar().empty()) {
    Report(name_node.Mark(), dotted,
           "expected the name of a " + kind_name +
               " plugin (installed: " + ListNames(catalog_, kind) + "), got " + Found(name_node));
    return nullptr;
  }
  const std::string& name = name_node.Scalar();
  if (const std::string too_long = internal::TooLongName(name); !too_long.empty()) {
    Report(name_node.Mark(), dotted,
           "expected the name of a " + kind_name +
               " plugin (installed: " + ListNames(catalog_, kind) + "), got " + too_long);
    return nullptr;
  }
  if (const StereobenchPluginInfo* info = catalog_.Find(kind, name)) return info;
  for (uint32_t other = SB_KIND_SOURCE; other <= SB_KIND_FUSION; ++other) {
    if (other != kind && catalog_.Find(other, name) != nullptr) {
      Report(name_node.Mark(), dotted,
             name + " is a " + KindName(other) + " plugin, not a " + kind_name + " (installed " +
                 kind_name + " plugins: " + ListNames(catalog_, kind) + ")");
      return nullptr;
    }
  }
  std::vector<std::string> names;
  for (const StereobenchPluginInfo* info : catalog_.OfKind(kind)) names.push_back(info->name);
  Report(name_node.Mark(), dotted,
         "unknown " + kind_name + " plugin '" + name +
             "'; installed: " + ListNames(catalog_, kind) + DidYouMean(name, names));
  return nullptr;
}

ParsedStage PipelineParser::ParseStage(const YAML::Node& key, const YAML::Node& value,
                                       uint32_t kind, const std::string& dotted) {
  ParsedStage stage;
  stage.key = dotted;
  stage.config.where = Position(ValueMark(key, value));
  // `detector: orb` is short for `detector: {plugin: orb}` (DESIGN.md's `stereo: [a, b]`).
  if (value.IsScalar()) {
    stage.mark = value.Mark();
    stage.info = ResolvePlugin(value, kind, dotted);
    if (stage.info != nullptr) {
      stage.config.plugin = stage.info->name;
      stage.config.params = PluginRegistry::WithDefaults(*stage.info, ParamValues{});
    }
    return stage;
  }
  if (!value.IsMap()) {
    Report(ValueMark(key, value), dotted,
           "expected a mapping with 'plugin' and its parameters, got " + Found(value));
    return stage;
  }
  const auto entries = Entries(value, dotted);
  const auto plugin_entry = std::find_if(
      entries.begin(), entries.end(), [](const auto& e) { return e.first.Scalar() == "plugin"; });
  if (plugin_entry == entries.end()) {
    Report(value.Mark(), dotted,
           "missing key 'plugin': expected the name of a " + std::string(KindName(kind)) +
               " plugin (installed: " + ListNames(catalog_, kind) + ")");
    return stage;
  }
  stage.mark = ValueMark(plugin_entry->first, plugin_entry->second);
  stage.info = ResolvePlugin(plugin_entry->second, kind, dotted + ".plugin");
  // Without the plugin its parameters cannot be checked; the plugin error says enough.
  if (stage.info == nullptr) return stage;
  const StereobenchPluginInfo& info = *stage.info;
  std::vector<std::string> declared;
  for (uint32_t i = 0; i < info.num_params; ++i) declared.push_back(info.params[i].name);

  ParamValues given;
  std::map<std::string, YAML::Mark> given_marks;
  for (const auto& [param_key, param_value] : entries) {
    const std::string& name = param_key.Scalar();
    if (name == "plugin") continue;
    const std::string param_dotted = dotted + "." + Shown(name);
    const auto it = std::find(declared.begin(), declared.end(), name);
    if (it == declared.end()) {
      const std::string too_long = internal::TooLongName(name);
      const std::string hint = DidYouMean(name, declared);
      Report(param_key.Mark(), param_dotted,
             (too_long.empty() ? std::string("unknown parameter")
                               : "expected a parameter, got " + too_long) +
                 " of " + std::string(KindName(kind)) + " plugin '" + info.name + "'" +
                 (!hint.empty()      ? hint
                  : declared.empty() ? " (it has no parameters)"
                                     : " (parameters: " + Join(declared) + ")"));
      continue;
    }
    const StereobenchParamSpec& spec = info.params[it - declared.begin()];
    ParamValue parsed;
    std::string expected = DescribeExpected(spec);
    if (!param_value.IsScalar() ||
        !ParseParamValue(spec, param_value.Scalar(), &parsed, &expected)) {
      Report(ValueMark(param_key, param_value), param_dotted,
             "expected " + expected + ", got " + Found(param_value));
      continue;
    }
    given.Set(name, std::move(parsed));
    given_marks[name] = ValueMark(param_key, param_value);
  }
  stage.config.plugin = info.name;
  stage.config.params = PluginRegistry::WithDefaults(info, given);
  // The plugin's own checks (what its constructor would refuse), at the parameter's value.
  for (const ParamProblem& p : ValidateParams(info, stage.config.params)) {
    const auto mark = given_marks.find(p.param);
    Report(mark != given_marks.end() ? mark->second : stage.mark,
           p.param.empty() ? dotted : dotted + "." + p.param, p.message);
  }
  return stage;
}

void PipelineParser::CheckRequirements(const std::map<std::string, YAML::Node>& stage_keys,
                                       const std::optional<ParsedStage>& detector,
                                       const std::vector<ParsedStage>& stereo,
                                       const std::optional<ParsedStage>& tracker,
                                       const std::optional<ParsedStage>& estimator) {
  const auto present = [&](const char* k) { return stage_keys.count(k) != 0; };
  const auto needs = [&](const char* stage, const char* required, const std::string& why) {
    if (present(stage) && !present(required)) {
      Report(stage_keys.at(stage).Mark(), stage,
             std::string(stage[0] == 'e' ? "an " : "a ") + stage + " stage needs a " + required +
                 " stage (" + why + "): add '" + required + ": {plugin: ...}' (installed: " +
                 ListNames(catalog_, KindFromName(required)) + ")");
    }
  };
  needs("stereo", "detector", "it matches the detector's features");
  needs("tracker", "detector", "it tracks the detector's features");
  needs("estimator", "detector", "it estimates motion from features");
  needs("estimator", "stereo", "it needs the 3D points of stereo matches");

  // Flags are checked only where both plugins resolved; otherwise an error is already reported.
  std::vector<const ParsedStage*> consumers;
  for (const ParsedStage& s : stereo) consumers.push_back(&s);
  if (tracker) consumers.push_back(&*tracker);
  if (detector && detector->info != nullptr) {
    for (const ParsedStage* s : consumers) {
      if (s->info != nullptr && (s->info->flags & SB_FLAG_NEEDS_DESCRIPTORS) &&
          !(detector->info->flags & SB_FLAG_PROVIDES_DESCRIPTORS)) {
        std::vector<std::string> providers;
        for (const StereobenchPluginInfo* d : catalog_.OfKind(SB_KIND_DETECTOR)) {
          if (d->flags & SB_FLAG_PROVIDES_DESCRIPTORS) providers.push_back(d->name);
        }
        Report(s->mark, s->key,
               std::string(s->info->name) + " needs descriptors, but detector '" +
                   detector->info->name +
                   "' provides none; expected a detector with descriptors (" +
                   (providers.empty() ? "none installed" : Join(providers)) + ")");
      }
    }
  }
  if (estimator && estimator->info != nullptr && (estimator->info->flags & SB_FLAG_NEEDS_TRACKS) &&
      !present("tracker")) {
    Report(estimator->mark, estimator->key,
           std::string(estimator->info->name) +
               " needs frame-to-frame tracks: add a tracker stage (installed: " +
               ListNames(catalog_, SB_KIND_TRACKER) + ")");
  }
}

PipelineConfig PipelineParser::Parse(const std::string& text) {
  // A pipeline is a few kilobytes; parsing tens of megabytes takes yaml-cpp seconds per pass.
  if (text.size() > kMaxPipelineBytes) {
    Report(YAML::Mark::null_mark(), "",
           "a file of " + std::to_string(text.size()) + " bytes, larger than " +
               std::to_string(kMaxPipelineBytes) + ": expected a pipeline (a few kilobytes)");
    throw ConfigError(std::move(diagnostics_));
  }
  YAML::Node root;
  size_t documents = 0;
  YAML::Mark second_document = YAML::Mark::null_mark();
  try {
    documents = CountDocuments(text, 2, &second_document);
    if (documents > 0) root = YAML::Load(text);  // the first document
  } catch (const YAML::Exception& e) {
    Report(e.mark, "", "malformed YAML: " + e.msg);
    throw ConfigError(std::move(diagnostics_));
  }
  if (documents == 0 || root.IsNull()) {
    Report(YAML::Mark::null_mark(), "",
           "empty pipeline: expected a mapping with at least 'name' and 'fusion'");
    throw ConfigError(std::move(diagnostics_));
  }
  if (!root.IsMap()) {
    Report(root.Mark(), "",
           "expected a mapping of pipeline keys (" +
               Join(std::vector<std::string>(kTopLevelKeys.begin(), kTopLevelKeys.end())) +
               "), got " + Found(root));
    throw ConfigError(std::move(diagnostics_));
  }
  if (documents > 1) {
    Report(second_document, "", "expected one YAML document, got more");
  }

  PipelineConfig pipeline;
  pipeline.file = file_;
  std::optional<ParsedStage> detector, tracker, estimator, fusion;
  std::vector<ParsedStage> stereo;
  std::map<std::string, YAML::Node> stage_keys;  // stages given, by key, for requirements
  bool has_name = false;
  for (const auto& [key, value] : Entries(root, "")) {
    const std::string& k = key.Scalar();
    if (k == "name" || k == "description") {
      const std::string s = ParseString(key, value, k).value_or("");
      if (k == "description") {
        pipeline.description = s;
        continue;
      }
      has_name = true;
      if (s.empty() && value.IsScalar()) {
        Report(ValueMark(key, value), k, "expected a non-empty string, got " + Found(value));
      } else if (const std::string too_long = internal::TooLongName(s); !too_long.empty()) {
        Report(ValueMark(key, value), k, "expected the pipeline's name, got " + too_long);
      }
      pipeline.name = s;
      continue;
    }
    const uint32_t kind = KindFromName(k);
    if (kind == 0 || kind == SB_KIND_SOURCE) {
      const std::vector<std::string> known(kTopLevelKeys.begin(), kTopLevelKeys.end());
      const std::string hint = DidYouMean(k, known);
      const std::string too_long = internal::TooLongName(k);
      Report(key.Mark(), Shown(k),
             (too_long.empty() ? "unknown key" : "expected a key, got " + too_long) +
                 (hint.empty() ? " (expected one of " + Join(known) + ")" : hint));
      continue;
    }
    stage_keys.emplace(k, key);
    if (kind == SB_KIND_STEREO && value.IsSequence()) {
      if (value.size() == 0) {
        Report(value.Mark(), k,
               "expected a stereo stage or a non-empty list of them, got an empty sequence");
      }
      for (size_t i = 0; i < value.size(); ++i) {
        stereo.push_back(ParseStage(key, value[i], kind, k + "[" + std::to_string(i) + "]"));
      }
      continue;
    }
    ParsedStage stage = ParseStage(key, value, kind, k);
    switch (kind) {
      case SB_KIND_DETECTOR:
        detector = std::move(stage);
        break;
      case SB_KIND_STEREO:
        stereo.push_back(std::move(stage));
        break;
      case SB_KIND_TRACKER:
        tracker = std::move(stage);
        break;
      case SB_KIND_ESTIMATOR:
        estimator = std::move(stage);
        break;
      default:
        fusion = std::move(stage);
    }
  }
  if (!has_name) {
    Report(root.Mark(), "name", "missing required key: expected the pipeline's name (a string)");
  }
  if (stage_keys.count("fusion") == 0) {
    Report(root.Mark(), "fusion",
           "missing required stage: expected a fusion plugin (installed: " +
               ListNames(catalog_, SB_KIND_FUSION) + ")");
  }
  CheckRequirements(stage_keys, detector, stereo, tracker, estimator);

  if (!diagnostics_.empty()) {
    std::stable_sort(diagnostics_.begin(), diagnostics_.end(),
                     [](const ConfigDiagnostic& a, const ConfigDiagnostic& b) {
                       return std::make_pair(a.where.line, a.where.column) <
                              std::make_pair(b.where.line, b.where.column);
                     });
    throw ConfigError(std::move(diagnostics_));
  }
  if (detector) pipeline.detector = std::move(detector->config);
  for (ParsedStage& s : stereo) pipeline.stereo.push_back(std::move(s.config));
  if (tracker) pipeline.tracker = std::move(tracker->config);
  if (estimator) pipeline.estimator = std::move(estimator->config);
  pipeline.fusion = std::move(fusion->config);
  return pipeline;
}

void EmitStage(YAML::Emitter& out, const StageConfig& stage) {
  out << YAML::BeginMap << YAML::Key << "plugin" << YAML::Value << stage.plugin;
  for (const auto& [name, value] : stage.params.values()) {
    out << YAML::Key << name << YAML::Value;
    // Strings are quoted so that "1" or "yes" stay strings for other YAML readers.
    if (std::holds_alternative<std::string>(value)) out << YAML::DoubleQuoted;
    out << FormatParamValueExact(value);
  }
  out << YAML::EndMap;
}

}  // namespace

PipelineConfig ParsePipeline(const std::string& text, const std::string& file,
                             const PluginCatalog& catalog) {
  return PipelineParser(file, catalog).Parse(text);
}

PipelineConfig LoadPipeline(const std::string& path, const PluginCatalog& catalog) {
  std::string text;
  try {
    text = ReadFileOrThrow(path);
  } catch (const Error& e) {
    throw Error(ErrorCode::kConfig, std::string(e.what()) + " (pipeline file)");
  }
  return ParsePipeline(text, path, catalog);
}

std::string PipelineToYaml(const PipelineConfig& pipeline) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << pipeline.name;
  if (!pipeline.description.empty()) {
    out << YAML::Key << "description" << YAML::Value << pipeline.description;
  }
  if (pipeline.detector) {
    out << YAML::Key << "detector" << YAML::Value;
    EmitStage(out, *pipeline.detector);
  }
  if (!pipeline.stereo.empty()) {
    out << YAML::Key << "stereo" << YAML::Value << YAML::BeginSeq;
    for (const StageConfig& s : pipeline.stereo) EmitStage(out, s);
    out << YAML::EndSeq;
  }
  for (const auto& [key, stage] : {std::make_pair("tracker", &pipeline.tracker),
                                   std::make_pair("estimator", &pipeline.estimator)}) {
    if (!*stage) continue;
    out << YAML::Key << key << YAML::Value;
    EmitStage(out, **stage);
  }
  out << YAML::Key << "fusion" << YAML::Value;
  EmitStage(out, pipeline.fusion);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace stereobench
