// Dataset specs (host/dataset_spec.h) and the helpers experiments apply to them. Properties: the
// canonical form of an accepted spec parses back to itself; SafeFolderName gives a non-empty
// name of [A-Za-z0-9._=+-] only.
#include "fake_catalog.h"
#include "fuzz_util.h"
#include "stereobench/host/dataset_spec.h"
#include "stereobench/host/experiment_config.h"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const stereobench::PluginCatalog& catalog = stereobench::FakeCatalog::Get();

  const std::string folder = stereobench::SafeFolderName(text);
  SB_FUZZ_CHECK(!folder.empty());
  for (char c : folder) {
    SB_FUZZ_CHECK(c != 0 &&
                  std::strchr("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._=+-",
                              c) != nullptr);
  }
  try {
    (void)stereobench::ResolveDatasetSpecPaths(text, "/base/dir", catalog);
  } catch (const stereobench::Error&) {
  }

  stereobench::DatasetSpec spec;
  try {
    spec = stereobench::ParseDatasetSpec(text, catalog);
  } catch (const stereobench::Error&) {
    return 0;
  }
  (void)stereobench::DefaultSequenceLabel(spec);
  const std::string canonical = stereobench::CanonicalDatasetSpec(spec);
  try {
    const stereobench::DatasetSpec again = stereobench::ParseDatasetSpec(canonical, catalog);
    SB_FUZZ_CHECK(stereobench::CanonicalDatasetSpec(again) == canonical);
  } catch (const stereobench::Error& e) {
    std::fprintf(stderr, "canonical spec '%s' does not parse back: %s\n", canonical.c_str(),
                 e.what());
    std::abort();
  }
  return 0;
}
