// A plugin whose info struct is written by hand, to produce infos the registration macro never
// would. SB_TEST_ABI, SB_TEST_KIND and SB_TEST_INTERFACE override the respective fields;
// SB_TEST_ABI1_LAYOUT gives the struct size an ABI 1 plugin has (its info ends before
// `validate`).
#include "stereobench/plugin.h"

#ifndef SB_TEST_ABI
#define SB_TEST_ABI STEREOBENCH_ABI_VERSION
#endif
#ifndef SB_TEST_KIND
#define SB_TEST_KIND SB_KIND_DETECTOR
#endif
#ifndef SB_TEST_INTERFACE
#define SB_TEST_INTERFACE 1
#endif

#include <cstddef>

namespace {
void* Create(const void*, const void*, char*, size_t) { return nullptr; }
void Destroy(void*) {}
}  // namespace

extern "C" __attribute__((visibility("default"))) const StereobenchPluginInfo*
stereobench_plugin_v1(void) {
  static const StereobenchPluginInfo info = {
#ifdef SB_TEST_ABI1_LAYOUT
      static_cast<uint32_t>(offsetof(StereobenchPluginInfo, validate)),
#else
      static_cast<uint32_t>(sizeof(StereobenchPluginInfo)),
#endif
      SB_TEST_ABI,
      SB_TEST_KIND,
      SB_TEST_INTERFACE,
      0,
      "test_raw",
      "0.0.1",
      "hand-written info",
      STEREOBENCH_BUILD_FINGERPRINT,
      nullptr,
      0,
      &Create,
      &Destroy,
      nullptr,  // validate (ABI 2; outside the struct size with SB_TEST_ABI1_LAYOUT)
  };
  return &info;
}
