// The C boundary between the stereobench host and a plugin shared library.
//
// Every plugin library exports exactly one function, STEREOBENCH_PLUGIN_ENTRY_NAME, that returns a
// pointer to a static StereobenchPluginInfo. The host reads `struct_size` and `abi_version`
// before any other field, so a plugin built against another ABI is refused before the host reads
// memory it does not understand. Plugin authors never fill this struct by hand: they use
// STEREOBENCH_REGISTER_PLUGIN from plugin.h.
//
// Nothing here may throw: `create` and `destroy` are generated with a catch-all so that no C++
// exception crosses the C boundary.
#ifndef STEREOBENCH_PLUGIN_ABI_H_
#define STEREOBENCH_PLUGIN_ABI_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

// Bumped whenever the layout of StereobenchPluginInfo or StereobenchParamSpec changes.
//   1: the first layout.
//   2: StereobenchPluginInfo::validate appended. The host still loads ABI 1 plugins (their info
//      ends before `validate`, which the host then reads as NULL).
#define STEREOBENCH_ABI_VERSION 2u
// The oldest ABI version this host loads.
#define STEREOBENCH_ABI_VERSION_MIN 1u

// The exported entry point; the `_v1` suffix is part of the ABI version handshake.
#define STEREOBENCH_PLUGIN_ENTRY_NAME "stereobench_plugin_v1"

// Plugin kinds. The numeric values are part of the ABI.
enum StereobenchPluginKind {
  SB_KIND_SOURCE = 1,
  SB_KIND_DETECTOR = 2,
  SB_KIND_STEREO = 3,
  SB_KIND_TRACKER = 4,
  SB_KIND_ESTIMATOR = 5,
  SB_KIND_FUSION = 6,
};

// Parameter types. Enum parameters carry their choices as a comma-separated list.
enum StereobenchParamType {
  SB_PARAM_BOOL = 1,
  SB_PARAM_INT = 2,
  SB_PARAM_DOUBLE = 3,
  SB_PARAM_STRING = 4,
  SB_PARAM_ENUM = 5,
};

// Capability flags a plugin declares so that a pipeline can be validated without running it.
enum StereobenchPluginFlags {
  SB_FLAG_NONE = 0,
  // detector: fills FeatureSet::descriptors.
  SB_FLAG_PROVIDES_DESCRIPTORS = 1u << 0,
  // stereo: needs the detector to run on the right image as well.
  SB_FLAG_NEEDS_RIGHT_FEATURES = 1u << 1,
  // stereo, tracker: needs descriptors from the detector.
  SB_FLAG_NEEDS_DESCRIPTORS = 1u << 2,
  // estimator: needs frame-to-frame tracks (a tracker stage).
  SB_FLAG_NEEDS_TRACKS = 1u << 3,
  // any stage: needs wheel odometry from the source (a fusion that integrates encoders; an
  // estimator or matcher that starts from the encoders' prediction). A pipeline with such a
  // plugin is refused before its first frame on a sequence without it.
  SB_FLAG_NEEDS_ODOMETRY = 1u << 4,
  // stereo: reads the right image (every stereo matcher; a mono source could not feed it).
  SB_FLAG_NEEDS_RIGHT_IMAGE = 1u << 5,
  // stereo: needs a depth prior per feature (Feature::predicted_disparity_px: the previous 3D
  // point of a tracked feature moved by the odometry prediction), i.e. a tracker stage.
  SB_FLAG_NEEDS_PRIOR_DEPTH = 1u << 6,
};

// One declared parameter. Numeric bounds are inclusive; use -HUGE_VAL / HUGE_VAL for none.
typedef struct StereobenchParamSpec {
  const char* name;          // snake_case, with the unit as suffix where there is one
  uint32_t type;             // StereobenchParamType
  double default_number;     // default for bool (0/1), int and double parameters
  const char* default_text;  // default for string and enum parameters
  double min_value;          // inclusive lower bound for int and double
  double max_value;          // inclusive upper bound for int and double
  const char* choices;       // enum only: "sad,ssd,ncc,census"
  const char* unit;          // "px", "m", "" ...
  const char* doc;           // one line
} StereobenchParamSpec;

// Called by a plugin's `validate` once per problem it finds in a parameter set: `param` is the
// parameter's name (NULL when the problem is not one parameter's, e.g. two that disagree: then
// the first of them is named in the message), `message` what is wrong and what was expected
// ("expected an odd integer, got 10"). Never throws.
typedef void (*StereobenchReportFn)(void* context, const char* param, const char* message);

typedef struct StereobenchPluginInfo {
  uint32_t struct_size;           // sizeof(StereobenchPluginInfo) as the plugin saw it
  uint32_t abi_version;           // STEREOBENCH_ABI_VERSION as the plugin saw it
  uint32_t kind;                  // StereobenchPluginKind
  uint32_t interface_version;     // version of the C++ interface of that kind
  uint32_t flags;                 // StereobenchPluginFlags
  const char* name;               // unique per kind, snake_case
  const char* version;            // plugin's own version, "1.0.0"
  const char* description;        // one line
  const char* build_fingerprint;  // compiler, C++ standard, Eigen, OpenCV, Eigen alignment
  const StereobenchParamSpec* params;
  uint32_t num_params;
  // Creates an instance. `host` points to a stereobench::HostServices, `params` to a validated
  // stereobench::ParamValues. Returns NULL and writes a message into `error` on failure.
  void* (*create)(const void* host, const void* params, char* error, size_t error_size);
  // Destroys an instance returned by `create`.
  void (*destroy)(void* instance);
  // ABI 2. Checks `params` (a validated stereobench::ParamValues, every declared parameter set)
  // for what the schema cannot say (an odd window, min <= max), without creating an instance:
  // `stereobench validate` and the pipeline loader report each problem at the parameter's
  // file:line:column. Calls `report` once per problem and returns their number; -1 when the
  // check itself failed (reported once with param NULL). NULL: no checks beyond the schema. The
  // constructor makes the same checks (STEREOBENCH_REGISTER_PLUGIN fills this from the class's
  // static Validate, plugin.h).
  int (*validate)(const void* params, StereobenchReportFn report, void* context);
} StereobenchPluginInfo;

typedef const StereobenchPluginInfo* (*StereobenchPluginEntryFn)(void);

#ifdef __cplusplus
}  // extern "C"
#endif

#endif  // STEREOBENCH_PLUGIN_ABI_H_
