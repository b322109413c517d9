#include "stereobench/yaml_reader.h"

#include "stereobench/error.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace stereobench {
namespace {

const YamlNode& NullNode() {
  static const YamlNode null_node;
  return null_node;
}

// yaml-cpp's tree as plain values; marks are 0-based, and -1 for nodes not in the text.
YamlNode Convert(const YAML::Node& node) {
  YamlNode out;
  const YAML::Mark mark = node.Mark();
  out.line = mark.line < 0 ? 0 : mark.line + 1;
  out.column = mark.column < 0 ? 0 : mark.column + 1;
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      out.kind = YamlNode::Kind::kScalar;
      out.scalar = node.Scalar();
      break;
    case YAML::NodeType::Sequence:
      out.kind = YamlNode::Kind::kSequence;
      for (const YAML::Node& item : node) out.items.push_back(Convert(item));
      break;
    case YAML::NodeType::Map:
      out.kind = YamlNode::Kind::kMap;
      for (const auto& entry : node) {
        out.entries.emplace_back(Convert(entry.first), Convert(entry.second));
      }
      break;
    default:
      break;
  }
  return out;
}

}  // namespace

const YamlNode* YamlNode::Find(const std::string& key) const {
  for (const auto& [k, v] : entries) {
    if (k.IsScalar() && k.scalar == key) return &v;
  }
  return nullptr;
}

YamlReader::YamlReader(std::string file, const std::string& text, bool require_map)
    : file_(std::move(file)) {
  try {
    root_ = Convert(YAML::Load(text));
  } catch (const YAML::Exception& e) {
    errors_.push_back(file_ + ":" + std::to_string(std::max(e.mark.line, 0) + 1) +
                      ": not valid YAML: " + e.msg);
    return;
  }
  if (require_map && !root_.IsMap()) {
    errors_.push_back(file_ + ":1: expected a YAML mapping at the top level");
  }
}

std::string YamlReader::Where(const YamlNode& node) const {
  return node.line > 0 ? file_ + ":" + std::to_string(node.line) : file_;
}

void YamlReader::Report(const YamlNode& node, const std::string& message) {
  errors_.push_back(Where(node) + ": " + message);
}

void YamlReader::ReportFile(const std::string& message) {
  errors_.push_back(file_ + ": " + message);
}

const YamlNode& YamlReader::Need(const YamlNode& map, const std::string& key,
                                 const std::string& what) {
  if (!map.IsMap()) {
    // A null node is the result of an earlier failed lookup, reported already.
    if (!map.IsNull() || map.line > 0) {
      Report(map,
             "expected a mapping holding '" + key + "'" + (what.empty() ? "" : " (" + what + ")"));
    }
    return NullNode();
  }
  if (const YamlNode* value = map.Find(key)) return *value;
  const std::string message =
      "missing key '" + key + "'" + (what.empty() ? "" : " (expected " + what + ")");
  if (&map == &root_) {
    ReportFile(message);
  } else {
    Report(map, message);
  }
  return NullNode();
}

double YamlReader::Number(const YamlNode& node, const std::string& key) {
  if (node.IsScalar()) {
    const std::string& s = node.scalar;
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (!s.empty() && end == s.c_str() + s.size() && errno == 0 && std::isfinite(v)) return v;
    Report(node, key + ": expected a number, got '" + s + "'");
    return 0.0;
  }
  if (node.IsNull() && node.line == 0) return 0.0;  // a missing key, reported by Need
  Report(node, key + ": expected a number");
  return 0.0;
}

double YamlReader::Positive(const YamlNode& map, const std::string& key) {
  const YamlNode& node = Need(map, key);
  const size_t before = errors_.size();
  const double v = Number(node, key);
  if (errors_.size() != before || (node.IsNull() && node.line == 0)) return 0.0;
  if (!(v > 0)) Report(node, key + ": expected a number > 0, got " + node.scalar);
  return v;
}

int YamlReader::PositiveInt(const YamlNode& map, const std::string& key) {
  const YamlNode& node = Need(map, key);
  const size_t before = errors_.size();
  const double v = Number(node, key);
  if (errors_.size() != before || (node.IsNull() && node.line == 0)) return 0;
  if (!(v > 0) || v != std::floor(v) || v > 1e6) {
    Report(node, key + ": expected an integer > 0, got " + node.scalar);
    return 0;
  }
  return static_cast<int>(v);
}

std::vector<double> YamlReader::Numbers(const YamlNode& node, const std::string& key,
                                        size_t count_min, size_t count_max) {
  std::vector<double> out;
  if (node.IsNull() && node.line == 0) return out;  // a missing key, reported by Need
  if (!node.IsSequence() || node.items.size() < count_min || node.items.size() > count_max) {
    const std::string want = count_min == count_max
                                 ? std::to_string(count_min)
                                 : std::to_string(count_min) + ".." + std::to_string(count_max);
    Report(node, key + ": expected a list of " + want + " numbers");
    return out;
  }
  for (const YamlNode& item : node.items) out.push_back(Number(item, key));
  return out;
}

void YamlReader::ThrowIfErrors() const {
  if (errors_.empty()) return;
  std::string message;
  for (const std::string& e : errors_) {
    if (!message.empty()) message += "\n";
    message += e;
  }
  throw Error(ErrorCode::kInput, message);
}

}  // namespace stereobench
