// Dataset specs: the one-string names of sequences used on the command line and in experiment
// files.
//
//   synthetic:straight?seed=3&noise_px=0.5   source plugin `synthetic`, location `straight`
//   kitti:/data/kitti/00                     source plugin `kitti`, location `/data/kitti/00`
//   /data/recorded/run1                      an existing directory: `native:/data/recorded/run1`
//
// NAME is the source plugin, LOCATION is what that plugin makes of it (a scenario, a folder, a
// device), and the query sets the plugin's declared parameters.
#ifndef STEREOBENCH_HOST_DATASET_SPEC_H_
#define STEREOBENCH_HOST_DATASET_SPEC_H_

#include "stereobench/host/catalog.h"
#include "stereobench/params.h"

#include <string>

namespace stereobench {

struct DatasetSpec {
  std::string text;           // the spec as given
  std::string source_plugin;  // "synthetic", "native", ...
  std::string location;       // "straight", a directory; may be empty
  ParamValues params;         // the query's values only, validated (defaults are not filled in)
  // `fault.NAME=value` query keys (host/fault_injection.h), by NAME, validated.
  ParamValues faults;
};

// Parses `NAME:LOCATION?key=value&key2=value2` (or a bare existing directory, read as
// `native:DIR`) and validates the query against the declared parameters of source plugin NAME.
// Throws Error(kConfig) naming the spec and every problem: an unknown source (listing the
// installed ones), a query item that is not key=value, a key given twice, an unknown key (with
// the closest declared one), a value that does not fit (what was expected, what was found).
DatasetSpec ParseDatasetSpec(const std::string& text, const PluginCatalog& catalog);

// `NAME:LOCATION?k1=v1&k2=v2` with the keys sorted and the values normalized (enums lower-case,
// numbers in their shortest exact form), so that equal datasets give equal strings: for caches
// and manifests.
std::string CanonicalDatasetSpec(const DatasetSpec& spec);

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_DATASET_SPEC_H_
