// Values of command-line flags, shared by the subcommands (see commands.h).
#include "commands.h"
#include "stereobench/error.h"
#include "stereobench/host/run_outputs.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>

namespace stereobench {
namespace {

namespace fs = std::filesystem;

// The absolute path with links, "." and ".." resolved as far as it exists.
fs::path Canonical(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::absolute(path, ec);
  if (ec) p = path;
  fs::path c = fs::weakly_canonical(p, ec);
  if (ec) c = p.lexically_normal();
  // "D/" ends with an empty element where it does not exist.
  if (c.has_parent_path() && c.filename().empty()) c = c.parent_path();
  return c;
}

// `inner` is `outer` or lies inside it (whole path elements: /a/bc is not inside /a/b).
bool IsWithin(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

// The names in `dir`, sorted (a folder's name ends with '/'); empty when it cannot be listed.
std::vector<std::string> Entries(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code type_ec;
    names.push_back(it->path().filename().string() + (it->is_directory(type_ec) ? "/" : ""));
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

void RefuseOutputOverlappingInputs(const std::string& out_flag, const std::string& out_dir,
                                   const std::vector<InputLocation>& inputs) {
  const fs::path out = Canonical(out_dir);
  for (const InputLocation& input : inputs) {
    const fs::path in = Canonical(input.path);
    const char* relation = nullptr;
    if (out == in) {
      relation = "is the folder of";
    } else if (IsWithin(in, out)) {
      relation = "contains the folder of";
    } else if (IsWithin(out, in)) {
      relation = "lies inside the folder of";
    } else {
      continue;
    }
    // The resolved path too where it reads differently.
    const auto named = [](const std::string& given, const fs::path& resolved) {
      return given + (resolved.string() == given ? "" : " (" + resolved.string() + ")");
    };
    throw Error(ErrorCode::kConfig,
                out_flag + " " + named(out_dir, out) + " " + relation + " " + input.what +
                    (in.string() == input.path ? "" : " (" + in.string() + ")") +
                    "; choose an output folder that is neither it, nor inside it, nor around it");
  }
}

void RefuseForeignOutputFolder(const std::string& out_flag, const std::string& out_dir,
                               const std::string& own_file, const std::string& advice) {
  std::error_code ec;
  // A missing folder is created; a path that is not a folder is refused when it is created.
  if (!fs::is_directory(out_dir, ec)) return;
  if (fs::is_regular_file(fs::path(out_dir) / "manifest.yaml", ec)) return;
  const fs::path own = own_file.empty() ? fs::path() : Canonical(own_file);
  for (const std::string& name : Entries(out_dir)) {
    if (name.back() != '/' && IsRunFolderFile(name)) continue;
    if (!own.empty() && Canonical((fs::path(out_dir) / name).string()) == own) continue;
    throw Error(ErrorCode::kConfig, out_flag + " " + out_dir +
                                        ": not empty and not a run folder: it holds '" + name +
                                        "', which is not a file a run writes, and no "
                                        "manifest.yaml; " +
                                        advice);
  }
}

void RefuseNonEmptyFolder(const std::string& flag, const std::string& dir,
                          const std::string& advice) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  const std::vector<std::string> names = Entries(dir);
  if (names.empty()) return;
  throw Error(ErrorCode::kConfig,
              flag + " " + dir + ": not empty: it holds '" + names.front() + "'; " + advice);
}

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
