// `stereobench render|view|export RUN_DIR ...`: handed to the stereobench-viewer program that sits
// next to this one, so that the host itself never links VTK or PCL.
#include "commands.h"
#include "stereobench/error.h"

#include <cerrno>
#include <filesystem>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace stereobench {

namespace {

// stereobench-viewer next to this executable ("" when it cannot be located).
std::string ViewerPath() {
  char self[4096];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) return "";
  self[n] = '\0';
  return (std::filesystem::path(self).parent_path() / "stereobench-viewer").string();
}

}  // namespace

bool ExportRunMap(const std::string& run_dir) {
  const std::string viewer = ViewerPath();
  if (viewer.empty() || ::access(viewer.c_str(), X_OK) != 0) return false;
  const pid_t pid = ::fork();
  if (pid < 0) return false;
  if (pid == 0) {
    // The viewer reports its own errors; a failed export must not fail the run.
    ::execl(viewer.c_str(), viewer.c_str(), "export", run_dir.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

int CmdViewer(const std::string& subcommand, const Args& args) {
  const std::string viewer = ViewerPath();
  if (viewer.empty()) throw Error(ErrorCode::kInternal, "cannot locate the stereobench executable");
  if (::access(viewer.c_str(), X_OK) != 0) {
    throw Error(ErrorCode::kConfig, viewer +
                                        ": not found; the viewer is built when "
                                        "STEREOBENCH_BUILD_VIEWER=ON (needs VTK and PCL)");
  }
  std::vector<std::string> argv_strings = {viewer, subcommand};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  ::execv(viewer.c_str(), argv.data());
  throw Error(ErrorCode::kInternal, viewer + ": cannot execute");
}

}  // namespace stereobench
