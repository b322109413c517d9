#include "stereobench/params.h"

#include "stereobench/error.h"
#include "strings.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <sstream>

namespace stereobench {
namespace {

using internal::Lower;

std::string FormatNumber(double v) {
  if (v == static_cast<double>(static_cast<int64_t>(v)) && std::abs(v) < 1e15) {
    return std::to_string(static_cast<int64_t>(v));
  }
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

std::string FormatRange(const StereobenchParamSpec& spec) {
  const bool has_min = std::isfinite(spec.min_value);
  const bool has_max = std::isfinite(spec.max_value);
  if (has_min && has_max) {
    return " in [" + FormatNumber(spec.min_value) + ", " + FormatNumber(spec.max_value) + "]";
  }
  if (has_min) return " >= " + FormatNumber(spec.min_value);
  if (has_max) return " <= " + FormatNumber(spec.max_value);
  return "";
}

}  // namespace

const char* ParamTypeName(uint32_t type) {
  switch (type) {
    case SB_PARAM_BOOL:
      return "bool";
    case SB_PARAM_INT:
      return "int";
    case SB_PARAM_DOUBLE:
      return "double";
    case SB_PARAM_STRING:
      return "string";
    case SB_PARAM_ENUM:
      return "enum";
  }
  return "unknown";
}

std::vector<std::string> SplitChoices(const char* choices) {
  std::vector<std::string> out;
  if (choices == nullptr) return out;
  std::string item;
  for (const char* c = choices;; ++c) {
    if (*c == ',' || *c == '\0') {
      if (!item.empty()) out.push_back(item);
      item.clear();
      if (*c == '\0') break;
    } else if (*c != ' ') {
      item += *c;
    }
  }
  return out;
}

const ParamValue& ParamValues::Get(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) {
    throw Error(ErrorCode::kInternal, "parameter '" + name + "' is not declared by this plugin");
  }
  return it->second;
}

bool ParamValues::GetBool(const std::string& name) const {
  const ParamValue& v = Get(name);
  if (const bool* b = std::get_if<bool>(&v)) return *b;
  throw Error(ErrorCode::kInternal, "parameter '" + name + "' is not a bool");
}

int64_t ParamValues::GetInt(const std::string& name) const {
  const ParamValue& v = Get(name);
  if (const int64_t* i = std::get_if<int64_t>(&v)) return *i;
  throw Error(ErrorCode::kInternal, "parameter '" + name + "' is not an integer");
}

double ParamValues::GetDouble(const std::string& name) const {
  const ParamValue& v = Get(name);
  if (const double* d = std::get_if<double>(&v)) return *d;
  if (const int64_t* i = std::get_if<int64_t>(&v)) return static_cast<double>(*i);
  throw Error(ErrorCode::kInternal, "parameter '" + name + "' is not a number");
}

const std::string& ParamValues::GetString(const std::string& name) const {
  const ParamValue& v = Get(name);
  if (const std::string* s = std::get_if<std::string>(&v)) return *s;
  throw Error(ErrorCode::kInternal, "parameter '" + name + "' is not a string");
}

ParamValues ParamValues::Defaults(const StereobenchParamSpec* specs, uint32_t count) {
  ParamValues values;
  for (uint32_t i = 0; i < count; ++i) {
    const StereobenchParamSpec& s = specs[i];
    switch (s.type) {
      case SB_PARAM_BOOL:
        values.Set(s.name, s.default_number != 0.0);
        break;
      case SB_PARAM_INT:
        values.Set(s.name, static_cast<int64_t>(s.default_number));
        break;
      case SB_PARAM_DOUBLE:
        values.Set(s.name, s.default_number);
        break;
      case SB_PARAM_ENUM:
        values.Set(s.name, Lower(s.default_text ? s.default_text : ""));
        break;
      default:
        values.Set(s.name, std::string(s.default_text ? s.default_text : ""));
        break;
    }
  }
  return values;
}

std::string FormatParamValue(const ParamValue& value) {
  if (const bool* b = std::get_if<bool>(&value)) return *b ? "true" : "false";
  if (const int64_t* i = std::get_if<int64_t>(&value)) return std::to_string(*i);
  if (const double* d = std::get_if<double>(&value)) return FormatNumber(*d);
  return std::get<std::string>(value);
}

std::string FormatDefault(const StereobenchParamSpec& spec) {
  switch (spec.type) {
    case SB_PARAM_BOOL:
      return spec.default_number != 0.0 ? "true" : "false";
    case SB_PARAM_INT:
    case SB_PARAM_DOUBLE:
      return FormatNumber(spec.default_number);
    default:
      return spec.default_text ? spec.default_text : "";
  }
}

std::string DescribeExpected(const StereobenchParamSpec& spec) {
  switch (spec.type) {
    case SB_PARAM_BOOL:
      return "a boolean (true or false)";
    case SB_PARAM_INT:
      return "an integer" + FormatRange(spec);
    case SB_PARAM_DOUBLE:
      return "a number" + FormatRange(spec);
    case SB_PARAM_ENUM: {
      std::string out = "one of ";
      const std::vector<std::string> choices = SplitChoices(spec.choices);
      for (size_t i = 0; i < choices.size(); ++i) out += (i ? ", " : "") + choices[i];
      return out;
    }
    default:
      return "a string";
  }
}

bool ParseParamValue(const StereobenchParamSpec& spec, const std::string& text, ParamValue* out,
                     std::string* expected) {
  *expected = DescribeExpected(spec);
  switch (spec.type) {
    case SB_PARAM_BOOL: {
      const std::string t = Lower(text);
      if (t == "true" || t == "yes" || t == "on" || t == "1") {
        *out = true;
        return true;
      }
      if (t == "false" || t == "no" || t == "off" || t == "0") {
        *out = false;
        return true;
      }
      return false;
    }
    case SB_PARAM_INT: {
      if (text.empty()) return false;
      errno = 0;
      char* end = nullptr;
      const long long v = std::strtoll(text.c_str(), &end, 10);
      if (errno != 0 || *end != '\0') return false;
      if (v < spec.min_value || v > spec.max_value) return false;
      *out = static_cast<int64_t>(v);
      return true;
    }
    case SB_PARAM_DOUBLE: {
      if (text.empty()) return false;
      errno = 0;
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (errno != 0 || *end != '\0' || !std::isfinite(v)) return false;
      if (v < spec.min_value || v > spec.max_value) return false;
      *out = v;
      return true;
    }
    case SB_PARAM_ENUM: {
      const std::string t = Lower(text);
      for (const std::string& choice : SplitChoices(spec.choices)) {
        if (Lower(choice) == t) {
          *out = t;
          return true;
        }
      }
      return false;
    }
    default:
      *out = text;
      return true;
  }
}

}  // namespace stereobench
