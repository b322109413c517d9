// Each refusal of the plugin loader, produced by a plugin built only for these tests.
#include "stereobench/host/loader.h"

#include "stereobench/error.h"
#include "stereobench/plugin.h"

#include <gtest/gtest.h>

#include <string>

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
  EXPECT_NE(r.find("ABI version 99, this host speaks 1"), std::string::npos) << r;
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

}  // namespace
}  // namespace stereobench
