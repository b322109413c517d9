// Finding, checking and instantiating plugin shared libraries.
#ifndef STEREOBENCH_HOST_LOADER_H_
#define STEREOBENCH_HOST_LOADER_H_

#include "stereobench/host/catalog.h"
#include "stereobench/host_services.h"
#include "stereobench/interfaces.h"
#include "stereobench/params.h"
#include "stereobench/plugin_abi.h"

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace stereobench {

// An open plugin library. Closed (dlclose) when the last reference goes away; every instance
// holds a reference, so a library is never closed under a live object.
class PluginLibrary {
 public:
  PluginLibrary(std::string path, void* handle, const StereobenchPluginInfo* info);
  ~PluginLibrary();
  PluginLibrary(const PluginLibrary&) = delete;
  PluginLibrary& operator=(const PluginLibrary&) = delete;

  const std::string& path() const { return path_; }
  // The plugin's info in this host's layout: an older ABI's info (shorter) with the fields it
  // lacks zero (StereobenchPluginInfo::validate NULL). Its strings and functions are the
  // library's.
  const StereobenchPluginInfo& info() const { return *info_; }

 private:
  friend std::shared_ptr<PluginLibrary> OpenPluginLibrary(const std::string& path);
  // Copies the first `size` bytes of the plugin's info (checked to be its ABI's layout) into
  // this host's layout.
  void KeepInfo(size_t size);

  std::string path_;
  void* handle_;
  const StereobenchPluginInfo* info_;
  StereobenchPluginInfo info_copy_{};
};

// The problems the plugin's own check (StereobenchPluginInfo::validate) finds in `params` (every
// declared parameter set, as PluginRegistry::WithDefaults gives); none when it has no check (an
// ABI 1 plugin, or one without a static Validate).
std::vector<ParamProblem> ValidateParams(const StereobenchPluginInfo& info,
                                         const ParamValues& params);

// A live plugin object of interface T together with the library that made it.
template <class T>
class PluginInstance {
 public:
  PluginInstance() = default;
  PluginInstance(std::shared_ptr<PluginLibrary> library, T* object)
      : library_(std::move(library)),
        object_(object, [lib = library_](T* p) { lib->info().destroy(static_cast<Plugin*>(p)); }) {}

  T* get() const { return object_.get(); }
  T* operator->() const { return object_.get(); }
  explicit operator bool() const { return object_ != nullptr; }
  const PluginLibrary& library() const { return *library_; }
  const char* name() const { return library_->info().name; }

 private:
  std::shared_ptr<PluginLibrary> library_;
  std::shared_ptr<T> object_;  // declared after library_: destroyed first
};

// Opens one file and checks it. Before dlopen (which runs the library's constructors) its ELF
// headers are read: an ELF64 shared object for this machine whose dynamic symbol table defines
// the entry function, else it is refused unopened. Throws Error(kPlugin) naming the file and what
// was expected and found: not a shared library (not ELF, 32-bit, another machine, malformed), no
// entry symbol, not loadable (unresolved symbol), ABI version (STEREOBENCH_ABI_VERSION_MIN to
// STEREOBENCH_ABI_VERSION), struct size (that ABI's), kind, interface
// version, build fingerprint, malformed parameter schema.
std::shared_ptr<PluginLibrary> OpenPluginLibrary(const std::string& path);

// The interface version this host expects for a kind.
uint32_t ExpectedInterfaceVersion(uint32_t kind);

class PluginRegistry : public PluginCatalog {
 public:
  // The search path, in order: `extra_dirs` (--plugin-path, made absolute against the current
  // folder once, here), the directories in STEREOBENCH_PLUGIN_PATH (colon-separated, absolute:
  // a relative entry throws Error(kConfig) naming it), the build tree's plugin folder next to
  // the running executable, and the installed plugin folder.
  static std::vector<std::string> DefaultSearchPath(const std::vector<std::string>& extra_dirs);

  // Loads every lib*.so in `dirs` (not recursively). A file that fails the checks is recorded as
  // refused and the scan goes on; so is a second plugin with a name already taken for its kind.
  void Scan(const std::vector<std::string>& dirs);
  // Loads one file; returns false and records the refusal when it fails.
  bool Add(const std::string& path);

  const StereobenchPluginInfo* Find(uint32_t kind, const std::string& name) const override;
  std::vector<const StereobenchPluginInfo*> OfKind(uint32_t kind) const override;
  std::shared_ptr<PluginLibrary> Library(uint32_t kind, const std::string& name) const;

  // "FILE: reason" for each file that was refused.
  const std::vector<std::string>& refusals() const { return refusals_; }
  const std::vector<std::string>& searched_dirs() const { return searched_dirs_; }

  // Creates an instance of plugin `name` of interface T. Parameters missing from `params` take
  // their defaults. Throws Error(kPlugin) naming the plugin when it is unknown (listing the
  // installed ones of that kind) or its constructor fails; a constructor's Error of code kConfig
  // (a bad parameter) or kInput keeps its code.
  template <class T>
  PluginInstance<T> Create(const std::string& name, const ParamValues& params,
                           const HostServices& host) const {
    std::shared_ptr<PluginLibrary> lib = LibraryOrThrow(T::kKind, name);
    void* object = CreateRaw(*lib, params, host);
    return PluginInstance<T>(lib, static_cast<T*>(static_cast<Plugin*>(object)));
  }

  // Every declared parameter of `info` at its default, overridden by `params`.
  static ParamValues WithDefaults(const StereobenchPluginInfo& info, const ParamValues& params);

 private:
  std::shared_ptr<PluginLibrary> LibraryOrThrow(uint32_t kind, const std::string& name) const;
  static void* CreateRaw(const PluginLibrary& lib, const ParamValues& params,
                         const HostServices& host);

  std::map<std::pair<uint32_t, std::string>, std::shared_ptr<PluginLibrary>> plugins_;
  std::vector<std::string> refusals_;
  std::vector<std::string> searched_dirs_;
};

// The needs among `flags` (SB_FLAG_NEEDS_*), in words: "wheel odometry", "a right image",
// "right-image features", "descriptors", "tracks", "a prior depth"; empty when none.
std::vector<std::string> NeedsText(uint32_t flags);
// The same joined with ", " ("nothing" when none).
std::string NeedsList(uint32_t flags);

// "name1, name2" of the installed plugins of `kind`, or "none".
std::string ListNames(const PluginCatalog& catalog, uint32_t kind);

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_LOADER_H_
