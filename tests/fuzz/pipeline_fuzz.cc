// Pipeline YAML (host/pipeline_config.h) against the static plugin infos of the core_config
// tests. Properties: a rejected file carries at least one diagnostic; an accepted one prints
// (PipelineToYaml, what manifests hold) as YAML that parses back to the same text.
#include "fake_catalog.h"
#include "fuzz_util.h"
#include "stereobench/host/pipeline_config.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const stereobench::PluginCatalog& catalog = stereobench::FakeCatalog::Get();
  stereobench::PipelineConfig pipeline;
  try {
    pipeline = stereobench::ParsePipeline(text, "fuzz.yaml", catalog);
  } catch (const stereobench::ConfigError& e) {
    SB_FUZZ_CHECK(!e.diagnostics().empty());
    for (const stereobench::ConfigDiagnostic& d : e.diagnostics()) {
      SB_FUZZ_CHECK(d.where.line >= 0 && d.where.column >= 0);
      (void)d.ToString();
    }
    return 0;
  } catch (const stereobench::Error&) {
    return 0;
  }
  const std::string yaml = stereobench::PipelineToYaml(pipeline);
  try {
    const stereobench::PipelineConfig again =
        stereobench::ParsePipeline(yaml, "fuzz-resolved.yaml", catalog);
    SB_FUZZ_CHECK(stereobench::PipelineToYaml(again) == yaml);
  } catch (const stereobench::Error& e) {
    std::fprintf(stderr, "PipelineToYaml output does not parse back:\n%s\n%s\n", yaml.c_str(),
                 e.what());
    std::abort();
  }
  return 0;
}
