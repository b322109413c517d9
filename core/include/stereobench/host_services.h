// Services the host hands to every plugin at creation.
#ifndef STEREOBENCH_HOST_SERVICES_H_
#define STEREOBENCH_HOST_SERVICES_H_

#include <cstdint>
#include <string>

namespace stereobench {

enum class LogLevel : int { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3 };

class Logger {
 public:
  virtual ~Logger();
  virtual void Log(LogLevel level, const std::string& message) = 0;
};

// A logger that writes "[level] message" lines to stderr, dropping those below `min_level`.
class StderrLogger : public Logger {
 public:
  explicit StderrLogger(LogLevel min_level = LogLevel::kInfo) : min_level_(min_level) {}
  void Log(LogLevel level, const std::string& message) override;

 private:
  LogLevel min_level_;
};

struct HostServices {
  Logger* logger = nullptr;  // never null when handed to a plugin
  // Monotonic clock in nanoseconds; plugins use it instead of their own so that tests can fake it.
  int64_t (*now_ns)() = nullptr;

  void Info(const std::string& m) const { logger->Log(LogLevel::kInfo, m); }
  void Warn(const std::string& m) const { logger->Log(LogLevel::kWarning, m); }
  void Debug(const std::string& m) const { logger->Log(LogLevel::kDebug, m); }
};

// The default services: a StderrLogger at kInfo and the steady clock.
const HostServices& DefaultHostServices();
int64_t SteadyNowNs();

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_SERVICES_H_
