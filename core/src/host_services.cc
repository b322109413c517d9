#include "stereobench/host_services.h"

#include <chrono>
#include <cstdio>

namespace stereobench {

Logger::~Logger() = default;

void StderrLogger::Log(LogLevel level, const std::string& message) {
  if (level < min_level_) return;
  static const char* const kNames[] = {"debug", "info", "warning", "error"};
  std::fprintf(stderr, "[%s] %s\n", kNames[static_cast<int>(level)], message.c_str());
}

int64_t SteadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

const HostServices& DefaultHostServices() {
  static StderrLogger logger;
  static const HostServices services{&logger, &SteadyNowNs};
  return services;
}

}  // namespace stereobench
