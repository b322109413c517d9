// Internal to the core library: what the pipeline and experiment parsers share to report YAML
// problems as `file:line:column: key: message`.
#ifndef STEREOBENCH_CORE_SRC_YAML_DIAGNOSTICS_H_
#define STEREOBENCH_CORE_SRC_YAML_DIAGNOSTICS_H_

#include "stereobench/host/pipeline_config.h"
#include "strings.h"

#include <yaml-cpp/yaml.h>

#include <string>
#include <utility>
#include <vector>

namespace stereobench {
namespace internal {

// "; did you mean 'x'?" when a candidate is near `name`, else "".
std::string DidYouMean(const std::string& name, const std::vector<std::string>& candidates);
// What a node is, for "got ...": numbers bare (as in "got -3"), other text quoted (Shown).
std::string Found(const YAML::Node& node);

// The longest name a pipeline, experiment or dataset spec may give (a plugin, a key): longer ones
// are refused as such, without looking for a near match or echoing them.
constexpr size_t kMaxNameBytes = 256;
// Names longer than this get no "did you mean" hint (its edit distance is quadratic).
constexpr size_t kMaxSuggestedNameBytes = 64;
// Text echoed in a message: `text` itself up to `max_bytes`, else its first bytes (cut at a
// UTF-8 character boundary) followed by "... (N bytes)".
std::string Shown(const std::string& text, size_t max_bytes = 200);
// `text` with every byte that does not start a well-formed UTF-8 sequence (a stray continuation,
// a cut or overlong sequence, a surrogate, a code point above U+10FFFF) replaced by U+FFFD: what
// strict YAML readers accept (the manifest's free text).
std::string ValidUtf8(const std::string& text);
// "a name of N bytes, longer than 256" when `name` is longer than kMaxNameBytes, "a name that is
// not valid UTF-8 text" when it is not, else "".
std::string TooLongName(const std::string& name);

// Collects diagnostics with 1-based positions in one file.
class YamlDiagnosticParser {
 public:
  virtual ~YamlDiagnosticParser() = default;

 protected:
  explicit YamlDiagnosticParser(std::string file) : file_(std::move(file)) {}

  SourcePosition Position(const YAML::Mark& mark) const;
  virtual void Report(const YAML::Mark& mark, std::string key, std::string message);
  // A null value (`key:` with nothing after it) is marked at the next token: point at its key.
  static YAML::Mark ValueMark(const YAML::Node& key, const YAML::Node& value);
  // Checks that the keys of `map` are scalars, each once; returns the (key, value) pairs.
  std::vector<std::pair<YAML::Node, YAML::Node>> Entries(const YAML::Node& map,
                                                         const std::string& prefix);

  std::string file_;
  std::vector<ConfigDiagnostic> diagnostics_;
};

}  // namespace internal
}  // namespace stereobench

#endif  // STEREOBENCH_CORE_SRC_YAML_DIAGNOSTICS_H_
