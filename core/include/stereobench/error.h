// The project's exception. Library code throws stereobench::Error (never exits or aborts); the
// command line turns it into one message and an exit code.
#ifndef STEREOBENCH_ERROR_H_
#define STEREOBENCH_ERROR_H_

#include <stdexcept>
#include <string>

namespace stereobench {

enum class ErrorCode : int {
  kConfig = 2,    // bad pipeline, experiment or option: exit code 2
  kInput = 3,     // bad dataset or input file
  kPlugin = 4,    // a plugin could not be loaded, created, or failed while running
  kIo = 5,        // a file could not be written
  kInternal = 6,  // a broken invariant (a bug)
  kTimeout = 7,   // a frame ran past `stereobench run --frame-timeout` (the command stops)
};

class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ErrorCode code() const { return code_; }
  int exit_code() const { return static_cast<int>(code_); }

 private:
  ErrorCode code_;
};

// Invariant checks (not input checks): throws kInternal with file:line.
#define SB_CHECK(cond)                                                                        \
  do {                                                                                        \
    if (!(cond))                                                                              \
      throw ::stereobench::Error(                                                             \
          ::stereobench::ErrorCode::kInternal,                                                \
          std::string(__FILE__) + ":" + std::to_string(__LINE__) + ": check failed: " #cond); \
  } while (0)

}  // namespace stereobench

#endif  // STEREOBENCH_ERROR_H_
