#include "stereobench/host/loader.h"

#include "stereobench/error.h"
#include "stereobench/plugin.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <dlfcn.h>
#include <filesystem>
#include <fstream>
#include <set>
#include <unistd.h>

namespace fs = std::filesystem;

namespace stereobench {

PluginCatalog::~PluginCatalog() = default;

std::vector<std::string> NeedsText(uint32_t flags) {
  static const std::pair<uint32_t, const char*> kNeeds[] = {
      {SB_FLAG_NEEDS_ODOMETRY, "wheel odometry"},
      {SB_FLAG_NEEDS_RIGHT_IMAGE, "a right image"},
      {SB_FLAG_NEEDS_RIGHT_FEATURES, "right-image features"},
      {SB_FLAG_NEEDS_DESCRIPTORS, "descriptors"},
      {SB_FLAG_NEEDS_TRACKS, "tracks"},
      {SB_FLAG_NEEDS_PRIOR_DEPTH, "a prior depth"},
  };
  std::vector<std::string> out;
  for (const auto& [flag, text] : kNeeds) {
    if (flags & flag) out.push_back(text);
  }
  return out;
}

std::string NeedsList(uint32_t flags) {
  std::string out;
  for (const std::string& n : NeedsText(flags)) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "nothing" : out;
}

const char* KindName(uint32_t kind) {
  switch (kind) {
    case SB_KIND_SOURCE:
      return "source";
    case SB_KIND_DETECTOR:
      return "detector";
    case SB_KIND_STEREO:
      return "stereo";
    case SB_KIND_TRACKER:
      return "tracker";
    case SB_KIND_ESTIMATOR:
      return "estimator";
    case SB_KIND_FUSION:
      return "fusion";
  }
  return "unknown";
}

uint32_t KindFromName(const std::string& name) {
  for (uint32_t k = SB_KIND_SOURCE; k <= SB_KIND_FUSION; ++k) {
    if (name == KindName(k)) return k;
  }
  return 0;
}

uint32_t ExpectedInterfaceVersion(uint32_t kind) {
  switch (kind) {
    case SB_KIND_SOURCE:
      return Source::kInterfaceVersion;
    case SB_KIND_DETECTOR:
      return Detector::kInterfaceVersion;
    case SB_KIND_STEREO:
      return StereoMatcher::kInterfaceVersion;
    case SB_KIND_TRACKER:
      return Tracker::kInterfaceVersion;
    case SB_KIND_ESTIMATOR:
      return Estimator::kInterfaceVersion;
    case SB_KIND_FUSION:
      return Fusion::kInterfaceVersion;
  }
  return 0;
}

PluginLibrary::PluginLibrary(std::string path, void* handle, const StereobenchPluginInfo* info)
    : path_(std::move(path)), handle_(handle), info_(info) {}

PluginLibrary::~PluginLibrary() {
  if (handle_ != nullptr) ::dlclose(handle_);
}

namespace {

[[noreturn]] void Refuse(const std::string& path, const std::string& what) {
  throw Error(ErrorCode::kPlugin, path + ": " + what);
}

bool LooksLikeElf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {0, 0, 0, 0};
  in.read(magic, 4);
  return in.gcount() == 4 && magic[0] == 0x7f && magic[1] == 'E' && magic[2] == 'L' &&
         magic[3] == 'F';
}

bool ValidIdentifier(const char* s) {
  if (s == nullptr || *s == '\0') return false;
  for (const char* c = s; *c; ++c) {
    if (!(std::islower(static_cast<unsigned char>(*c)) ||
          std::isdigit(static_cast<unsigned char>(*c)) || *c == '_')) {
      return false;
    }
  }
  return true;
}

// The parameter schema must be usable by the YAML loader: names unique snake_case identifiers,
// known types, defaults inside their own ranges and choices.
void CheckSchema(const std::string& path, const StereobenchPluginInfo& info) {
  if (info.num_params > 0 && info.params == nullptr) {
    Refuse(path, "declares " + std::to_string(info.num_params) + " parameters but no schema");
  }
  std::set<std::string> names;
  for (uint32_t i = 0; i < info.num_params; ++i) {
    const StereobenchParamSpec& p = info.params[i];
    const std::string where = "parameter #" + std::to_string(i + 1);
    if (!ValidIdentifier(p.name)) Refuse(path, where + ": name must be a snake_case identifier");
    if (p.name == std::string("plugin")) Refuse(path, "parameter name 'plugin' is reserved");
    if (!names.insert(p.name).second)
      Refuse(path, "parameter '" + std::string(p.name) + "' declared twice");
    if (p.type < SB_PARAM_BOOL || p.type > SB_PARAM_ENUM) {
      Refuse(path,
             "parameter '" + std::string(p.name) + "': unknown type " + std::to_string(p.type));
    }
    if (p.type == SB_PARAM_INT || p.type == SB_PARAM_DOUBLE) {
      if (p.default_number < p.min_value || p.default_number > p.max_value) {
        Refuse(path, "parameter '" + std::string(p.name) + "': default " + FormatDefault(p) +
                         " is outside its own range");
      }
    }
    if (p.type == SB_PARAM_ENUM) {
      ParamValue v;
      std::string expected;
      if (!ParseParamValue(p, p.default_text ? p.default_text : "", &v, &expected)) {
        Refuse(path, "parameter '" + std::string(p.name) + "': default is not " + expected);
      }
    }
  }
}

std::string ExecutableDir() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return "";
  buf[n] = '\0';
  return fs::path(buf).parent_path().string();
}

}  // namespace

