// The layers table of docs/plugins.md, checked: every #include "..." of every source file is
// resolved to the file it names (next to the including file, from the source root, or from a
// folder's include/), and the top-level folder of that file must be one the including folder may
// depend on. Headers that are not in the tree (<opencv2/...>, the generated git_revision.h) are
// outside the check.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;

// What the files under `prefix` may include: the top-level folders allowed, and path prefixes
// (relative to the source root) that stay forbidden although their folder is allowed.
struct Rule {
  std::string prefix;
  std::set<std::string> allowed;
  std::vector<std::string> forbidden = {};
};

// docs/plugins.md, "Layers". The longest matching prefix applies.
const std::vector<Rule>& Rules() {
  static const std::vector<Rule> rules = {
      {"core/", {"core"}},
      {"datasets/", {"core", "datasets"}},
      {"reports/", {"core", "reports"}},
      {"viewer/", {"core", "viewer"}},
      // Plugins see the plugin API only, not the host's headers; sources may use datasets/.
      {"plugins/", {"core", "plugins"}, {"core/include/stereobench/host/", "core/src/"}},
      {"plugins/sources/",
       {"core", "plugins", "datasets"},
       {"core/include/stereobench/host/", "core/src/"}},
      // The programs: stereobench never includes the viewer (it does not link VTK or PCL);
      // stereobench-viewer (app/viewer/) does.
      {"app/", {"core", "datasets", "reports", "app"}},
      {"app/viewer/", {"core", "viewer", "app"}},
      {"tests/", {"core", "datasets", "reports", "viewer", "plugins", "app", "tests"}},
  };
  return rules;
}

// Folders without C++ sources of their own.
const std::set<std::string> kNoCode = {"build", "cmake", "docs", "pipelines", ".ci", ".git"};

bool IsSource(const fs::path& p) {
  const std::string ext = p.extension().string();
  return ext == ".cc" || ext == ".h" || ext == ".hpp" || ext == ".cpp";
}

std::string TopFolder(const std::string& relative) {
  return relative.substr(0, relative.find('/'));
}

struct Violation {
  std::string file;  // relative to the root
  int line;
  std::string include;
  std::string resolved;  // relative to the root
  std::string why;       // "core/ may not depend on reports"
};

