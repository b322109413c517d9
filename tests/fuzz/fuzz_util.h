// Helpers shared by the libFuzzer targets: splitting one input into several files, a private
// scratch directory per fuzzing process, and host services that log nothing.
#ifndef STEREOBENCH_TESTS_FUZZ_FUZZ_UTIL_H_
#define STEREOBENCH_TESTS_FUZZ_FUZZ_UTIL_H_

#include "stereobench/host_services.h"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

namespace stereobench {
namespace fuzz {

// Separates the files of one multi-file input (a line of its own; seeds and the dictionary use
// it). Chosen so that it is no YAML, CSV or KITTI token.
constexpr char kSectionSeparator[] = "\n@@@@\n";

// The sections of `data` split at kSectionSeparator; always `count` entries (missing ones are
// empty, the rest after the last separator belongs to the last one) and `present` tells how
// many were in the input, so that a target can leave a file out.
inline std::vector<std::string> SplitSections(const uint8_t* data, size_t size, size_t count,
                                              size_t* present) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string sep = kSectionSeparator;
  std::vector<std::string> out;
  size_t pos = 0;
  while (out.size() + 1 < count) {
    const size_t end = text.find(sep, pos);
    if (end == std::string::npos) break;
    out.push_back(text.substr(pos, end - pos));
    pos = end + sep.size();
  }
  out.push_back(text.substr(pos));
  *present = out.size();
  out.resize(count);
  return out;
}

// A directory of this process's own under $STEREOBENCH_FUZZ_SCRATCH (.ci/fuzz.sh sets it), else
// /dev/shm when writable (the targets write files every iteration), else $TMPDIR or /tmp; removed
// at exit. CI never writes into the repository.
inline const std::string& ScratchDir() {
  // On the heap and never freed, so that it outlives the atexit handler that removes the folder.
  static const std::string* dir = [] {
    namespace fs = std::filesystem;
    const char* scratch = std::getenv("STEREOBENCH_FUZZ_SCRATCH");
    std::string base = scratch && *scratch ? scratch : "/dev/shm";
    if (access(base.c_str(), W_OK) != 0) {
      const char* tmp = std::getenv("TMPDIR");
      base = tmp && *tmp ? tmp : "/tmp";
    }
    const std::string* d = new std::string(base + "/stereobench-fuzz-" + std::to_string(getpid()));
    fs::remove_all(*d);
    fs::create_directories(*d);
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(ScratchDir(), ec);
    });
    return d;
  }();
  return *dir;
}

// Writes `text` to `path` (creating its folder); aborts when that fails: a broken harness must
// not look like a clean run.
inline void WriteFile(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fclose(f) != 0) {
    std::perror(path.c_str());
    std::abort();
  }
}

// With STEREOBENCH_FUZZ_VERBOSE=1 in the environment, prints `what` (the error a rejected input
// got): to see how deep the seeds reach.
inline void Rejected(const char* what) {
  static const bool verbose = std::getenv("STEREOBENCH_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "rejected: %s\n", what);
}

// Host services whose logger drops everything (plugins warn about every skipped frame).
class NullLogger : public Logger {
 public:
  void Log(LogLevel, const std::string&) override {}
};

inline const HostServices& QuietHostServices() {
  static NullLogger logger;
  static const HostServices host = {&logger, &SteadyNowNs};
  return host;
}

// Asserts a property of the code under test; a violation is a finding (libFuzzer saves the
// input as a crash).
#define SB_FUZZ_CHECK(cond)                                                                   \
  do {                                                                                        \
    if (!(cond)) {                                                                            \
      std::fprintf(stderr, "%s:%d: fuzz property violated: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                           \
    }                                                                                         \
  } while (0)

}  // namespace fuzz
}  // namespace stereobench

#endif  // STEREOBENCH_TESTS_FUZZ_FUZZ_UTIL_H_