// Under AddressSanitizer a plugin stays mapped after its last handle is closed: LeakSanitizer
// would otherwise report what an unloaded library's globals held as leaked, with frames in
// unmapped code it cannot name.
#if defined(__SANITIZE_ADDRESS__)
#define SB_INTERNAL_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SB_INTERNAL_ASAN 1
#endif
#endif
#ifdef SB_INTERNAL_ASAN
constexpr int kExtraDlopenFlags = RTLD_NODELETE;
#else
constexpr int kExtraDlopenFlags = 0;
#endif

std::shared_ptr<PluginLibrary> OpenPluginLibrary(const std::string& path) {
  if (!fs::exists(path)) Refuse(path, "no such file");
  if (!LooksLikeElf(path)) Refuse(path, "not a shared library (no ELF header)");
  ::dlerror();
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL | kExtraDlopenFlags);
  if (handle == nullptr) {
    const char* reason = ::dlerror();
    Refuse(path, std::string("cannot be loaded: ") + (reason ? reason : "unknown dlopen error"));
  }
  // From here on the handle is owned by a PluginLibrary so that every refusal closes it.
  auto entry =
      reinterpret_cast<StereobenchPluginEntryFn>(::dlsym(handle, STEREOBENCH_PLUGIN_ENTRY_NAME));
  if (entry == nullptr) {
    ::dlclose(handle);
    Refuse(path, std::string("no entry symbol '") + STEREOBENCH_PLUGIN_ENTRY_NAME +
                     "': not a stereobench plugin, or built for another ABI "
                     "(use STEREOBENCH_REGISTER_PLUGIN)");
  }
  const StereobenchPluginInfo* info = entry();
  auto library = std::make_shared<PluginLibrary>(path, handle, info);
  if (info == nullptr) Refuse(path, "entry point returned no plugin info");
  // Read only the two leading fields until the ABI is known to match.
  if (info->abi_version != STEREOBENCH_ABI_VERSION) {
    Refuse(path, "ABI version " + std::to_string(info->abi_version) + ", this host speaks " +
                     std::to_string(STEREOBENCH_ABI_VERSION) + ": rebuild the plugin");
  }
  if (info->struct_size != sizeof(StereobenchPluginInfo)) {
    Refuse(path, "plugin info is " + std::to_string(info->struct_size) +
                     " bytes, this host expects " + std::to_string(sizeof(StereobenchPluginInfo)) +
                     ": rebuild the plugin");
  }
  if (std::strcmp(KindName(info->kind), "unknown") == 0) {
    Refuse(path, "unknown plugin kind " + std::to_string(info->kind) +
                     ", expected one of source, detector, stereo, tracker, estimator, fusion");
  }
  if (!ValidIdentifier(info->name)) {
    Refuse(path, "plugin name must be a non-empty snake_case identifier");
  }
  const uint32_t expected = ExpectedInterfaceVersion(info->kind);
  if (info->interface_version != expected) {
    Refuse(path, std::string(KindName(info->kind)) + " plugin '" + info->name +
                     "' implements interface version " + std::to_string(info->interface_version) +
                     ", this host expects " + std::to_string(expected) + ": rebuild the plugin");
  }
  const char* fingerprint = info->build_fingerprint ? info->build_fingerprint : "";
  if (std::strcmp(fingerprint, HostBuildFingerprint()) != 0) {
    Refuse(path, std::string("build fingerprint '") + fingerprint +
                     "', this host was built with '" + HostBuildFingerprint() +
                     "': rebuild the plugin with the same toolchain");
  }
  if (info->create == nullptr || info->destroy == nullptr) {
    Refuse(path, "plugin info lacks create/destroy functions");
  }
  CheckSchema(path, *info);
  return library;
}

