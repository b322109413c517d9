// A fusion plugin built only for the `stereobench validate` tests: it lets a pipeline validate
// against real dlopen-ed plugins without depending on any plugin of the project.
#include "stereobench/plugin.h"

namespace {

class ConfigTestFusion : public stereobench::Fusion {
 public:
  ConfigTestFusion(const stereobench::ParamValues&, const stereobench::HostServices&) {}
  stereobench::FusionOutput Update(const stereobench::FusionInput&) override { return {}; }
};

const StereobenchParamSpec kParams[] = {
    stereobench::DoubleParam("gain", 0.5, 0, 1, "", "a parameter to validate"),
};

}  // namespace

STEREOBENCH_REGISTER_PLUGIN(ConfigTestFusion, "config_test_fusion", "1.0.0",
                            "test-only fusion plugin", kParams, SB_FLAG_NONE)
