// Plugin parameters: declaration helpers for plugin authors and the validated values a plugin
// receives at creation.
//
// A plugin declares its parameters as a static array of StereobenchParamSpec built with the
// helpers below, e.g.
//
//   const StereobenchParamSpec kParams[] = {
//       stereobench::IntParam("max_features", 25, 1, 100000, "", "number of features to keep"),
//       stereobench::DoubleParam("min_distance_px", 20, 0, 1000, "px", "minimum feature spacing"),
//       stereobench::EnumParam("cost", "sad", "sad,ssd,ncc,census", "matching cost"),
//   };
//
// The host fills every declared parameter (defaults included) before calling the plugin's
// constructor, so a plugin can read any declared name without checking for its presence.
#ifndef STEREOBENCH_PARAMS_H_
#define STEREOBENCH_PARAMS_H_

#include "stereobench/plugin_abi.h"

#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <variant>
#include <vector>

namespace stereobench {

constexpr StereobenchParamSpec BoolParam(const char* name, bool default_value, const char* doc) {
  return {name, SB_PARAM_BOOL, default_value ? 1.0 : 0.0, "", 0, 1, "", "", doc};
}
constexpr StereobenchParamSpec IntParam(const char* name, int64_t default_value, double min_value,
                                        double max_value, const char* unit, const char* doc) {
  return {name, SB_PARAM_INT, static_cast<double>(default_value), "", min_value, max_value, "",
          unit, doc};
}
constexpr StereobenchParamSpec DoubleParam(const char* name, double default_value, double min_value,
                                           double max_value, const char* unit, const char* doc) {
  return {name, SB_PARAM_DOUBLE, default_value, "", min_value, max_value, "", unit, doc};
}
constexpr StereobenchParamSpec StringParam(const char* name, const char* default_value,
                                           const char* doc) {
  return {name, SB_PARAM_STRING, 0, default_value, 0, 0, "", "", doc};
}
constexpr StereobenchParamSpec EnumParam(const char* name, const char* default_value,
                                         const char* choices, const char* doc) {
  return {name, SB_PARAM_ENUM, 0, default_value, 0, 0, choices, "", doc};
}

const char* ParamTypeName(uint32_t type);
// The choices of an enum parameter, split at commas.
std::vector<std::string> SplitChoices(const char* choices);

using ParamValue = std::variant<bool, int64_t, double, std::string>;

// Validated parameter values of one plugin instance, keyed by parameter name.
class ParamValues {
 public:
  void Set(const std::string& name, ParamValue value) { values_[name] = std::move(value); }
  bool Has(const std::string& name) const { return values_.count(name) != 0; }

  // Typed getters. They throw stereobench::Error naming the parameter when it is missing or has
  // another type; an int parameter may be read as a double.
  bool GetBool(const std::string& name) const;
  int64_t GetInt(const std::string& name) const;
  double GetDouble(const std::string& name) const;
  // Strings and enums (enum values are stored lower-case).
  const std::string& GetString(const std::string& name) const;

  const std::map<std::string, ParamValue>& values() const { return values_; }

  // Every declared parameter set to its default.
  static ParamValues Defaults(const StereobenchParamSpec* specs, uint32_t count);

 private:
  const ParamValue& Get(const std::string& name) const;
  std::map<std::string, ParamValue> values_;
};

// Text form of a value, as written in manifests and `stereobench plugins`.
std::string FormatParamValue(const ParamValue& value);
std::string FormatDefault(const StereobenchParamSpec& spec);

// Parses `text` as a value of `spec`. Returns false and sets `expected` (e.g. "an integer in
// [1, 100000]") when it does not fit. Enum names are matched case-insensitively.
bool ParseParamValue(const StereobenchParamSpec& spec, const std::string& text, ParamValue* out,
                     std::string* expected);

// What a value of `spec` must be, in words: "an integer in [1, 100000]", "one of sad, ssd".
std::string DescribeExpected(const StereobenchParamSpec& spec);

}  // namespace stereobench

#endif  // STEREOBENCH_PARAMS_H_