std::vector<std::string> PluginRegistry::DefaultSearchPath(
    const std::vector<std::string>& extra_dirs) {
  std::vector<std::string> dirs = extra_dirs;
  if (const char* env = std::getenv("STEREOBENCH_PLUGIN_PATH")) {
    std::string item;
    for (const char* c = env;; ++c) {
      if (*c == ':' || *c == '\0') {
        if (!item.empty()) dirs.push_back(item);
        item.clear();
        if (*c == '\0') break;
      } else {
        item += *c;
      }
    }
  }
  const std::string exe_dir = ExecutableDir();
  if (!exe_dir.empty()) {
    // build/bin/stereobench -> build/lib/stereobench/plugins; tests live in build/tests/bin.
    for (const char* rel : {"../lib/stereobench/plugins", "../../lib/stereobench/plugins"}) {
      const fs::path p = fs::path(exe_dir) / rel;
      if (fs::is_directory(p)) {
        dirs.push_back(fs::weakly_canonical(p).string());
        break;
      }
    }
  }
  dirs.push_back(STEREOBENCH_PLUGIN_INSTALL_DIR);
  return dirs;
}

void PluginRegistry::Scan(const std::vector<std::string>& dirs) {
  std::set<std::string> seen_dirs;
  for (const std::string& dir : dirs) {
    std::error_code ec;
    const std::string canonical = fs::weakly_canonical(dir, ec).string();
    if (!seen_dirs.insert(ec ? dir : canonical).second) continue;
    searched_dirs_.push_back(dir);
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<std::string> files;
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("lib", 0) == 0 && e.path().extension() == ".so") {
        files.push_back(e.path().string());
      }
    }
    std::sort(files.begin(), files.end());
    for (const std::string& f : files) Add(f);
  }
}

bool PluginRegistry::Add(const std::string& path) {
  std::shared_ptr<PluginLibrary> lib;
  try {
    lib = OpenPluginLibrary(path);
  } catch (const Error& e) {
    refusals_.push_back(e.what());
    return false;
  }
  const auto key = std::make_pair(lib->info().kind, std::string(lib->info().name));
  auto it = plugins_.find(key);
  if (it != plugins_.end()) {
    // The same file reached twice through two search-path entries is not a conflict.
    std::error_code ec;
    if (fs::equivalent(it->second->path(), path, ec)) return true;
    refusals_.push_back(path + ": " + KindName(key.first) + " plugin '" + key.second +
                        "' is already provided by " + it->second->path() +
                        ": two plugins with the same name; remove one");
    return false;
  }
  plugins_.emplace(key, std::move(lib));
  return true;
}

const StereobenchPluginInfo* PluginRegistry::Find(uint32_t kind, const std::string& name) const {
  auto it = plugins_.find(std::make_pair(kind, name));
  return it == plugins_.end() ? nullptr : &it->second->info();
}

std::vector<const StereobenchPluginInfo*> PluginRegistry::OfKind(uint32_t kind) const {
  std::vector<const StereobenchPluginInfo*> out;
  for (const auto& [key, lib] : plugins_) {
    if (key.first == kind) out.push_back(&lib->info());
  }
  return out;  // std::map order: sorted by name within a kind
}

std::shared_ptr<PluginLibrary> PluginRegistry::Library(uint32_t kind,
                                                       const std::string& name) const {
  auto it = plugins_.find(std::make_pair(kind, name));
  return it == plugins_.end() ? nullptr : it->second;
}

std::shared_ptr<PluginLibrary> PluginRegistry::LibraryOrThrow(uint32_t kind,
                                                              const std::string& name) const {
  std::shared_ptr<PluginLibrary> lib = Library(kind, name);
  if (lib == nullptr) {
    throw Error(ErrorCode::kPlugin, std::string("no ") + KindName(kind) + " plugin named '" + name +
                                        "'; installed: " + ListNames(*this, kind));
  }
  return lib;
}

ParamValues PluginRegistry::WithDefaults(const StereobenchPluginInfo& info,
                                         const ParamValues& params) {
  ParamValues values = ParamValues::Defaults(info.params, info.num_params);
  for (const auto& [name, value] : params.values()) values.Set(name, value);
  return values;
}

void* PluginRegistry::CreateRaw(const PluginLibrary& lib, const ParamValues& params,
                                const HostServices& host) {
  const ParamValues full = WithDefaults(lib.info(), params);
  char error[1024] = {0};
  void* object = lib.info().create(&host, &full, error, sizeof(error));
  if (object == nullptr) {
    throw Error(ErrorCode::kPlugin,
                std::string(KindName(lib.info().kind)) + " plugin '" + lib.info().name + "' (" +
                    lib.path() + ") failed to start: " + (error[0] ? error : "no reason given"));
  }
  return object;
}

std::string ListNames(const PluginCatalog& catalog, uint32_t kind) {
  std::string out;
  for (const StereobenchPluginInfo* info : catalog.OfKind(kind)) {
    out += (out.empty() ? "" : ", ") + std::string(info->name);
  }
  return out.empty() ? "none" : out;
}

}  // namespace stereobench
