// Experiment YAML (host/experiment_config.h) from text. The experiment sits in a scratch folder
// that holds two valid pipeline files (a.yaml, b.yaml) and a native-looking folder (seq/) for
// relative references. Inputs naming /dev, /proc or /sys are skipped: a variant may name any file,
// and reading a device (stdin, /dev/zero) would block or never end, which is the user's choice,
// not a parser bug.
#include "fake_catalog.h"
#include "fuzz_util.h"
#include "stereobench/host/experiment_config.h"

#include <cstddef>
#include <cstdint>
#include <string>

namespace {

const std::string& ExperimentFile() {
  static const std::string file = [] {
    const std::string dir = stereobench::fuzz::ScratchDir() + "/experiment";
    stereobench::fuzz::WriteFile(dir + "/a.yaml",
                                 "name: a\ndetector: orb\nstereo: row_descriptor\n"
                                 "tracker: descriptor\nestimator: rigid_3d3d\nfusion: ekf\n");
    stereobench::fuzz::WriteFile(dir + "/b.yaml", "name: b\nfusion: dead_reckoning\n");
    stereobench::fuzz::WriteFile(dir + "/seq/calib.yaml", "");
    return dir + "/experiment.yaml";
  }();
  return file;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (const char* special : {"/dev", "/proc", "/sys"}) {
    if (text.find(special) != std::string::npos) return -1;  // not added to the corpus
  }
  const stereobench::PluginCatalog& catalog = stereobench::FakeCatalog::Get();
  try {
    const stereobench::ExperimentConfig config =
        stereobench::ParseExperiment(text, ExperimentFile(), catalog);
    SB_FUZZ_CHECK(!config.sequences.empty() && !config.variants.empty());
    SB_FUZZ_CHECK(config.repeats >= 1);
    for (const auto& s : config.sequences) SB_FUZZ_CHECK(!s.dir_name.empty());
    for (const auto& v : config.variants) SB_FUZZ_CHECK(!v.dir_name.empty());
  } catch (const stereobench::ConfigError& e) {
    SB_FUZZ_CHECK(!e.diagnostics().empty());
  } catch (const stereobench::Error&) {
  }
  return 0;
}
