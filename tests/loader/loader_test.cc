// Each refusal of the plugin loader, produced by a plugin built only for these tests.
#include "stereobench/host/loader.h"

#include "stereobench/error.h"
#include "stereobench/plugin.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <elf.h>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <unistd.h>
#include <vector>

namespace stereobench {
namespace {

std::string CaseDir(const std::string& name) {
  return std::string(SB_TEST_PLUGIN_ROOT) + "/" + name;
}

std::string CaseFile(const std::string& dir, const std::string& file) {
  return CaseDir(dir) + "/" + file;
}

// Scans one case folder and returns its single refusal.
std::string RefusalOf(const std::string& dir) {
  PluginRegistry registry;
  registry.Scan({CaseDir(dir)});
  EXPECT_EQ(registry.refusals().size(), 1u) << dir;
  return registry.refusals().empty() ? "" : registry.refusals().front();
}

TEST(Loader, LoadsAValidPluginWithItsSchema) {
  PluginRegistry registry;
  registry.Scan({CaseDir("good")});
  ASSERT_TRUE(registry.refusals().empty()) << registry.refusals().front();
  const StereobenchPluginInfo* info = registry.Find(SB_KIND_DETECTOR, "test_good");
  ASSERT_NE(info, nullptr);
  EXPECT_STREQ(info->version, "0.0.1");
  ASSERT_EQ(info->num_params, 2u);
  EXPECT_STREQ(info->params[0].name, "max_features");
  EXPECT_EQ(registry.Find(SB_KIND_STEREO, "test_good"), nullptr);
}

TEST(Loader, CreatesInstancesWithDefaultsAndOverrides) {
  PluginRegistry registry;
  registry.Scan({CaseDir("good")});
  auto with_default = registry.Create<Detector>("test_good", ParamValues{}, DefaultHostServices());
  EXPECT_EQ(with_default->TargetCount(), 7);
  ParamValues params;
  params.Set("max_features", int64_t{12});
  auto with_override = registry.Create<Detector>("test_good", params, DefaultHostServices());
  EXPECT_EQ(with_override->TargetCount(), 12);
  FeatureSet out;
  with_override->Detect(cv::Mat(), cv::Mat(), 3, &out);
  EXPECT_EQ(out.size(), 3u);
}

TEST(Loader, InstanceKeepsItsLibraryOpenAfterTheRegistryIsGone) {
  PluginInstance<Detector> detector;
  {
    PluginRegistry registry;
    registry.Scan({CaseDir("good")});
    detector = registry.Create<Detector>("test_good", ParamValues{}, DefaultHostServices());
  }
  // The registry (and its reference to the library) is gone; the vtable must still be mapped.
  EXPECT_EQ(detector->TargetCount(), 7);
}

TEST(Loader, RefusesWrongAbiVersion) {
  const std::string r = RefusalOf("abi");
  EXPECT_NE(r.find(CaseFile("abi", "libsb_test_abi.so")), std::string::npos) << r;
  EXPECT_NE(r.find("ABI version 99, this host speaks 1 to 2"), std::string::npos) << r;
}

// An ABI 1 plugin (built before StereobenchPluginInfo::validate existed) still loads; the host
// reads its missing `validate` as NULL, so its parameters get the schema's checks only.
TEST(Loader, LoadsAnAbi1PluginWithoutValidate) {
  static_assert(STEREOBENCH_ABI_VERSION == 2 && STEREOBENCH_ABI_VERSION_MIN == 1,
                "update this test with the ABI");
  PluginRegistry registry;
  registry.Scan({CaseDir("abi_v1")});
  ASSERT_TRUE(registry.refusals().empty()) << registry.refusals().front();
  const StereobenchPluginInfo* info = registry.Find(SB_KIND_DETECTOR, "test_raw");
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(info->abi_version, 1u);
  EXPECT_EQ(info->validate, nullptr);
  EXPECT_TRUE(ValidateParams(*info, ParamValues{}).empty());
}

// The same layout claiming ABI 2 is refused: the struct size tells the host what it may read.
TEST(Loader, RefusesAnAbi2InfoOfTheAbi1Size) {
  const std::string r = RefusalOf("abi_v1_size");
  EXPECT_NE(r.find("bytes, ABI version 2 has " + std::to_string(sizeof(StereobenchPluginInfo))),
            std::string::npos)
      << r;
}

// A class with a static Validate exports it: the host gets each problem with its parameter
// without creating an instance, and the constructor refuses the same parameters.
TEST(Loader, ValidateEntryReportsEachProblemWithItsParameter) {
  PluginRegistry registry;
  registry.Scan({CaseDir("validate"), CaseDir("good")});
  ASSERT_TRUE(registry.refusals().empty()) << registry.refusals().front();
  const StereobenchPluginInfo* info = registry.Find(SB_KIND_DETECTOR, "test_validate");
  ASSERT_NE(info, nullptr);
  ASSERT_NE(info->validate, nullptr);
  EXPECT_EQ(registry.Find(SB_KIND_DETECTOR, "test_good")->validate, nullptr);

  ParamValues ok = PluginRegistry::WithDefaults(*info, ParamValues{});
  EXPECT_TRUE(ValidateParams(*info, ok).empty());
  ParamValues bad = ok;
  bad.Set("max_features", int64_t{13});
  std::vector<ParamProblem> problems = ValidateParams(*info, bad);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].param, "max_features");
  EXPECT_EQ(problems[0].message, "unlucky, got 13");
  bad.Set("max_features", int64_t{60});
  bad.Set("mode", std::string("slow"));
  problems = ValidateParams(*info, bad);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].param, "");
  EXPECT_NE(problems[0].message.find("at most 50"), std::string::npos);

  ParamValues thirteen;
  thirteen.Set("max_features", int64_t{13});
  try {
    registry.Create<Detector>("test_validate", thirteen, DefaultHostServices());
    ADD_FAILURE() << "the constructor accepted max_features 13";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("test_validate.max_features: unlucky, got 13"),
              std::string::npos)
        << e.what();
  }
}

