// `stereobench render|view|export RUN_DIR ...`: handed to the stereobench-viewer program that sits
// next to this one, so that the host itself never links VTK or PCL.
#include "commands.h"
#include "stereobench/error.h"
#include "viewer_usage.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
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
  const std::string map = run_dir + "/map.ply";
  // The viewer's stderr comes back through a pipe: its last line is the error of a failed export.
  int err[2];
  if (::pipe2(err, O_CLOEXEC) != 0) {
    throw Error(ErrorCode::kIo, map + ": cannot export the map: pipe: " + std::strerror(errno));
  }
  std::vector<std::string> argv_strings = {viewer, "export", run_dir};
  std::vector<char*> argv;
  for (std::string& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(err[1], 2);
    ::execv(viewer.c_str(), argv.data());
    ::_exit(127);
  }
  const int fork_errno = errno;
  ::close(err[1]);
  std::string messages;
  if (pid > 0) {
    char buf[4096];
    for (;;) {
      const ssize_t n = ::read(err[0], buf, sizeof(buf));
      if (n > 0) {
        messages.append(buf, static_cast<size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        break;
      }
    }
  }
  ::close(err[0]);
  if (pid < 0) {
    throw Error(ErrorCode::kIo,
                map + ": cannot export the map: fork: " + std::strerror(fork_errno));
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  // "stereobench-viewer export: DIR/map.ply: cannot write PLY: File too large": the last line
  // becomes this command's one error; what came before it (warnings) is passed on.
  while (!messages.empty() && (messages.back() == '\n' || messages.back() == ' ')) {
    messages.pop_back();
  }
  std::string passed_on = messages, last;
  if (!ok) {
    const size_t newline = messages.rfind('\n');
    passed_on = newline == std::string::npos ? "" : messages.substr(0, newline);
    last = newline == std::string::npos ? messages : messages.substr(newline + 1);
  }
  if (!passed_on.empty()) std::fprintf(stderr, "%s\n", passed_on.c_str());
  if (ok) return true;
  const std::string prefix = "stereobench-viewer export: ";
  if (last.rfind(prefix, 0) == 0) last = last.substr(prefix.size());
  if (last.empty()) {
    last = map + ": not written: " + viewer + " export " +
           (WIFSIGNALED(status) ? "was killed by signal " + std::to_string(WTERMSIG(status))
                                : "exited with " + std::to_string(WEXITSTATUS(status)));
  }
  throw Error(ErrorCode::kIo, last);
}

int CmdViewer(const std::string& subcommand, const Args& args) {
  // The usage comes from here, so that --help answers where the viewer is not built; the
  // viewer parses everything else.
  for (const std::string& a : args) {
    if (a == "--help" || a == "-h") {
      std::printf("%s%s", ViewerCommandUsage(subcommand), kRunDirNote);
      return 0;
    }
  }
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
