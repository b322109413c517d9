// Internal to the core library: how the runner calls into a plugin (the guard that turns a
// plugin's exception into a stereobench::Error naming the stage, plugin and frame) and the
// per-stage clock.
#ifndef STEREOBENCH_CORE_SRC_PLUGIN_CALL_H_
#define STEREOBENCH_CORE_SRC_PLUGIN_CALL_H_

#include "stereobench/error.h"
#include "stereobench/host_services.h"

#include <cstdint>
#include <exception>
#include <string>

namespace stereobench {
namespace internal {

inline double MsSince(int64_t start_ns) { return (SteadyNowNs() - start_ns) * 1e-6; }

// " at frame N", or " before the first frame" for calls made while the run starts (the source's
// Open, frame -1).
inline std::string AtFrame(int64_t frame) {
  return frame < 0 ? std::string(" before the first frame") : " at frame " + std::to_string(frame);
}

// Runs one plugin call. A stereobench::Error of code kInput (the plugin reports bad data) or
// kConfig (a bad parameter or location) keeps its code, with the stage, plugin and frame put
// before its message, so that the command exits 3 or 2 as for the host's own checks. Any other
// exception becomes Error(kPlugin) naming the stage, plugin and frame, so a failing plugin stops
// the run with a clear message instead of taking the host down.
template <class F>
auto Guarded(const char* stage, const std::string& plugin, int64_t frame, F&& call)
    -> decltype(call()) {
  const auto failed = [&](const std::string& what) {
    return Error(ErrorCode::kPlugin, std::string(stage) + " plugin '" + plugin + "' failed" +
                                         AtFrame(frame) + ": " + what);
  };
  try {
    return call();
  } catch (const Error& e) {
    if (e.code() != ErrorCode::kInput && e.code() != ErrorCode::kConfig) throw failed(e.what());
    throw Error(e.code(),
                std::string(stage) + " plugin '" + plugin + "'" + AtFrame(frame) + ": " + e.what());
  } catch (const std::exception& e) {
    throw failed(e.what());
  } catch (...) {
    throw failed("non-standard exception");
  }
}

}  // namespace internal
}  // namespace stereobench

#endif  // STEREOBENCH_CORE_SRC_PLUGIN_CALL_H_