TEST(Loader, RefusesMissingEntrySymbol) {
  const std::string r = RefusalOf("no_entry");
  EXPECT_NE(r.find(CaseFile("no_entry", "libsb_test_no_entry.so")), std::string::npos) << r;
  EXPECT_NE(r.find("no entry symbol 'stereobench_plugin_v1'"), std::string::npos) << r;
}

TEST(Loader, RefusesAFileThatIsNotASharedLibrary) {
  const std::string r = RefusalOf("not_elf");
  EXPECT_NE(r.find(CaseFile("not_elf", "libsb_test_not_elf.so")), std::string::npos) << r;
  EXPECT_NE(r.find("not a shared library"), std::string::npos) << r;
}

TEST(Loader, RefusesUnresolvedSymbol) {
  const std::string r = RefusalOf("unresolved");
  EXPECT_NE(r.find(CaseFile("unresolved", "libsb_test_unresolved.so")), std::string::npos) << r;
  EXPECT_NE(r.find("cannot be loaded"), std::string::npos) << r;
  EXPECT_NE(r.find("sb_test_symbol_nobody_defines"), std::string::npos) << r;
}

TEST(Loader, ReportsAThrowingConstructorWithoutCrashing) {
  PluginRegistry registry;
  registry.Scan({CaseDir("throws")});
  ASSERT_TRUE(registry.refusals().empty());
  try {
    registry.Create<Detector>("test_throws", ParamValues{}, DefaultHostServices());
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kPlugin);
    const std::string m = e.what();
    EXPECT_NE(m.find("detector plugin 'test_throws'"), std::string::npos) << m;
    EXPECT_NE(m.find("libsb_test_throws.so"), std::string::npos) << m;
    EXPECT_NE(m.find("camera calibration file not found"), std::string::npos) << m;
  }
}

TEST(Loader, RefusesTwoPluginsWithTheSameName) {
  PluginRegistry registry;
  registry.Scan({CaseDir("duplicate")});
  ASSERT_EQ(registry.refusals().size(), 1u);
  const std::string r = registry.refusals().front();
  // Files are scanned in sorted order: the second one is refused and names the first.
  EXPECT_NE(r.find(CaseFile("duplicate", "libsb_test_dup_b.so") +
                   ": detector plugin 'test_dup' "
                   "is already provided by " +
                   CaseFile("duplicate", "libsb_test_dup_a.so")),
            std::string::npos)
      << r;
  EXPECT_NE(registry.Find(SB_KIND_DETECTOR, "test_dup"), nullptr);
}

TEST(Loader, SameFileReachedTwiceIsNotADuplicate) {
  PluginRegistry registry;
  registry.Scan({CaseDir("good"), CaseDir("good") + "/."});
  EXPECT_TRUE(registry.refusals().empty());
}