// Every include of every source file under `root` that breaks Rules(), and in `unknown` the
// top-level folders holding sources that no rule covers.
std::vector<Violation> Check(const fs::path& root, std::set<std::string>* unknown) {
  std::vector<fs::path> include_roots = {root};
  for (const auto& top : fs::directory_iterator(root)) {
    if (top.is_directory() && fs::is_directory(top.path() / "include")) {
      include_roots.push_back(top.path() / "include");
    }
  }
  const std::regex include_line(R"(^\s*#\s*include\s*"([^"]+)\")");
  std::vector<Violation> violations;
  for (const auto& top : fs::directory_iterator(root)) {
    const std::string folder = top.path().filename().string();
    if (!top.is_directory() || kNoCode.count(folder) > 0) continue;
    // A build tree inside the checkout (build-sanitize/, build-fuzz/, any CMake binary dir)
    // holds generated files, not a layer.
    if (fs::exists(top.path() / "CMakeCache.txt")) continue;
    for (const auto& entry : fs::recursive_directory_iterator(top.path())) {
      if (!entry.is_regular_file() || !IsSource(entry.path())) continue;
      const std::string file = fs::relative(entry.path(), root).generic_string();
      const Rule* rule = nullptr;
      for (const Rule& r : Rules()) {
        if (file.rfind(r.prefix, 0) == 0 &&
            (rule == nullptr || r.prefix.size() > rule->prefix.size())) {
          rule = &r;
        }
      }
      if (rule == nullptr) {
        unknown->insert(folder);
        continue;
      }
      std::ifstream in(entry.path());
      std::string text;
      int line_number = 0;
      while (std::getline(in, text)) {
        ++line_number;
        std::smatch m;
        if (!std::regex_search(text, m, include_line)) continue;
        const std::string include = m[1];
        std::vector<fs::path> candidates = {entry.path().parent_path() / include};
        for (const fs::path& r : include_roots) candidates.push_back(r / include);
        std::string resolved;
        for (const fs::path& c : candidates) {
          std::error_code ec;
          if (fs::is_regular_file(c, ec)) {
            resolved =
                fs::relative(fs::weakly_canonical(c), fs::weakly_canonical(root)).generic_string();
            break;
          }
        }
        if (resolved.empty() || resolved.rfind("..", 0) == 0) continue;  // not in the tree
        std::string why;
        if (rule->allowed.count(TopFolder(resolved)) == 0) {
          why = rule->prefix + " may not depend on " + TopFolder(resolved);
        }
        for (const std::string& f : rule->forbidden) {
          if (why.empty() && resolved.rfind(f, 0) == 0) {
            why = rule->prefix + " may not include " + f;
          }
        }
        if (!why.empty()) violations.push_back({file, line_number, include, resolved, why});
      }
    }
  }
  std::sort(violations.begin(), violations.end(),
            [](const Violation& a, const Violation& b) { return a.file < b.file; });
  return violations;
}

std::string Describe(const std::vector<Violation>& violations) {
  std::string out;
  for (const Violation& v : violations) {
    out += v.file + ":" + std::to_string(v.line) + ": #include \"" + v.include + "\" (" +
           v.resolved + "): " + v.why + " (docs/plugins.md, Layers)\n";
  }
  return out;
}

TEST(Layers, NoFolderIncludesALayerItMayNotDependOn) {
  std::set<std::string> unknown;
  const std::vector<Violation> violations = Check(STEREOBENCH_SOURCE_DIR, &unknown);
  EXPECT_TRUE(violations.empty()) << Describe(violations);
  for (const std::string& folder : unknown) {
    ADD_FAILURE() << folder << "/ holds sources but has no row in the layers table (Rules() here "
                  << "and docs/plugins.md)";
  }
}

TEST(Layers, EveryFolderOfTheTableExists) {
  for (const Rule& r : Rules()) {
    EXPECT_TRUE(fs::is_directory(fs::path(STEREOBENCH_SOURCE_DIR) / r.prefix)) << r.prefix;
  }
}

// The check itself, on a small tree with a core file that includes reports and a plugin that
// includes a host header: both are reported, the allowed includes are not.
class LayersCheck : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::path(::testing::TempDir()) / ("sb_layers_" + std::to_string(::getpid()));
    fs::remove_all(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  void Write(const std::string& path, const std::string& text) {
    fs::create_directories((root_ / path).parent_path());
    std::ofstream(root_ / path) << text;
  }
  fs::path root_;
};

TEST_F(LayersCheck, FindsALowerLayerIncludingAHigherOne) {
  Write("core/include/stereobench/types.h", "");
  Write("core/include/stereobench/host/runner.h", "#include \"stereobench/types.h\"\n");
  Write("reports/include/stereobench/reports/table.h", "#include \"stereobench/types.h\"\n");
  Write("core/src/runner.cc",
        "#include \"stereobench/host/runner.h\"\n#include <vector>\n"
        "  #  include \"stereobench/reports/table.h\"\n");
  Write("plugins/fusion/x/x.cc", "#include \"stereobench/types.h\"\n");
  Write("plugins/fusion/y/y.cc", "#include \"stereobench/host/runner.h\"\n");
  Write("app/main.cc", "#include \"stereobench/reports/table.h\"\n");
  Write("mystery/a.cc", "");
  std::set<std::string> unknown;
  const std::vector<Violation> v = Check(root_, &unknown);
  ASSERT_EQ(v.size(), 2u) << Describe(v);
  EXPECT_EQ(v[0].file, "core/src/runner.cc");
  EXPECT_EQ(v[0].line, 3);
  EXPECT_EQ(v[0].resolved, "reports/include/stereobench/reports/table.h");
  EXPECT_EQ(v[0].why, "core/ may not depend on reports");
  EXPECT_EQ(v[1].file, "plugins/fusion/y/y.cc");
  EXPECT_EQ(v[1].why, "plugins/ may not include core/include/stereobench/host/");
  EXPECT_EQ(unknown, std::set<std::string>{"mystery"});
}

}  // namespace
