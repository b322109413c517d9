// Drives a source plugin compiled into the fuzz target (its .cc is part of the target, so the
// plugin's STEREOBENCH_REGISTER_PLUGIN entry point is linked in): creates it through its C
// entry point like the loader does, opens a location and reads every frame.
#ifndef STEREOBENCH_TESTS_FUZZ_SOURCE_FUZZ_H_
#define STEREOBENCH_TESTS_FUZZ_SOURCE_FUZZ_H_

#include "fuzz_util.h"
#include "stereobench/error.h"
#include "stereobench/host/loader.h"
#include "stereobench/interfaces.h"
#include "stereobench/plugin_abi.h"

#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" const StereobenchPluginInfo* stereobench_plugin_v1(void);

namespace stereobench {
namespace fuzz {

// Opens `location` with the linked-in source plugin and `params` (over its defaults), then reads
// it to the end. Errors (stereobench::Error) are the expected outcome of bad input; anything
// else escaping is a finding.
inline void OpenAndRead(const ParamValues& params, const std::string& location) {
  const StereobenchPluginInfo* info = stereobench_plugin_v1();
  const ParamValues all = PluginRegistry::WithDefaults(*info, params);
  char error[512] = "";
  void* object = info->create(&QuietHostServices(), &all, error, sizeof(error));
  if (object == nullptr) {
    std::fprintf(stderr, "cannot create the source plugin: %s\n", error);
    std::abort();
  }
  Source* source = static_cast<Source*>(static_cast<Plugin*>(object));
  try {
    source->Open(location);
    const SequenceInfo& seq = source->Info();
    SB_FUZZ_CHECK(seq.calibration.rectified.fx > 0 && seq.calibration.rectified.baseline_m > 0);
    SourceFrame frame;
    int64_t frames = 0;
    while (source->Next(&frame)) {
      SB_FUZZ_CHECK(frame.frame.index == frames);
      SB_FUZZ_CHECK(!frame.frame.left.empty() &&
                    frame.frame.left.size() == frame.frame.right.size());
      ++frames;
    }
    SB_FUZZ_CHECK(frames <= seq.num_frames);
    Rejected(("accepted, " + std::to_string(frames) + " frames").c_str());
  } catch (const Error& e) {
    Rejected(e.what());
  }
  info->destroy(object);
}

}  // namespace fuzz
}  // namespace stereobench

#endif  // STEREOBENCH_TESTS_FUZZ_SOURCE_FUZZ_H_
