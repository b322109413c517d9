// A fusion plugin built only for the compare tests: it keeps the robot at the start and, at a
// chosen frame, crashes (SIGSEGV, abort), throws, hangs, waits for a file to appear or allocates
// (and touches) a block of memory, so that the sweep's crash isolation, timeouts, cancellation and
// memory limits can be tested on a real `stereobench run` child.
#include "stereobench/plugin.h"

#include <csignal>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

namespace {

class CompareTestFusion : public stereobench::Fusion {
 public:
  CompareTestFusion(const stereobench::ParamValues& params, const stereobench::HostServices&)
      : fail_(params.GetString("fail")),
        at_frame_(params.GetInt("at_frame")),
        file_(params.GetString("file")),
        mb_(params.GetInt("mb")) {}

  stereobench::FusionOutput Update(const stereobench::FusionInput&) override {
    if (frame_++ == at_frame_) {
      if (fail_ == "segv") std::raise(SIGSEGV);
      if (fail_ == "abort") std::raise(SIGABRT);
      if (fail_ == "throw") throw std::runtime_error("thrown on purpose");
      if (fail_ == "sleep") {
        for (int i = 0; i < 600; ++i) ::sleep(1);  // far past any test's --run-timeout
      }
      if (fail_ == "wait_for_file") {
        struct stat st {};
        for (int i = 0; i < 6000 && ::stat(file_.c_str(), &st) != 0; ++i) ::usleep(100000);
      }
      if (fail_ == "alloc") {
        // Touched page by page, so that it counts as resident (what a memory cgroup limits),
        // and held a while, so that a limit enforced by polling sees it too.
        const size_t bytes = static_cast<size_t>(mb_) << 20;
        block_.reset(new char[bytes]);
        for (size_t i = 0; i < bytes; i += 4096) block_[i] = 1;
        ::sleep(5);
      }
    }
    return {};
  }

 private:
  std::string fail_;
  int64_t at_frame_;
  std::string file_;
  int64_t mb_;
  std::unique_ptr<char[]> block_;
  int64_t frame_ = 0;
};

const StereobenchParamSpec kParams[] = {
    stereobench::EnumParam("fail", "none", "none,segv,abort,throw,sleep,wait_for_file,alloc",
                           "what happens at at_frame"),
    stereobench::IntParam("at_frame", 3, 0, 1000000, "", "0-based frame at which it fails"),
    stereobench::StringParam("file", "", "wait_for_file: the file it waits for (60 s at most)"),
    stereobench::IntParam("mb", 64, 1, 1 << 20, "MB", "alloc: megabytes allocated and touched"),
};

}  // namespace

STEREOBENCH_REGISTER_PLUGIN(CompareTestFusion, "compare_test_fusion", "1.0.0",
                            "test-only fusion plugin that crashes or hangs", kParams, SB_FLAG_NONE)
