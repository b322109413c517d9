// What the pipeline loader needs to know about installed plugins: their declared info.
// PluginRegistry (loader.h) implements it; tests may implement it with static infos.
#ifndef STEREOBENCH_HOST_CATALOG_H_
#define STEREOBENCH_HOST_CATALOG_H_

#include "stereobench/plugin_abi.h"

#include <cstdint>
#include <string>
#include <vector>

namespace stereobench {

// "source", "detector", ... for SB_KIND_* values; "unknown" otherwise.
const char* KindName(uint32_t kind);
// The SB_KIND_* value of "detector" etc.; 0 when `name` is no kind.
uint32_t KindFromName(const std::string& name);

class PluginCatalog {
 public:
  virtual ~PluginCatalog();
  // Info of the plugin `name` of `kind`, or null.
  virtual const StereobenchPluginInfo* Find(uint32_t kind, const std::string& name) const = 0;
  // Infos of every plugin of `kind`, sorted by name.
  virtual std::vector<const StereobenchPluginInfo*> OfKind(uint32_t kind) const = 0;
};

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_CATALOG_H_
