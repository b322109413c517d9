// Dataset specs against the fake catalog's source plugins (synthetic, native, kitti).
#include "stereobench/host/dataset_spec.h"

#include "fake_catalog.h"
#include "stereobench/error.h"

#include <gtest/gtest.h>

#include <string>

namespace stereobench {
namespace {

// The message of the Error(kConfig) that parsing `text` must throw.
std::string SpecError(const std::string& text) {
  try {
    const DatasetSpec spec = ParseDatasetSpec(text, FakeCatalog::Get());
    ADD_FAILURE() << text << " parsed as " << CanonicalDatasetSpec(spec);
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("dataset '" + text + "'"), std::string::npos)
        << "the message names the spec: " << e.what();
    return e.what();
  }
  return "";
}

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << (haystack)

TEST(DatasetSpecTest, NameLocationAndQuery) {
  const DatasetSpec spec = ParseDatasetSpec("synthetic:straight?seed=3", FakeCatalog::Get());
  EXPECT_EQ(spec.text, "synthetic:straight?seed=3");
  EXPECT_EQ(spec.source_plugin, "synthetic");
  EXPECT_EQ(spec.location, "straight");
  EXPECT_EQ(spec.params.GetInt("seed"), 3);
  EXPECT_FALSE(spec.params.Has("noise_px")) << "defaults are left to the source plugin";
}

TEST(DatasetSpecTest, LocationMayHoldColonsAndBeEmpty) {
  const DatasetSpec kitti = ParseDatasetSpec("kitti:/data/a:b/00", FakeCatalog::Get());
  EXPECT_EQ(kitti.source_plugin, "kitti");
  EXPECT_EQ(kitti.location, "/data/a:b/00");
  const DatasetSpec bare = ParseDatasetSpec("synthetic?seed=2", FakeCatalog::Get());
  EXPECT_EQ(bare.location, "");
  EXPECT_EQ(bare.params.GetInt("seed"), 2);
  const DatasetSpec name_only = ParseDatasetSpec("synthetic", FakeCatalog::Get());
  EXPECT_EQ(name_only.source_plugin, "synthetic");
  EXPECT_TRUE(name_only.params.values().empty());
}

TEST(DatasetSpecTest, ExistingDirectoryIsNative) {
  const DatasetSpec spec = ParseDatasetSpec(CONFIG_FIXTURE_DIR, FakeCatalog::Get());
  EXPECT_EQ(spec.source_plugin, "native");
  EXPECT_EQ(spec.location, CONFIG_FIXTURE_DIR);
  EXPECT_EQ(CanonicalDatasetSpec(spec), std::string("native:") + CONFIG_FIXTURE_DIR);
  // A native spec need not exist yet: the source plugin checks its location.
  EXPECT_EQ(ParseDatasetSpec("native:/no/such/dir", FakeCatalog::Get()).location, "/no/such/dir");
}

TEST(DatasetSpecTest, CanonicalSortsKeysAndNormalizesValues) {
  const DatasetSpec spec =
      ParseDatasetSpec("synthetic:loop?texture=NOISE&seed=07&noise_px=.25&", FakeCatalog::Get());
  EXPECT_EQ(spec.params.GetString("texture"), "noise");
  EXPECT_EQ(CanonicalDatasetSpec(spec), "synthetic:loop?noise_px=0.25&seed=7&texture=noise");
  EXPECT_EQ(CanonicalDatasetSpec(ParseDatasetSpec("synthetic:loop", FakeCatalog::Get())),
            "synthetic:loop");
  // Same dataset, written differently: same canonical text.
  EXPECT_EQ(CanonicalDatasetSpec(ParseDatasetSpec(
                "synthetic:loop?seed=7&noise_px=0.250&texture=noise", FakeCatalog::Get())),
            CanonicalDatasetSpec(spec));
}

TEST(DatasetSpecTest, UnknownSourceListsInstalled) {
  const std::string e = SpecError("kiti:/data/00");
  EXPECT_CONTAINS(e, "unknown source plugin 'kiti'; installed: kitti, native, synthetic");
  EXPECT_CONTAINS(e, "did you mean 'kitti'?");
}

TEST(DatasetSpecTest, NeitherDirectoryNorSpec) {
  const std::string e = SpecError("no/such/dir");
  EXPECT_CONTAINS(e, "expected an existing directory or NAME:LOCATION");
  EXPECT_CONTAINS(e, "kitti, native, synthetic");
}

TEST(DatasetSpecTest, UnknownKeySuggestsClosest) {
  const std::string e = SpecError("synthetic:straight?sed=3");
  EXPECT_CONTAINS(e, "sed: unknown parameter of source plugin 'synthetic'; did you mean 'seed'?");
  const std::string none = SpecError("kitti:/d?seed=3");
  EXPECT_CONTAINS(none, "(it has no parameters)");
}

TEST(DatasetSpecTest, BadValueSaysWhatWasExpected) {
  EXPECT_CONTAINS(SpecError("synthetic:straight?seed=-1"),
                  "seed: expected an integer in [0, 2147483647], got '-1'");
  EXPECT_CONTAINS(SpecError("synthetic:straight?texture=wood"),
                  "texture: expected one of checker, noise, photo, got 'wood'");
}

TEST(DatasetSpecTest, MalformedItemsAndRepeatsAllReported) {
  const std::string e = SpecError("synthetic:s?seed&seed=1&seed=2&noise_px=x");
  EXPECT_CONTAINS(e, "query item 'seed': expected key=value");
  EXPECT_CONTAINS(e, "seed: given twice");
  EXPECT_CONTAINS(e, "noise_px: expected a number in [0, 10], got 'x'");
}

// Found by tests/fuzz/dataset_spec_fuzz: the file system ends a path at a NUL byte, so "/\0..."
// was taken for the existing directory "/" (and its canonical form did not parse back).
TEST(DatasetSpecTest, NulByteIsAnError) {
  const std::pair<std::string, std::string> cases[] = {
      {std::string("/\0\0synthetic:?seed", 18), "dataset '/\\0\\0synthetic:?seed'"},
      {std::string("synthetic:straight\0?seed=1", 26), "dataset 'synthetic:straight\\0?seed=1'"},
  };
  for (const auto& [text, shown] : cases) {
    try {
      ParseDatasetSpec(text, FakeCatalog::Get());
      ADD_FAILURE() << "parsed: " << shown;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kConfig);
      EXPECT_EQ(std::string(e.what()), shown + ": contains a NUL byte");
    }
  }
}

}  // namespace
}  // namespace stereobench
