#include "yaml_diagnostics.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <map>

namespace stereobench {
namespace internal {

std::string DidYouMean(const std::string& name, const std::vector<std::string>& candidates) {
  const std::string closest = ClosestName(name, candidates);
  return closest.empty() ? "" : "; did you mean '" + closest + "'?";
}

std::string Shown(const std::string& text, size_t max_bytes) {
  if (text.size() <= max_bytes) return text;
  size_t cut = max_bytes;
  // Back to the first byte of a UTF-8 sequence (continuation bytes are 10xxxxxx).
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  return text.substr(0, cut) + "... (" + std::to_string(text.size()) + " bytes)";
}

// `text` with every byte that is not part of a well-formed UTF-8 sequence (a stray continuation
// byte, a cut sequence, an overlong form, a surrogate, a code point past U+10FFFF) replaced by
// U+FFFD. yaml-cpp writes plain scalars as they are: a Latin-1 description or a non-UTF-8 path
// would make manifest.yaml invalid YAML for strict parsers.
std::string ValidUtf8(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  const size_t n = text.size();
  for (size_t i = 0; i < n;) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    size_t length = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the second byte
    if (c < 0x80) {
      length = 1;
    } else if (c >= 0xC2 && c <= 0xDF) {
      length = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      length = 3;
      if (c == 0xE0) lo = 0xA0;  // overlong
      if (c == 0xED) hi = 0x9F;  // surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      length = 4;
      if (c == 0xF0) lo = 0x90;  // overlong
      if (c == 0xF4) hi = 0x8F;  // past U+10FFFF
    }
    bool ok = length > 0 && i + length <= n;
    for (size_t k = 1; ok && k < length; ++k) {
      const unsigned char b = static_cast<unsigned char>(text[i + k]);
      ok = k == 1 ? (b >= lo && b <= hi) : (b >= 0x80 && b <= 0xBF);
    }
    if (ok) {
      out.append(text, i, length);
      i += length;
    } else {
      out += "\xEF\xBF\xBD";  // U+FFFD for the first byte; resynchronise on the next
      ++i;
    }
  }
  return out;
}

std::string TooLongName(const std::string& name) {
  if (name.size() > kMaxNameBytes) {
    return "a name of " + std::to_string(name.size()) + " bytes, longer than " +
           std::to_string(kMaxNameBytes);
  }
  // A name is text: bytes that are not UTF-8 would come back from the YAML emitter as U+FFFD
  // (three bytes each), another name, perhaps too long.
  if (ValidUtf8(name) != name) return "a name that is not valid UTF-8 text";
  return "";
}

std::string Found(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar: {
      const std::string& s = node.Scalar();
      if (s.empty()) return "an empty string";
      if (s.size() > 200) return "'" + Shown(s) + "'";
      char* end = nullptr;
      std::strtod(s.c_str(), &end);
      return *end == '\0' ? s : "'" + s + "'";
    }
    case YAML::NodeType::Sequence:
      return "a sequence";
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "nothing (null)";
  }
}

SourcePosition YamlDiagnosticParser::Position(const YAML::Mark& mark) const {
  // yaml-cpp marks are 0-based, and -1 for nodes with no place in the text.
  return {file_, std::max(mark.line, 0) + 1, std::max(mark.column, 0) + 1};
}

void YamlDiagnosticParser::Report(const YAML::Mark& mark, std::string key, std::string message) {
  diagnostics_.push_back({Position(mark), std::move(key), std::move(message)});
}

YAML::Mark YamlDiagnosticParser::ValueMark(const YAML::Node& key, const YAML::Node& value) {
  return value.IsNull() ? key.Mark() : value.Mark();
}

std::vector<std::pair<YAML::Node, YAML::Node>> YamlDiagnosticParser::Entries(
    const YAML::Node& map, const std::string& prefix) {
  std::vector<std::pair<YAML::Node, YAML::Node>> entries;
  std::map<std::string, int> first_line;
  for (const auto& entry : map) {
    const YAML::Node key = entry.first;
    if (!key.IsScalar()) {
      Report(key.Mark(), prefix, "expected a key name, got " + Found(key));
      continue;
    }
    const std::string dotted =
        prefix.empty() ? Shown(key.Scalar()) : prefix + "." + Shown(key.Scalar());
    const int line = Position(key.Mark()).line;
    if (!first_line.emplace(key.Scalar(), line).second) {
      Report(
          key.Mark(), dotted,
          "duplicate key (first given on line " + std::to_string(first_line[key.Scalar()]) + ")");
      continue;
    }
    entries.emplace_back(key, entry.second);
  }
  return entries;
}

}  // namespace internal
}  // namespace stereobench