TEST(Loader, RefusesForeignBuildFingerprint) {
  const std::string r = RefusalOf("fingerprint");
  EXPECT_NE(r.find(CaseFile("fingerprint", "libsb_test_fingerprint.so")), std::string::npos) << r;
  EXPECT_NE(r.find("build fingerprint 'clang 3.4 with eigen 3.2.0', this host was built with '" +
                   std::string(HostBuildFingerprint()) + "'"),
            std::string::npos)
      << r;
}

TEST(Loader, RefusesUnknownKind) {
  const std::string r = RefusalOf("kind");
  EXPECT_NE(r.find("unknown plugin kind 42"), std::string::npos) << r;
}

TEST(Loader, RefusesWrongInterfaceVersion) {
  const std::string r = RefusalOf("interface");
  EXPECT_NE(r.find("detector plugin 'test_raw' implements interface version 7, this host expects " +
                   std::to_string(Detector::kInterfaceVersion)),
            std::string::npos)
      << r;
}

TEST(Loader, UnknownPluginListsTheInstalledOnes) {
  PluginRegistry registry;
  registry.Scan({CaseDir("good"), CaseDir("duplicate")});
  try {
    registry.Create<Detector>("orbb", ParamValues{}, DefaultHostServices());
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "no detector plugin named 'orbb'; installed: test_dup, test_good");
  }
}

TEST(Loader, SearchPathOrder) {
  ::setenv("STEREOBENCH_PLUGIN_PATH", "/env/a:/env/b", 1);
  const std::vector<std::string> dirs = PluginRegistry::DefaultSearchPath({"/cli"});
  ::unsetenv("STEREOBENCH_PLUGIN_PATH");
  ASSERT_GE(dirs.size(), 4u);
  EXPECT_EQ(dirs[0], "/cli");
  EXPECT_EQ(dirs[1], "/env/a");
  EXPECT_EQ(dirs[2], "/env/b");
  EXPECT_EQ(dirs.back(), STEREOBENCH_PLUGIN_INSTALL_DIR_FOR_TESTS);
}

// ---------------------------------------------------------------------------------------------
// The ELF checks made before dlopen.

namespace fs = std::filesystem;

std::vector<char> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

class LoaderElf : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "/sb_loader_elf_" + std::to_string(::getpid());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  // Writes `bytes` as DIR/NAME and returns the loader's refusal of it ("" when it loads).
  std::string RefusalOfBytes(const std::string& name, const std::vector<char>& bytes) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path, std::ios::binary).write(bytes.data(), bytes.size());
    PluginRegistry registry;
    if (registry.Add(path)) return "";
    return registry.refusals().empty() ? "?" : registry.refusals().front();
  }
  std::vector<char> GoodPlugin() const { return ReadBytes(CaseFile("good", "libsb_test_good.so")); }
  static Elf64_Ehdr Header(const std::vector<char>& bytes) {
    Elf64_Ehdr h;
    std::memcpy(&h, bytes.data(), sizeof(h));
    return h;
  }
  static void SetHeader(std::vector<char>* bytes, const Elf64_Ehdr& h) {
    std::memcpy(bytes->data(), &h, sizeof(h));
  }

  std::string dir_;
};

// Old loaders dlopen-ed every lib*.so first: its constructors ran before it was refused.
TEST_F(LoaderElf, RefusesALibraryWithoutEntryWithoutRunningItsConstructors) {
  ::unsetenv("SB_TEST_CONSTRUCTOR_RAN");
  const std::string r = RefusalOf("constructor_no_entry");
  EXPECT_NE(r.find(CaseFile("constructor_no_entry", "libsb_test_constructor_no_entry.so") +
                   ": no entry symbol 'stereobench_plugin_v1' in its dynamic symbol table"),
            std::string::npos)
      << r;
  EXPECT_EQ(std::getenv("SB_TEST_CONSTRUCTOR_RAN"), nullptr) << "the library was loaded";
}

TEST_F(LoaderElf, RefusesALibraryThatOnlyReferencesTheEntry) {
  const std::string r = RefusalOf("imports_entry");
  EXPECT_NE(r.find("entry symbol 'stereobench_plugin_v1' is only referenced (undefined), not "
                   "defined"),
            std::string::npos)
      << r;
}

