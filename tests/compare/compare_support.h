// What the compare tests (compare_command_test, report_outputs_test, slurm_executor_test) share:
// the build tree, fresh output folders, whole files, and the tables of tables.csv.
#ifndef STEREOBENCH_TESTS_COMPARE_COMPARE_SUPPORT_H_
#define STEREOBENCH_TESTS_COMPARE_COMPARE_SUPPORT_H_

#include "tests/common/run_command.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace stereobench {
namespace compare_test {

// The build tree: $STEREOBENCH_BUILD_DIR, else the one these tests were built in.
inline std::string BuildDir() {
  const char* build = std::getenv("STEREOBENCH_BUILD_DIR");
  return build ? build : SB_BINARY_DIR;
}

// The whole file; empty when it cannot be read.
inline std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// An empty folder BuildDir()/tests/SUITE/NAME (removed and made again).
inline std::string FreshDir(const std::string& suite, const std::string& name) {
  const std::string dir = BuildDir() + "/tests/" + suite + "/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// `stereobench ARGS` run from the source tree with the build tree's synthetic cache, `env`
// (assignments "NAME=value ") before it; exit code and combined output.
inline ::stereobench::test::CommandResult Stereobench(const std::string& args,
                                                      const std::string& env = "") {
  return ::stereobench::test::RunCommand("cd " SB_SOURCE_DIR " && " + env +
                                         "STEREOBENCH_CACHE_DIR=" + BuildDir() +
                                         "/cache " STEREOBENCH_BINARY " " + args);
}

// 15 frames at 320x240 of the straight run: 0.56 m in 1.4 s.
constexpr const char* kSeq1 = "synthetic:straight?seed=1&frames=15&width=320&height=240";
constexpr const char* kSeq2 = "synthetic:straight?seed=2&frames=15&width=320&height=240";

// How often `what` occurs in `text` (overlapping occurrences counted).
inline size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// RFC 4180 fields (quoted fields with "" for a quote).
inline std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

// The rows of the table titled `title` in tables.csv (tables are separated by "# title").
inline std::vector<std::vector<std::string>> CsvTable(const std::string& csv,
                                                      const std::string& title) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream ss(csv);
  std::string line;
  bool in_table = false;
  while (std::getline(ss, line)) {
    if (line.rfind("# ", 0) == 0 && line.find("Units:") == std::string::npos) {
      in_table = line == "# " + title;
      continue;
    }
    if (in_table && !line.empty() && line[0] != '#') rows.push_back(SplitCsv(line));
  }
  return rows;
}

}  // namespace compare_test
}  // namespace stereobench

#endif  // STEREOBENCH_TESTS_COMPARE_COMPARE_SUPPORT_H_
