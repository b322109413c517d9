// What a plugin author includes. A plugin is one class deriving from one interface of
// interfaces.h, a constructor taking (const ParamValues&, const HostServices&), a parameter
// array, and one macro:
//
//   class ShiTomasi : public stereobench::Detector {
//    public:
//     ShiTomasi(const stereobench::ParamValues& p, const stereobench::HostServices& host);
//     ...
//   };
//   const StereobenchParamSpec kParams[] = {stereobench::IntParam(...), ...};
//   STEREOBENCH_REGISTER_PLUGIN(ShiTomasi, "shi_tomasi", "1.0.0",
//                               "KLT good features to track", kParams, SB_FLAG_NONE)
//
// Checks the schema cannot express (an odd window, min <= max) go into a static member
//
//     static std::vector<stereobench::ParamProblem> Validate(const stereobench::ParamValues& p);
//
// which the macro finds and exports (StereobenchPluginInfo::validate), so that `stereobench
// validate` and the pipeline loader report each problem at its key's file:line:column before
// anything runs; the constructor calls ThrowIfInvalid(name, Validate(p)) so that a plugin
// created some other way refuses the same parameters.
//
// Build it with stereobench_add_plugin() (cmake/StereobenchPlugin.cmake): a MODULE library with
// hidden visibility and -Wl,--no-undefined that links the core API only.
#ifndef STEREOBENCH_PLUGIN_H_
#define STEREOBENCH_PLUGIN_H_

#include "stereobench/error.h"
#include "stereobench/host_services.h"
#include "stereobench/interfaces.h"
#include "stereobench/params.h"
#include "stereobench/plugin_abi.h"

#include <Eigen/Core>
#include <opencv2/core/version.hpp>

#include <cstdio>
#include <exception>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#define SB_INTERNAL_STR2(x) #x
#define SB_INTERNAL_STR(x) SB_INTERNAL_STR2(x)

// Everything that must agree between host and plugin for C++ objects to cross the boundary.
// Tests override it to build a plugin with a foreign fingerprint.
#ifndef STEREOBENCH_BUILD_FINGERPRINT
#define STEREOBENCH_BUILD_FINGERPRINT \
  "gcc " __VERSION__ "; c++ " SB_INTERNAL_STR(__cplusplus) "; eigen " SB_INTERNAL_STR( \
      EIGEN_WORLD_VERSION) "." SB_INTERNAL_STR(EIGEN_MAJOR_VERSION) "." SB_INTERNAL_STR( \
      EIGEN_MINOR_VERSION) "; opencv " CV_VERSION                                      \
                           "; eigen_max_static_align " SB_INTERNAL_STR(EIGEN_MAX_STATIC_ALIGN_BYTES)
#endif

namespace stereobench {

// The fingerprint the host was built with (core library).
const char* HostBuildFingerprint();

// Throws Error(kConfig) with every problem of `problems`, "plugin.param: message" one per line;
// does nothing when there are none. For a plugin's constructor, after its Validate.
inline void ThrowIfInvalid(const char* plugin, const std::vector<ParamProblem>& problems) {
  if (problems.empty()) return;
  std::string message;
  for (const ParamProblem& p : problems) {
    if (!message.empty()) message += "\n";
    message += std::string(plugin) + (p.param.empty() ? "" : "." + p.param) + ": " + p.message;
  }
  throw Error(ErrorCode::kConfig, message);
}

namespace internal {

inline void CopyError(const char* message, char* error, size_t error_size) {
  if (error != nullptr && error_size > 0) std::snprintf(error, error_size, "%s", message);
}

// A constructor's stereobench::Error crosses the C boundary as kErrorCodeTag, the code's digit,
// then the message, so that the host keeps a bad parameter (kConfig) or bad data (kInput) apart
// from a plugin failure (PluginRegistry::Create reads and strips the two bytes).
constexpr char kErrorCodeTag = '\x1e';
inline void CopyCodedError(const Error& e, char* error, size_t error_size) {
  if (error != nullptr && error_size > 0) {
    std::snprintf(error, error_size, "%c%d%s", kErrorCodeTag, e.exit_code() % 10, e.what());
  }
}

// Finds the one interface a plugin class derives from.
template <class T>
struct InterfaceOf {
 private:
  static Source* Pick(Source*);
  static Detector* Pick(Detector*);
  static StereoMatcher* Pick(StereoMatcher*);
  static Tracker* Pick(Tracker*);
  static Estimator* Pick(Estimator*);
  static Fusion* Pick(Fusion*);

