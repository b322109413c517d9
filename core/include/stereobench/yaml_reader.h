// Reading small YAML data files (calibrations, robot models, metadata, sensor descriptions) with
// every problem collected, each as "file:line: key: message", before failing once with all of
// them. Part of the plugin API: sources and the datasets library read their YAML through it, so
// yaml-cpp stays private to the core (the document is handed out as plain YamlNode values).
//
//   YamlReader yaml("seq/calib.yaml", text);            // a syntax error is the first problem
//   const double fx = yaml.Positive(yaml.root(), "fx");  // reports and returns 0 when bad
//   ...
//   yaml.ThrowIfErrors();                                // Error(kInput), one problem per line
//
// Lookups that fail report and return a null node or a neutral value, so that a reader goes on
// and finds the next problem; it must not use the values once errors() is not empty.
#ifndef STEREOBENCH_YAML_READER_H_
#define STEREOBENCH_YAML_READER_H_

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace stereobench {

// One node of a YAML document.
struct YamlNode {
  enum class Kind { kNull, kScalar, kSequence, kMap };
  Kind kind = Kind::kNull;
  std::string scalar;           // kScalar: the text (unquoted)
  int line = 0;                 // 1-based; 0 for a node that is not in the text (a missing key)
  int column = 0;               // 1-based
  std::vector<YamlNode> items;  // kSequence
  std::vector<std::pair<YamlNode, YamlNode>> entries;  // kMap: (key, value) in file order

  bool IsNull() const { return kind == Kind::kNull; }
  bool IsScalar() const { return kind == Kind::kScalar; }
  bool IsSequence() const { return kind == Kind::kSequence; }
  bool IsMap() const { return kind == Kind::kMap; }
  // The value of the first entry whose key is the scalar `key`; nullptr when there is none (or
  // this is not a mapping).
  const YamlNode* Find(const std::string& key) const;
};

class YamlReader {
 public:
  // Parses `text`; `file` names it in messages. Invalid YAML is reported as "file:line: not
  // valid YAML: reason" and leaves a null root; `require_map` also reports a document that is
  // not a mapping ("file:1: expected a YAML mapping at the top level").
  YamlReader(std::string file, const std::string& text, bool require_map = true);

  const std::string& file() const { return file_; }
  const YamlNode& root() const { return root_; }

  // "file:line" of a node, "file" for a node not in the text.
  std::string Where(const YamlNode& node) const;
  // Records "Where(node): message".
  void Report(const YamlNode& node, const std::string& message);
  // Records "file: message", for what concerns the whole file.
  void ReportFile(const std::string& message);

  // map[key]; a missing key is reported as "Where(map): missing key 'key'" (+ " (expected
  // what)" when `what` is given; "file: ..." for a key of the top-level mapping, which has no
  // line of its own) and gives a null node. A `map` that is not a mapping is
  // reported as "Where(map): expected a mapping holding 'key'".
  const YamlNode& Need(const YamlNode& map, const std::string& key, const std::string& what = "");

  // A finite number (strtod syntax, the whole scalar); else reports "key: expected a number,
  // got 'text'" (or "key: expected a number" for a list, mapping or nothing) and returns 0.
  double Number(const YamlNode& node, const std::string& key);
  // Need + Number + "> 0": "key: expected a number > 0, got text".
  double Positive(const YamlNode& map, const std::string& key);
  // Need + an integer in [1, 1e6]: "key: expected an integer > 0, got text".
  int PositiveInt(const YamlNode& map, const std::string& key);
  // A list of count_min..count_max numbers: "key: expected a list of N numbers" (N or MIN..MAX);
  // then each item as Number. Returns what could be read.
  std::vector<double> Numbers(const YamlNode& node, const std::string& key, size_t count_min,
                              size_t count_max);

  const std::vector<std::string>& errors() const { return errors_; }
  bool ok() const { return errors_.empty(); }
  // Throws Error(kInput) whose message is every problem, one per line, in the order found.
  void ThrowIfErrors() const;

 private:
  std::string file_;
  YamlNode root_;
  std::vector<std::string> errors_;
};

}  // namespace stereobench

#endif  // STEREOBENCH_YAML_READER_H_
