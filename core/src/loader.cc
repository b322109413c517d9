#include "stereobench/host/loader.h"

#include "stereobench/error.h"
#include "stereobench/plugin.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <dlfcn.h>
#include <elf.h>
#include <filesystem>
#include <fstream>
#include <set>
#include <system_error>
#include <unistd.h>
#include <vector>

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

void PluginLibrary::KeepInfo(size_t size) {
  info_copy_ = StereobenchPluginInfo{};
  std::memcpy(&info_copy_, info_, std::min(size, sizeof(info_copy_)));
  info_copy_.struct_size = static_cast<uint32_t>(sizeof(info_copy_));
  info_ = &info_copy_;
}

std::vector<ParamProblem> ValidateParams(const StereobenchPluginInfo& info,
                                         const ParamValues& params) {
  std::vector<ParamProblem> problems;
  if (info.validate == nullptr) return problems;
  // The callback runs inside the plugin's frames: nothing may escape it.
  const StereobenchReportFn report = [](void* context, const char* param, const char* message) {
    try {
      static_cast<std::vector<ParamProblem>*>(context)->push_back(
          {param ? param : "", message ? message : "no reason given"});
    } catch (...) {
    }
  };
  const int n = info.validate(&params, report, &problems);
  if (n < 0 && problems.empty()) problems.push_back({"", "the plugin's parameter check failed"});
  return problems;
}

namespace {

[[noreturn]] void Refuse(const std::string& path, const std::string& what) {
  throw Error(ErrorCode::kPlugin, path + ": " + what);
}

// Bounded reads of a file: every offset and length is checked against the file's size, so a
// malformed header cannot make the checks below read past it.
class FileBytes {
 public:
  explicit FileBytes(const std::string& path) : in_(path, std::ios::binary) {
    if (!in_) return;
    in_.seekg(0, std::ios::end);
    const std::streamoff end = in_.tellg();
    if (end >= 0) size_ = static_cast<uint64_t>(end);
    open_ = end >= 0;
  }
  bool open() const { return open_; }
  uint64_t size() const { return size_; }
  bool Read(uint64_t offset, uint64_t length, void* out) {
    if (offset > size_ || length > size_ - offset) return false;
    if (length == 0) return true;
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(offset));
    in_.read(static_cast<char*>(out), static_cast<std::streamsize>(length));
    return in_.gcount() == static_cast<std::streamsize>(length);
  }
  bool ReadBlock(uint64_t offset, uint64_t length, std::vector<char>* out) {
    if (offset > size_ || length > size_ - offset) return false;
    out->resize(length);
    return Read(offset, length, out->data());
  }

 private:
  std::ifstream in_;
  uint64_t size_ = 0;
  bool open_ = false;
};

#if defined(__x86_64__)
constexpr uint16_t kHostMachine = EM_X86_64;
#elif defined(__aarch64__)
constexpr uint16_t kHostMachine = EM_AARCH64;
#else
constexpr uint16_t kHostMachine = EM_NONE;  // not checked
#endif

// "62 (x86-64)": an ELF e_machine with the name of the common ones.
std::string MachineName(uint16_t machine) {
  const char* name = machine == EM_386       ? "i386"
                     : machine == EM_ARM     ? "32-bit ARM"
                     : machine == EM_X86_64  ? "x86-64"
                     : machine == EM_AARCH64 ? "AArch64"
                     : machine == EM_RISCV   ? "RISC-V"
                     : machine == EM_PPC64   ? "PowerPC 64"
                                             : nullptr;
  return std::to_string(machine) + (name ? std::string(" (") + name + ")" : "");
}

// The dynamic symbol table of an ELF64 file: the symbols and the string table their names index.
struct DynamicSymbols {
  std::vector<Elf64_Sym> symbols;
  std::vector<char> strings;
};