 public:
  using type = std::remove_pointer_t<decltype(Pick(static_cast<T*>(nullptr)))>;
};

template <class PluginClass>
void* CreatePlugin(const void* host, const void* params, char* error, size_t error_size) {
  try {
    using Interface = typename InterfaceOf<PluginClass>::type;
    Interface* instance = new PluginClass(*static_cast<const ParamValues*>(params),
                                          *static_cast<const HostServices*>(host));
    return static_cast<Plugin*>(instance);
  } catch (const Error& e) {
    CopyCodedError(e, error, error_size);
  } catch (const std::exception& e) {
    CopyError(e.what(), error, error_size);
  } catch (...) {
    CopyError("constructor threw a non-standard exception", error, error_size);
  }
  return nullptr;
}

// Whether a plugin class has `static std::vector<ParamProblem> Validate(const ParamValues&)`.
template <class T, class = void>
struct HasValidate : std::false_type {};
template <class T>
struct HasValidate<T, std::void_t<decltype(T::Validate(std::declval<const ParamValues&>()))>>
    : std::is_same<decltype(T::Validate(std::declval<const ParamValues&>())),
                   std::vector<ParamProblem>> {};

template <class PluginClass>
int ValidatePlugin(const void* params, StereobenchReportFn report, void* context) {
  try {
    const std::vector<ParamProblem> problems =
        PluginClass::Validate(*static_cast<const ParamValues*>(params));
    for (const ParamProblem& p : problems) {
      report(context, p.param.empty() ? nullptr : p.param.c_str(), p.message.c_str());
    }
    return static_cast<int>(problems.size());
  } catch (const std::exception& e) {
    report(context, nullptr, e.what());
  } catch (...) {
    report(context, nullptr, "Validate threw a non-standard exception");
  }
  return -1;
}

// The `validate` entry of a plugin class: ValidatePlugin when it has a Validate, else NULL.
template <class PluginClass>
constexpr int (*ValidateEntry())(const void*, StereobenchReportFn, void*) {
  if constexpr (HasValidate<PluginClass>::value) {
    return &ValidatePlugin<PluginClass>;
  } else {
    return nullptr;
  }
}

template <class PluginClass>
void DestroyPlugin(void* instance) {
  try {
    delete static_cast<Plugin*>(instance);
  } catch (...) {
    // A throwing destructor must not cross the C boundary; there is nothing left to clean up.
  }
}

}  // namespace internal
}  // namespace stereobench

#define STEREOBENCH_REGISTER_PLUGIN(CLASS, NAME, VERSION, DESCRIPTION, PARAMS, FLAGS) \
  extern "C" __attribute__((visibility("default"))) const StereobenchPluginInfo*      \
  stereobench_plugin_v1(void) {                                                       \
    using Interface = ::stereobench::internal::InterfaceOf<CLASS>::type;              \
    static const StereobenchPluginInfo info = {                                       \
        static_cast<uint32_t>(sizeof(StereobenchPluginInfo)),                         \
        STEREOBENCH_ABI_VERSION,                                                      \
        Interface::kKind,                                                             \
        Interface::kInterfaceVersion,                                                 \
        static_cast<uint32_t>(FLAGS),                                                 \
        NAME,                                                                         \
        VERSION,                                                                      \
        DESCRIPTION,                                                                  \
        STEREOBENCH_BUILD_FINGERPRINT,                                                \
        PARAMS,                                                                       \
        static_cast<uint32_t>(sizeof(PARAMS) / sizeof(PARAMS[0])),                    \
        &::stereobench::internal::CreatePlugin<CLASS>,                                \
        &::stereobench::internal::DestroyPlugin<CLASS>,                               \
        ::stereobench::internal::ValidateEntry<CLASS>(),                              \
    };                                                                                \
    return &info;                                                                     \
  }

#endif  // STEREOBENCH_PLUGIN_H_