TEST_F(LoaderElf, NamesWhyAFileIsNotASharedLibraryForThisHost) {
  const std::vector<char> good = GoodPlugin();
  ASSERT_GT(good.size(), sizeof(Elf64_Ehdr));

  std::vector<char> truncated(good.begin(), good.begin() + 40);
  EXPECT_NE(RefusalOfBytes("libtruncated.so", truncated)
                .find("libtruncated.so: not a shared library: truncated ELF header (40 bytes, the "
                      "header alone is 64)"),
            std::string::npos);

  std::vector<char> elf32 = good;
  elf32[EI_CLASS] = ELFCLASS32;
  EXPECT_NE(RefusalOfBytes("lib32.so", elf32)
                .find("lib32.so: not a shared library for this host: a 32-bit ELF file, this host "
                      "loads 64-bit (ELFCLASS64) plugins"),
            std::string::npos)
      << RefusalOfBytes("lib32.so", elf32);

  std::vector<char> executable = good;
  Elf64_Ehdr h = Header(good);
  h.e_type = ET_EXEC;
  SetHeader(&executable, h);
  EXPECT_NE(RefusalOfBytes("libexec.so", executable)
                .find("not a shared library: an executable (e_type 2, expected ET_DYN)"),
            std::string::npos)
      << RefusalOfBytes("libexec.so", executable);

  std::vector<char> foreign = good;
  h = Header(good);
  h.e_machine = h.e_machine == EM_ARM ? EM_X86_64 : EM_ARM;
  SetHeader(&foreign, h);
  EXPECT_NE(RefusalOfBytes("libarm.so", foreign)
                .find("not a shared library for this host: built "
                      "for ELF machine"),
            std::string::npos)
      << RefusalOfBytes("libarm.so", foreign);

  // Section headers pointing past the end of the file.
  std::vector<char> bad_sections = good;
  h = Header(good);
  h.e_shoff = good.size() - 10;
  SetHeader(&bad_sections, h);
  EXPECT_NE(RefusalOfBytes("libshoff.so", bad_sections)
                .find("malformed ELF file: section headers beyond the end of the file"),
            std::string::npos)
      << RefusalOfBytes("libshoff.so", bad_sections);

  EXPECT_NE(RefusalOfBytes("libempty.so", {}).find("not a shared library (no ELF header)"),
            std::string::npos);
}

// Without section headers (a stripped file) the symbols are found through PT_DYNAMIC, as the
// dynamic linker finds them.
TEST_F(LoaderElf, FindsTheEntryThroughPtDynamicWithoutSectionHeaders) {
  for (const char* which : {"good", "no_entry"}) {
    std::vector<char> bytes =
        ReadBytes(CaseFile(which, std::string("libsb_test_") + which + ".so"));
    ASSERT_GT(bytes.size(), sizeof(Elf64_Ehdr));
    Elf64_Ehdr h = Header(bytes);
    h.e_shoff = 0;
    h.e_shnum = 0;
    h.e_shstrndx = 0;
    SetHeader(&bytes, h);
    const std::string r = RefusalOfBytes(std::string("libstripped_") + which + ".so", bytes);
    if (std::string(which) == "good") {
      EXPECT_EQ(r, "");
    } else {
      EXPECT_NE(r.find("no entry symbol 'stereobench_plugin_v1' in its dynamic symbol table"),
                std::string::npos)
          << r;
    }
  }
}

// A relative STEREOBENCH_PLUGIN_PATH entry would load whatever lies in the folder a command runs
// in; a relative --plugin-path is the command line's own and is made absolute once.
TEST(Loader, RefusesRelativeEntriesOfStereobenchPluginPath) {
  ::setenv("STEREOBENCH_PLUGIN_PATH", "/env/a:build/plugins", 1);
  try {
    PluginRegistry::DefaultSearchPath({});
    ::unsetenv("STEREOBENCH_PLUGIN_PATH");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    ::unsetenv("STEREOBENCH_PLUGIN_PATH");
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("STEREOBENCH_PLUGIN_PATH: entry 'build/plugins' is a "
                                         "relative path, which would resolve against the current "
                                         "folder (" +
                                         fs::current_path().string() + ")"),
              std::string::npos)
        << e.what();
  }
  const std::vector<std::string> dirs = PluginRegistry::DefaultSearchPath({"cli/plugins"});
  EXPECT_EQ(dirs[0], (fs::current_path() / "cli/plugins").string());
}

}  // namespace
}  // namespace stereobench