// .dynsym and its string table through the section headers. Returns false with `why` set when
// the headers are malformed; true with no symbols when the file has no section headers (a
// stripped file: the caller falls back to PT_DYNAMIC) or no .dynsym.
bool DynsymFromSections(FileBytes& file, const Elf64_Ehdr& eh, DynamicSymbols* out,
                        std::string* why) {
  if (eh.e_shoff == 0 || eh.e_shnum == 0) return true;
  if (eh.e_shentsize != sizeof(Elf64_Shdr)) {
    *why = "section header entries of " + std::to_string(eh.e_shentsize) + " bytes, expected " +
           std::to_string(sizeof(Elf64_Shdr));
    return false;
  }
  std::vector<Elf64_Shdr> sections(eh.e_shnum);
  if (!file.Read(eh.e_shoff, uint64_t{eh.e_shnum} * sizeof(Elf64_Shdr), sections.data())) {
    *why = "section headers beyond the end of the file (truncated?)";
    return false;
  }
  for (const Elf64_Shdr& sh : sections) {
    if (sh.sh_type != SHT_DYNSYM) continue;
    if (sh.sh_entsize != sizeof(Elf64_Sym) || sh.sh_link >= sections.size()) {
      *why = "malformed .dynsym section header";
      return false;
    }
    const Elf64_Shdr& strtab = sections[sh.sh_link];
    std::vector<char> raw;
    if (!file.ReadBlock(sh.sh_offset, sh.sh_size - sh.sh_size % sizeof(Elf64_Sym), &raw) ||
        !file.ReadBlock(strtab.sh_offset, strtab.sh_size, &out->strings)) {
      *why = ".dynsym or its string table beyond the end of the file (truncated?)";
      return false;
    }
    out->symbols.resize(raw.size() / sizeof(Elf64_Sym));
    if (!raw.empty()) std::memcpy(out->symbols.data(), raw.data(), raw.size());
    return true;
  }
  return true;
}

// The same through the PT_DYNAMIC segment (what the dynamic linker itself reads): DT_SYMTAB,
// DT_STRTAB and DT_STRSZ, with the symbol count from DT_HASH or DT_GNU_HASH.
bool DynsymFromDynamic(FileBytes& file, const Elf64_Ehdr& eh, DynamicSymbols* out,
                       std::string* why) {
  if (eh.e_phoff == 0 || eh.e_phnum == 0 || eh.e_phentsize != sizeof(Elf64_Phdr)) {
    *why = "no program headers";
    return false;
  }
  std::vector<Elf64_Phdr> segments(eh.e_phnum);
  if (!file.Read(eh.e_phoff, uint64_t{eh.e_phnum} * sizeof(Elf64_Phdr), segments.data())) {
    *why = "program headers beyond the end of the file (truncated?)";
    return false;
  }
  const Elf64_Phdr* dynamic = nullptr;
  for (const Elf64_Phdr& ph : segments) {
    if (ph.p_type == PT_DYNAMIC) dynamic = &ph;
  }
  if (dynamic == nullptr) {
    *why = "no PT_DYNAMIC segment (a static executable or object, not a shared library)";
    return false;
  }
  // A virtual address of a loaded segment as a file offset.
  const auto offset_of = [&](uint64_t address, uint64_t* offset) {
    for (const Elf64_Phdr& ph : segments) {
      if (ph.p_type == PT_LOAD && address >= ph.p_vaddr && address - ph.p_vaddr < ph.p_filesz) {
        *offset = ph.p_offset + (address - ph.p_vaddr);
        return true;
      }
    }
    return false;
  };
  std::vector<Elf64_Dyn> entries(dynamic->p_filesz / sizeof(Elf64_Dyn));
  if (!file.Read(dynamic->p_offset, entries.size() * sizeof(Elf64_Dyn), entries.data())) {
    *why = "PT_DYNAMIC beyond the end of the file (truncated?)";
    return false;
  }
  uint64_t symtab = 0, strtab = 0, strsz = 0, hash = 0, gnu_hash = 0;
  for (const Elf64_Dyn& d : entries) {
    if (d.d_tag == DT_NULL) break;
    if (d.d_tag == DT_SYMTAB) symtab = d.d_un.d_ptr;
    if (d.d_tag == DT_STRTAB) strtab = d.d_un.d_ptr;
    if (d.d_tag == DT_STRSZ) strsz = d.d_un.d_val;
    if (d.d_tag == DT_HASH) hash = d.d_un.d_ptr;
    if (d.d_tag == DT_GNU_HASH) gnu_hash = d.d_un.d_ptr;
  }
  uint64_t symtab_offset = 0, strtab_offset = 0, hash_offset = 0;
  if (symtab == 0 || strtab == 0 || !offset_of(symtab, &symtab_offset) ||
      !offset_of(strtab, &strtab_offset)) {
    *why = "no dynamic symbol table (DT_SYMTAB, DT_STRTAB)";
    return false;
  }
  uint64_t count = 0;
  if (hash != 0 && offset_of(hash, &hash_offset)) {
    uint32_t header[2];  // nbucket, nchain: one chain entry per symbol
    if (!file.Read(hash_offset, sizeof(header), header)) {
      *why = "DT_HASH beyond the end of the file";
      return false;
    }
    count = header[1];
  } else if (gnu_hash != 0 && offset_of(gnu_hash, &hash_offset)) {
    uint32_t header[4];  // nbuckets, symoffset, bloom_size, bloom_shift
    if (!file.Read(hash_offset, sizeof(header), header)) {
      *why = "DT_GNU_HASH beyond the end of the file";
      return false;
    }
    const uint64_t buckets_offset = hash_offset + sizeof(header) + uint64_t{header[2]} * 8;
    std::vector<uint32_t> buckets(header[0]);
    if (!file.Read(buckets_offset, buckets.size() * sizeof(uint32_t), buckets.data())) {
      *why = "DT_GNU_HASH buckets beyond the end of the file";
      return false;
    }
    uint32_t last = 0;
    for (uint32_t b : buckets) last = std::max(last, b);
    count = header[1];
    if (last >= header[1]) {
      // Walk the last bucket's chain to its end (the entry with the low bit set).
      const uint64_t chains_offset = buckets_offset + buckets.size() * sizeof(uint32_t);
      for (uint32_t i = last;; ++i) {
        uint32_t value = 0;
        if (!file.Read(chains_offset + uint64_t{i - header[1]} * 4, 4, &value)) {
          *why = "DT_GNU_HASH chain beyond the end of the file";
          return false;
        }
        if (value & 1u) {
          count = uint64_t{i} + 1;
          break;
        }
      }
    }
  } else {
    *why = "no symbol hash table (DT_HASH or DT_GNU_HASH) to size the dynamic symbol table";
    return false;
  }
  if (count > file.size() / sizeof(Elf64_Sym)) {
    *why = "dynamic symbol table larger than the file";
    return false;
  }
  out->symbols.resize(count);
  if (!file.Read(symtab_offset, count * sizeof(Elf64_Sym), out->symbols.data()) ||
      !file.ReadBlock(strtab_offset, std::min(strsz, file.size() - strtab_offset), &out->strings)) {
    *why = "dynamic symbol table beyond the end of the file (truncated?)";
    return false;
  }
  return true;
}

