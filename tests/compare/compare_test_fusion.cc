// A fusion plugin built only for the compare tests: it keeps the robot at the start and, at a
// chosen frame, crashes (SIGSEGV, abort), throws or hangs, so that the sweep's crash isolation and
// timeouts can be tested on a real `stereobench run` child.
#include "stereobench/plugin.h"

#include <csignal>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace {

class CompareTestFusion : public stereobench::Fusion {
 public:
  CompareTestFusion(const stereobench::ParamValues& params, const stereobench::HostServices&)
      : fail_(params.GetString("fail")), at_frame_(params.GetInt("at_frame")) {}

  stereobench::FusionOutput Update(const stereobench::FusionInput&) override {
    if (frame_++ == at_frame_) {
      if (fail_ == "segv") std::raise(SIGSEGV);
      if (fail_ == "abort") std::raise(SIGABRT);
      if (fail_ == "throw") throw std::runtime_error("thrown on purpose");
      if (fail_ == "sleep") {
        for (int i = 0; i < 600; ++i) ::sleep(1);  // far past any test's --run-timeout
      }
    }
    return {};
  }

 private:
  std::string fail_;
  int64_t at_frame_;
  int64_t frame_ = 0;
};

const StereobenchParamSpec kParams[] = {
    stereobench::EnumParam("fail", "none", "none,segv,abort,throw,sleep",
                           "what happens at at_frame"),
    stereobench::IntParam("at_frame", 3, 0, 1000000, "", "0-based frame at which it fails"),
};

}  // namespace

STEREOBENCH_REGISTER_PLUGIN(CompareTestFusion, "compare_test_fusion", "1.0.0",
                            "test-only fusion plugin that crashes or hangs", kParams, SB_FLAG_NONE)
