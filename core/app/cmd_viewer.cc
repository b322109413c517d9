// `stereobench render|view|export RUN_DIR ...`: handed to the stereobench-viewer program that sits
// next to this one, so that the host itself never links VTK or PCL.
#include "commands.h"
#include "stereobench/error.h"

#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

namespace stereobench {

int CmdViewer(const std::string& subcommand, const Args& args) {
  char self[4096];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) throw Error(ErrorCode::kInternal, "cannot locate the stereobench executable");
  self[n] = '\0';
  const std::string viewer =
      (std::filesystem::path(self).parent_path() / "stereobench-viewer").string();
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