// Why `path` cannot be a plugin of this host, read from its ELF headers without loading it (a
// library's constructors run as soon as dlopen maps it, before any check could refuse it); empty
// when it is an ELF64 shared object for this machine whose dynamic symbol table defines the entry
// function STEREOBENCH_PLUGIN_ENTRY_NAME.
std::string ElfRefusal(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return "not a regular file";
  FileBytes file(path);
  if (!file.open()) return std::string("cannot be read: ") + std::strerror(errno);
  unsigned char ident[EI_NIDENT] = {0};
  if (!file.Read(0, 4, ident) || std::memcmp(ident, ELFMAG, SELFMAG) != 0) {
    return "not a shared library (no ELF header)";
  }
  Elf64_Ehdr eh;
  const std::string truncated = "not a shared library: truncated ELF header (" +
                                std::to_string(file.size()) + " bytes, the header alone is " +
                                std::to_string(sizeof(eh)) + ")";
  if (!file.Read(0, EI_NIDENT, ident)) return truncated;
  if (ident[EI_CLASS] != ELFCLASS64) {
    return std::string("not a shared library for this host: a ") +
           (ident[EI_CLASS] == ELFCLASS32 ? "32-bit" : "unknown-class") +
           " ELF file, this host loads 64-bit (ELFCLASS64) plugins";
  }
  const unsigned char host_data =
      __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__ ? ELFDATA2LSB : ELFDATA2MSB;
  if (ident[EI_DATA] != host_data) {
    return std::string("not a shared library for this host: ELF data encoding ") +
           std::to_string(ident[EI_DATA]) + ", this host is " +
           (host_data == ELFDATA2LSB ? "little-endian" : "big-endian");
  }
  if (!file.Read(0, sizeof(eh), &eh)) return truncated;
  if (eh.e_type != ET_DYN) {
    const char* what = eh.e_type == ET_EXEC   ? "an executable"
                       : eh.e_type == ET_REL  ? "a relocatable object (.o)"
                       : eh.e_type == ET_CORE ? "a core dump"
                                              : "an ELF file of unknown type";
    return std::string("not a shared library: ") + what + " (e_type " + std::to_string(eh.e_type) +
           ", expected ET_DYN)";
  }
  if (kHostMachine != EM_NONE && eh.e_machine != kHostMachine) {
    return "not a shared library for this host: built for ELF machine " +
           MachineName(eh.e_machine) + ", this host is " + MachineName(kHostMachine);
  }
  DynamicSymbols dyn;
  std::string why;
  if (!DynsymFromSections(file, eh, &dyn, &why)) return "malformed ELF file: " + why;
  if (dyn.symbols.empty() && !DynsymFromDynamic(file, eh, &dyn, &why)) {
    return "malformed ELF file: " + why;
  }
  const std::string entry = STEREOBENCH_PLUGIN_ENTRY_NAME;
  for (const Elf64_Sym& sym : dyn.symbols) {
    if (sym.st_name >= dyn.strings.size()) continue;
    const size_t room = dyn.strings.size() - sym.st_name;
    const char* name = dyn.strings.data() + sym.st_name;
    if (room <= entry.size() || std::memcmp(name, entry.c_str(), entry.size() + 1) != 0) continue;
    if (sym.st_shndx == SHN_UNDEF) {
      return "entry symbol '" + entry +
             "' is only referenced (undefined), not defined, in its dynamic symbol table: not a "
             "stereobench plugin (use STEREOBENCH_REGISTER_PLUGIN)";
    }
    if (ELF64_ST_TYPE(sym.st_info) != STT_FUNC) {
      return "entry symbol '" + entry + "' is not a function (symbol type " +
             std::to_string(ELF64_ST_TYPE(sym.st_info)) + ")";
    }
    return "";
  }
  return "no entry symbol '" + entry +
         "' in its dynamic symbol table: not a stereobench plugin, or built for another ABI (use "
         "STEREOBENCH_REGISTER_PLUGIN); not loaded";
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
  // Checked before dlopen: opening a library runs its constructors.
  const std::string refusal = ElfRefusal(path);
  if (!refusal.empty()) Refuse(path, refusal);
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
  if (info->abi_version < STEREOBENCH_ABI_VERSION_MIN ||
      info->abi_version > STEREOBENCH_ABI_VERSION) {
    Refuse(path, "ABI version " + std::to_string(info->abi_version) + ", this host speaks " +
                     std::to_string(STEREOBENCH_ABI_VERSION_MIN) + " to " +
                     std::to_string(STEREOBENCH_ABI_VERSION) + ": rebuild the plugin");
  }
  // ABI 1's info ends before `validate`, the one field ABI 2 appended.
  const size_t expected_size = info->abi_version == 1 ? offsetof(StereobenchPluginInfo, validate)
                                                      : sizeof(StereobenchPluginInfo);
  if (info->struct_size != expected_size) {
    Refuse(path, "plugin info is " + std::to_string(info->struct_size) + " bytes, ABI version " +
                     std::to_string(info->abi_version) + " has " + std::to_string(expected_size) +
                     ": rebuild the plugin");
  }
  library->KeepInfo(expected_size);
  info = &library->info();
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
  // --plugin-path folders are the command line's own: relative ones are made absolute once, so
  // that they mean the folder they meant when the command started.
  std::vector<std::string> dirs;
  for (const std::string& d : extra_dirs) {
    std::error_code ec;
    const fs::path absolute = fs::absolute(d, ec);
    dirs.push_back(ec ? d : absolute.lexically_normal().string());
  }
  // An environment variable outlives the folder it was set in: a relative entry would load
  // whatever lib*.so lies in the folder a command happens to run in, so it is refused.
  if (const char* env = std::getenv("STEREOBENCH_PLUGIN_PATH")) {
    std::string item;
    for (const char* c = env;; ++c) {
      if (*c == ':' || *c == '\0') {
        if (!item.empty() && item[0] != '/') {
          std::error_code ec;
          const std::string cwd = fs::current_path(ec).string();
          throw Error(ErrorCode::kConfig,
                      "STEREOBENCH_PLUGIN_PATH: entry '" + item +
                          "' is a relative path, which would resolve against the current folder (" +
                          (ec ? std::string("unknown") : cwd) +
                          "): expected absolute folders separated by ':'");
        }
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
    // A constructor's stereobench::Error arrives tagged with its code (plugin.h): a bad
    // parameter (kConfig) or bad data (kInput) keeps it; anything else is the plugin's failure.
    ErrorCode code = ErrorCode::kPlugin;
    const char* reason = error;
    if (error[0] == internal::kErrorCodeTag && error[1] >= '0' && error[1] <= '9') {
      const int tagged = error[1] - '0';
      if (tagged == static_cast<int>(ErrorCode::kConfig)) code = ErrorCode::kConfig;
      if (tagged == static_cast<int>(ErrorCode::kInput)) code = ErrorCode::kInput;
      reason = error + 2;
    }
    throw Error(code, std::string(KindName(lib.info().kind)) + " plugin '" + lib.info().name +
                          "' (" + lib.path() +
                          ") failed to start: " + (reason[0] ? reason : "no reason given"));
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
