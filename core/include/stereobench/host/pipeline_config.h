// Pipeline YAML files: one variant = one plugin per stage (a list for the stereo stage).
//
//   name: kim-proposed
//   description: ...            # optional
//   detector:  { plugin: orb, n_features: 1500 }
//   stereo:                     # one plugin, or a list: each works on what the earlier left
//     - { plugin: row_descriptor, max_row_diff_px: 1.0 }   # unmatched
//     - { plugin: block_matching, window_px: 11 }
//   tracker:   { plugin: descriptor }
//   estimator: { plugin: icp_map }
//   fusion:    { plugin: ekf }
//
// Every error names file:line:column (1-based) and the dotted key, says what was expected and
// what was found; all errors of a file are collected before LoadPipeline throws.
#ifndef STEREOBENCH_HOST_PIPELINE_CONFIG_H_
#define STEREOBENCH_HOST_PIPELINE_CONFIG_H_

#include "stereobench/error.h"
#include "stereobench/host/catalog.h"
#include "stereobench/params.h"

#include <optional>
#include <string>
#include <vector>

namespace stereobench {

struct SourcePosition {
  std::string file;
  int line = 0;    // 1-based
  int column = 0;  // 1-based
};

struct ConfigDiagnostic {
  SourcePosition where;
  std::string key;      // dotted key: "stereo[1].window_px", "tracker"; empty for the document
  std::string message;  // "expected an integer in [1, 100], got -3"

  // "file:line:column: key: message"
  std::string ToString() const;
};

// Thrown with every diagnostic of a file; what() is all of them, one per line. Exit code 2.
class ConfigError : public Error {
 public:
  explicit ConfigError(std::vector<ConfigDiagnostic> diagnostics);
  const std::vector<ConfigDiagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<ConfigDiagnostic> diagnostics_;
};

struct StageConfig {
  std::string plugin;
  ParamValues params;  // every declared parameter: defaults filled in, YAML values validated
  SourcePosition where;
};

struct PipelineConfig {
  std::string file;
  std::string name;
  std::string description;
  std::optional<StageConfig> detector;
  std::vector<StageConfig> stereo;  // empty when the pipeline has no stereo stage
  std::optional<StageConfig> tracker;
  std::optional<StageConfig> estimator;
  StageConfig fusion;  // required
};

// Parses and validates `path` against the plugins in `catalog`. Rules:
// - top-level keys: name (string, required), description (string), detector, stereo, tracker,
//   estimator, fusion; anything else is an unknown key;
// - a stage is a mapping with `plugin` (string) and that plugin's declared parameters, or just
//   the plugin's name (`tracker: lk_pyramid`, all parameters at their defaults); `stereo` may
//   also be a non-empty sequence of such stages;
// - fusion is required; stereo, tracker and estimator need a detector; an estimator needs a
//   stereo stage; flags: SB_FLAG_NEEDS_DESCRIPTORS needs a detector with
//   SB_FLAG_PROVIDES_DESCRIPTORS, SB_FLAG_NEEDS_TRACKS needs a tracker;
// - a plugin installed under another kind than its stage is reported as such;
// - an unknown plugin lists the installed plugins of that kind.
// Throws ConfigError with every diagnostic found, or Error(kConfig) when the file cannot be read.
PipelineConfig LoadPipeline(const std::string& path, const PluginCatalog& catalog);

// The same from text (`file` is used in messages only).
PipelineConfig ParsePipeline(const std::string& text, const std::string& file,
                             const PluginCatalog& catalog);

// The resolved pipeline (every effective parameter) as YAML text, for manifests.
std::string PipelineToYaml(const PipelineConfig& pipeline);

// Text of a parameter value that parses back to the same value: like FormatParamValue, but
// doubles are written in their shortest exact form ("0.1", "1e-09", "2.0").
std::string FormatParamValueExact(const ParamValue& value);

// The candidate closest to `name` by edit distance (a swap of two letters counts as one edit),
// or "" when none is within a third of the name's length: for "did you mean 'x'?" hints.
std::string ClosestName(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_PIPELINE_CONFIG_H_
