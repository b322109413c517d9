// A fusion plugin built only for the `stereobench validate` tests: it lets a pipeline validate
// against real dlopen-ed plugins without depending on any plugin of the project.
#include "stereobench/plugin.h"

namespace {

class ConfigTestFusion : public stereobench::Fusion {
 public:
  // gain 0 is inside the declared range but refused by the constructor, as a plugin refuses a
  // combination of parameters that the schema cannot express.
  ConfigTestFusion(const stereobench::ParamValues& params, const stereobench::HostServices&) {
    if (params.GetDouble("gain") == 0.0) {
      throw stereobench::Error(stereobench::ErrorCode::kConfig,
                               "config_test_fusion.gain: expected a gain > 0 (the constructor "
                               "refuses 0), got 0");
    }
  }
  stereobench::FusionOutput Update(const stereobench::FusionInput&) override { return {}; }
};

const StereobenchParamSpec kParams[] = {
    stereobench::DoubleParam("gain", 0.5, 0, 1, "", "a parameter to validate"),
};

}  // namespace

STEREOBENCH_REGISTER_PLUGIN(ConfigTestFusion, "config_test_fusion", "1.0.0",
                            "test-only fusion plugin", kParams, SB_FLAG_NONE)
