// Values of command-line flags, shared by the subcommands (see commands.h).
#include "commands.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace stereobench {

bool ParseIntegerFlag(const char* command, const std::string& flag, const std::string& text,
                      int64_t min_value, int64_t* out) {
  return ParseIntegerFlag(command, flag, text, min_value, std::numeric_limits<int64_t>::max(), out);
}

bool ParseIntegerFlag(const char* command, const std::string& flag, const std::string& text,
                      int64_t min_value, int64_t max_value, int64_t* out) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE || v < min_value || v > max_value) {
    if (max_value == std::numeric_limits<int64_t>::max()) {
      std::fprintf(stderr, "stereobench %s: %s: expected an integer >= %lld, got '%s'\n", command,
                   flag.c_str(), static_cast<long long>(min_value), text.c_str());
    } else {
      std::fprintf(stderr, "stereobench %s: %s: expected an integer in [%lld, %lld], got '%s'\n",
                   command, flag.c_str(), static_cast<long long>(min_value),
                   static_cast<long long>(max_value), text.c_str());
    }
    return false;
  }
  *out = v;
  return true;
}

bool ParseNumberFlag(const char* command, const std::string& flag, const std::string& text,
                     double min_value, double* out) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(v >= min_value) || !(v < 1e300)) {
    std::fprintf(stderr, "stereobench %s: %s: expected a number >= %g, got '%s'\n", command,
                 flag.c_str(), min_value, text.c_str());
    return false;
  }
  *out = v;
  return true;
}

bool ParseDetectThreadsFlag(const char* command, const std::string& flag, const std::string& text,
                            bool* right_detection_thread) {
  int64_t threads = 2;
  if (!ParseIntegerFlag(command, flag, text, 1, 2, &threads)) return false;
  *right_detection_thread = threads == 2;
  return true;
}

}  // namespace stereobench
