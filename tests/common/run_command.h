// For the tests that drive the `stereobench` program: runs a shell command and captures its
// stdout and stderr together, with its exit code.
#ifndef STEREOBENCH_TESTS_COMMON_RUN_COMMAND_H_
#define STEREOBENCH_TESTS_COMMON_RUN_COMMAND_H_

#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace stereobench {
namespace test {

struct CommandResult {
  int exit_code = -1;  // -1 when the command did not exit normally (or could not start)
  std::string output;  // stdout and stderr
};

// Runs `command` through /bin/sh with stderr redirected into stdout.
inline CommandResult RunCommand(const std::string& command) {
  CommandResult result;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0) result.output.append(buffer, n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace test
}  // namespace stereobench

#endif  // STEREOBENCH_TESTS_COMMON_RUN_COMMAND_H_
