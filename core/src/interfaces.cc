#include "stereobench/interfaces.h"

#include "stereobench/plugin.h"

namespace stereobench {

// Key function: anchors the vtable and type_info of the interfaces in the core library.
Plugin::~Plugin() = default;

const char* HostBuildFingerprint() { return STEREOBENCH_BUILD_FINGERPRINT; }

}  // namespace stereobench
