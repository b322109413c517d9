// Pipeline YAML loading against a fake catalog of static plugin infos (no dlopen): every error
// case at its exact file:line:column and dotted key, a valid pipeline's resolved parameters, and
// the PipelineToYaml round trip.
#include "stereobench/host/pipeline_config.h"

#include "fake_catalog.h"
#include "stereobench/error.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace stereobench {
namespace {

std::string Fixture(const std::string& name) {
  return std::string(CONFIG_FIXTURE_DIR) + "/" + name;
}

// The diagnostics of a fixture that must fail to load.
std::vector<ConfigDiagnostic> Diagnose(const std::string& fixture) {
  try {
    LoadPipeline(Fixture(fixture), FakeCatalog::Get());
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    EXPECT_EQ(e.exit_code(), 2);
    return e.diagnostics();
  }
  ADD_FAILURE() << fixture << " loaded without errors";
  return {};
}

std::vector<ConfigDiagnostic> DiagnoseText(const std::string& text) {
  try {
    ParsePipeline(text, "inline.yaml", FakeCatalog::Get());
  } catch (const ConfigError& e) {
    return e.diagnostics();
  }
  ADD_FAILURE() << "text parsed without errors:\n" << text;
  return {};
}

// Checks one diagnostic's place, key and (a part of) its message.
void ExpectAt(const ConfigDiagnostic& d, const std::string& fixture, int line, int column,
              const std::string& key, const std::string& message_part) {
  EXPECT_EQ(d.where.file, fixture.empty() ? "inline.yaml" : Fixture(fixture)) << d.ToString();
  EXPECT_EQ(d.where.line, line) << d.ToString();
  EXPECT_EQ(d.where.column, column) << d.ToString();
  EXPECT_EQ(d.key, key) << d.ToString();
  EXPECT_NE(d.message.find(message_part), std::string::npos)
      << "'" << message_part << "' not in: " << d.ToString();
}

ConfigDiagnostic MakeDiagnostic(const std::string& file, int line, int column,
                                const std::string& key, const std::string& message) {
  ConfigDiagnostic d;
  d.where.file = file;
  d.where.line = line;
  d.where.column = column;
  d.key = key;
  d.message = message;
  return d;
}

TEST(DiagnosticTest, ToStringIsCompilerStyle) {
  EXPECT_EQ(
      MakeDiagnostic("pipelines/x.yaml", 14, 5, "tracker.max_features", "expected 1").ToString(),
      "pipelines/x.yaml:14:5: tracker.max_features: expected 1");
  EXPECT_EQ(MakeDiagnostic("x.yaml", 1, 1, "", "empty").ToString(), "x.yaml:1:1: empty");
}

// A name that is not UTF-8 text is refused: the YAML emitter would write each stray byte back as
// U+FFFD (three bytes), so the resolved pipeline of the manifest would name another pipeline, and
// 120 such bytes would come back longer than the 256 allowed (found by pipeline_fuzz).
TEST(PipelineErrorTest, NameThatIsNotUtf8IsRefused) {
  const auto d = DiagnoseText("name: " + std::string(120, '\xff') +
                              "\nfusion: { plugin: dead_reckoning }\n");
  std::string all;
  for (const ConfigDiagnostic& x : d) all += x.ToString() + "\n";
  EXPECT_NE(all.find("inline.yaml:1:7: name: expected the pipeline's name, got a name that is not "
                     "valid UTF-8 text"),
            std::string::npos)
      << all;
  // Valid UTF-8 beyond ASCII is a name like any other.
  const PipelineConfig ok =
      ParsePipeline("name: kim-\xc3\xa9t\xc3\xa9\nfusion: { plugin: dead_reckoning }\n",
                    "inline.yaml", FakeCatalog::Get());
  EXPECT_EQ(ok.name, "kim-\xc3\xa9t\xc3\xa9");
}

TEST(PipelineErrorTest, UnknownTopLevelKeySuggestsClosest) {
  const auto d = Diagnose("unknown_top_key.yaml");
  ASSERT_EQ(d.size(), 2u);
  // The misspelt stage also leaves the pipeline without its required fusion stage.
  ExpectAt(d[0], "unknown_top_key.yaml", 1, 1, "fusion", "missing required stage");
  ExpectAt(d[1], "unknown_top_key.yaml", 3, 1, "fusoin", "unknown key; did you mean 'fusion'?");
}

TEST(PipelineErrorTest, UnknownStageKeySuggestsClosestOrListsParameters) {
  const auto d = Diagnose("unknown_stage_key.yaml");
  ASSERT_EQ(d.size(), 2u);
  ExpectAt(d[0], "unknown_stage_key.yaml", 5, 5, "stereo[0].windw_px",
           "unknown parameter of stereo plugin 'block_matching'; did you mean 'window_px'?");
  ExpectAt(d[1], "unknown_stage_key.yaml", 6, 31, "stereo[1].foo",
           "(parameters: max_row_diff_px, ratio)");
}

TEST(PipelineErrorTest, WrongTypes) {
  const auto d = Diagnose("wrong_types.yaml");
  ASSERT_EQ(d.size(), 4u);
  ExpectAt(d[0], "wrong_types.yaml", 4, 15, "detector.n_features",
           "expected an integer in [1, 100000], got 1500.5");
  ExpectAt(d[1], "wrong_types.yaml", 5, 17, "detector.scale_factor",
           "expected a number in [1, 2], got a mapping");
  ExpectAt(d[2], "wrong_types.yaml", 6, 46, "stereo.window_px",
           "expected an integer in [3, 51], got 'eleven'");
  ExpectAt(d[3], "wrong_types.yaml", 7, 9, "fusion",
           "expected a mapping with 'plugin' and its parameters, got a sequence");
}

TEST(PipelineErrorTest, OutOfRange) {
  const auto d = Diagnose("out_of_range.yaml");
  ASSERT_EQ(d.size(), 2u);
  ExpectAt(d[0], "out_of_range.yaml", 3, 46, "stereo.window_px",
           "expected an integer in [3, 51], got 200");
  ExpectAt(d[1], "out_of_range.yaml", 6, 11, "tracker.levels",
           "expected an integer in [0, 8], got -3");
}

TEST(PipelineErrorTest, EnumNotAmongChoicesListsThem) {
  const auto d = Diagnose("bad_enum.yaml");
  ASSERT_EQ(d.size(), 1u);
  ExpectAt(d[0], "bad_enum.yaml", 5, 9, "stereo.cost",
           "expected one of sad, ssd, ncc, census, got 'median'");
}

TEST(PipelineErrorTest, UnknownPluginListsInstalledOfThatKind) {
  const auto d = Diagnose("unknown_plugin.yaml");
  ASSERT_EQ(d.size(), 2u);
  ExpectAt(d[0], "unknown_plugin.yaml", 2, 21, "detector.plugin",
           "unknown detector plugin 'orbb'; installed: orb, shi_tomasi; did you mean 'orb'?");
  ExpectAt(d[1], "unknown_plugin.yaml", 3, 20, "tracker.plugin",
           "unknown tracker plugin 'klt'; installed: descriptor, lk_pyramid");
  EXPECT_EQ(d[1].message.find("did you mean"), std::string::npos) << "nothing is close to klt";
}

TEST(PipelineErrorTest, MissingFusionAtDocumentStart) {
  const auto d = Diagnose("missing_fusion.yaml");
  ASSERT_EQ(d.size(), 1u);
  ExpectAt(d[0], "missing_fusion.yaml", 1, 1, "fusion",
           "missing required stage: expected a fusion plugin (installed: dead_reckoning, ekf)");
}

TEST(PipelineErrorTest, PluginOfAnotherKind) {
  const auto d = Diagnose("wrong_kind.yaml");
  ASSERT_EQ(d.size(), 1u);
  ExpectAt(d[0], "wrong_kind.yaml", 2, 21, "detector.plugin",
           "block_matching is a stereo plugin, not a detector");
}

TEST(PipelineErrorTest, MissingPluginKey) {
  const auto d = Diagnose("missing_plugin.yaml");
  ASSERT_EQ(d.size(), 1u);
  ExpectAt(d[0], "missing_plugin.yaml", 3, 3, "detector",
           "missing key 'plugin': expected the name of a detector plugin (installed: orb, "
           "shi_tomasi)");
}

TEST(PipelineRequirementTest, StereoNeedsDetector) {
  const auto d = Diagnose("stereo_without_detector.yaml");
  ASSERT_EQ(d.size(), 1u);
  ExpectAt(d[0], "stereo_without_detector.yaml", 2, 1, "stereo",
           "a stereo stage needs a detector stage");
}

TEST(PipelineRequirementTest, TrackerAndEstimatorNeedDetector) {
  const auto d = DiagnoseText(
      "name: x\n"
      "tracker: lk_pyramid\n"
      "fusion: ekf\n");
  ASSERT_EQ(d.size(), 1u);
  ExpectAt(d[0], "", 2, 1, "tracker", "a tracker stage needs a detector stage");
  const auto e = DiagnoseText(
      "name: x\n"
      "fusion: ekf\n"
      "estimator: rigid_3d3d\n");
  ASSERT_EQ(e.size(), 2u);  // neither a detector nor a stereo stage
  ExpectAt(e[0], "", 3, 1, "estimator", "an estimator stage needs a detector stage");
  ExpectAt(e[1], "", 3, 1, "estimator", "an estimator stage needs a stereo stage");
}

TEST(PipelineRequirementTest, EstimatorNeedsStereo) {
  const auto d = Diagnose("estimator_without_stereo.yaml");
  ASSERT_EQ(d.size(), 1u);
  ExpectAt(d[0], "estimator_without_stereo.yaml", 4, 1, "estimator",
           "an estimator stage needs a stereo stage");
}

TEST(PipelineRequirementTest, DescriptorsNeedADetectorProvidingThem) {
  const auto d = Diagnose("needs_descriptors.yaml");
  ASSERT_EQ(d.size(), 2u);  // block_matching needs none
  ExpectAt(d[0], "needs_descriptors.yaml", 5, 15, "stereo[1]",
           "row_descriptor needs descriptors, but detector 'shi_tomasi' provides none; expected a "
           "detector with descriptors (orb)");
  ExpectAt(d[1], "needs_descriptors.yaml", 6, 20, "tracker", "descriptor needs descriptors");
}

TEST(PipelineRequirementTest, TracksNeedATracker) {
  const auto d = Diagnose("needs_tracks.yaml");
  ASSERT_EQ(d.size(), 1u);
  ExpectAt(d[0], "needs_tracks.yaml", 5, 11, "estimator",
           "mean_shift needs frame-to-frame tracks: add a tracker stage (installed: descriptor, "
           "lk_pyramid)");
}

TEST(PipelineErrorTest, MalformedYamlAtParserMark) {
  const auto d = Diagnose("malformed.yaml");
  ASSERT_EQ(d.size(), 1u);
  // "tracker: lk: pyramid": the second ':' (column 12) is the illegal one.
  ExpectAt(d[0], "malformed.yaml", 3, 12, "", "malformed YAML");
}

TEST(PipelineErrorTest, EmptyFile) {
  const auto d = Diagnose("empty.yaml");
  ASSERT_EQ(d.size(), 1u);
  ExpectAt(d[0], "empty.yaml", 1, 1, "", "empty pipeline");
  const auto e = DiagnoseText("");
  ASSERT_EQ(e.size(), 1u);
  ExpectAt(e[0], "", 1, 1, "", "empty pipeline");
}

TEST(PipelineErrorTest, TopLevelNotAMapping) {
  const auto d = Diagnose("not_mapping.yaml");
  ASSERT_EQ(d.size(), 1u);
  ExpectAt(d[0], "not_mapping.yaml", 2, 1, "", "expected a mapping of pipeline keys");
  EXPECT_NE(d[0].message.find("got a sequence"), std::string::npos);
  const auto e = DiagnoseText("just a string\n");
  ASSERT_EQ(e.size(), 1u);
  ExpectAt(e[0], "", 1, 1, "", "got 'just a string'");
}

TEST(PipelineErrorTest, DuplicateKeyAndMissingName) {
  const auto d = DiagnoseText(
      "fusion: ekf\n"
      "detector: orb\n"
      "detector: shi_tomasi\n");
  ASSERT_EQ(d.size(), 2u);
  ExpectAt(d[0], "", 1, 1, "name", "missing required key");
  ExpectAt(d[1], "", 3, 1, "detector", "duplicate key (first given on line 2)");
}

TEST(PipelineErrorTest, AllErrorsOfAFileAreReportedInOrder) {
  std::string what;
  std::vector<ConfigDiagnostic> d;
  try {
    LoadPipeline(Fixture("many_errors.yaml"), FakeCatalog::Get());
    FAIL() << "loaded";
  } catch (const ConfigError& e) {
    what = e.what();
    d = e.diagnostics();
  }
  ASSERT_EQ(d.size(), 7u);
  const std::string f = "many_errors.yaml";
  ExpectAt(d[0], f, 1, 1, "fusion", "missing required stage");
  ExpectAt(d[1], f, 1, 7, "name", "expected a string, got a sequence");
  ExpectAt(d[2], f, 2, 38, "detector.n_features", "expected an integer in [1, 100000], got 0");
  ExpectAt(d[3], f, 2, 53, "detector.score_type", "expected one of harris, fast, got 'shi'");
  ExpectAt(d[4], f, 3, 9, "stereo", "got an empty sequence");
  ExpectAt(d[5], f, 4, 20, "tracker.plugin", "unknown tracker plugin 'klt'");
  ExpectAt(d[6], f, 5, 1, "extra", "unknown key (expected one of name, description, detector");
  // what() is every diagnostic, one per line.
  std::string expected;
  for (const ConfigDiagnostic& x : d) expected += (expected.empty() ? "" : "\n") + x.ToString();
  EXPECT_EQ(what, expected);
}

TEST(PipelineErrorTest, UnreadableFileIsAConfigError) {
  try {
    LoadPipeline(Fixture("no_such_file.yaml"), FakeCatalog::Get());
    FAIL() << "loaded";
  } catch (const ConfigError&) {
    FAIL() << "an unreadable file has no diagnostics to give";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("no_such_file.yaml"), std::string::npos) << e.what();
  }
}

TEST(PipelineValidTest, ResolvesPluginsDefaultsAndValues) {
  const PipelineConfig p = LoadPipeline(Fixture("valid.yaml"), FakeCatalog::Get());
  EXPECT_EQ(p.file, Fixture("valid.yaml"));
  EXPECT_EQ(p.name, "kim-proposed");
  EXPECT_EQ(p.description, "row matching, then block matching on what is left");

  ASSERT_TRUE(p.detector.has_value());
  EXPECT_EQ(p.detector->plugin, "orb");
  EXPECT_EQ(p.detector->where.line, 4);
  EXPECT_EQ(p.detector->where.column, 12);
  EXPECT_EQ(p.detector->params.GetInt("n_features"), 1000);             // given
  EXPECT_DOUBLE_EQ(p.detector->params.GetDouble("scale_factor"), 1.2);  // default
  EXPECT_EQ(p.detector->params.GetString("score_type"), "harris");      // default
  EXPECT_EQ(p.detector->params.values().size(), 3u);

  ASSERT_EQ(p.stereo.size(), 2u);
  EXPECT_EQ(p.stereo[0].plugin, "row_descriptor");
  EXPECT_DOUBLE_EQ(p.stereo[0].params.GetDouble("ratio"), 0.7);
  EXPECT_DOUBLE_EQ(p.stereo[0].params.GetDouble("max_row_diff_px"), 1.0);
  EXPECT_EQ(p.stereo[1].plugin, "block_matching");
  EXPECT_EQ(p.stereo[1].where.line, 7);
  EXPECT_EQ(p.stereo[1].where.column, 5);
  EXPECT_EQ(p.stereo[1].params.GetInt("window_px"), 15);
  EXPECT_EQ(p.stereo[1].params.GetInt("max_disparity_px"), 128);
  EXPECT_EQ(p.stereo[1].params.GetString("cost"), "ncc");  // "NCC": enums are case-insensitive
  EXPECT_FALSE(p.stereo[1].params.GetBool("subpixel"));    // "no"

  ASSERT_TRUE(p.tracker.has_value());  // `tracker: descriptor` shorthand
  EXPECT_EQ(p.tracker->plugin, "descriptor");
  EXPECT_EQ(p.tracker->params.GetInt("max_distance"), 64);

  ASSERT_TRUE(p.estimator.has_value());
  EXPECT_EQ(p.estimator->plugin, "rigid_3d3d");
  EXPECT_EQ(p.estimator->params.GetInt("ransac_iterations"), 100);

  EXPECT_EQ(p.fusion.plugin, "ekf");
  EXPECT_DOUBLE_EQ(p.fusion.params.GetDouble("vision_sigma_m"), 0.025);
  EXPECT_EQ(p.fusion.params.GetString("label"), "kim 2014");
  EXPECT_EQ(p.fusion.params.GetString("model"), "unicycle");
}

TEST(PipelineValidTest, FusionAloneIsAPipeline) {
  const PipelineConfig p = ParsePipeline("name: encoder-only\nfusion: dead_reckoning\n",
                                         "inline.yaml", FakeCatalog::Get());
  EXPECT_FALSE(p.detector.has_value());
  EXPECT_TRUE(p.stereo.empty());
  EXPECT_FALSE(p.tracker.has_value());
  EXPECT_FALSE(p.estimator.has_value());
  EXPECT_EQ(p.fusion.plugin, "dead_reckoning");
}

void ExpectSameStage(const StageConfig& a, const StageConfig& b) {
  EXPECT_EQ(a.plugin, b.plugin);
  EXPECT_EQ(a.params.values(), b.params.values()) << a.plugin;
}

TEST(PipelineToYamlTest, RoundTripsEveryEffectiveParameter) {
  // Values chosen to break a lossy writer: a double needing 16 digits, a string that reads as a
  // bool, and an empty string.
  const PipelineConfig p = ParsePipeline(
      "name: round-trip\n"
      "description: 'a: b'\n"
      "detector: { plugin: orb, scale_factor: 1.2345678901234567 }\n"
      "stereo: { plugin: block_matching, cost: Census }\n"
      "tracker: lk_pyramid\n"
      "estimator: mean_shift\n"
      "fusion: { plugin: ekf, label: 'yes', vision_sigma_m: 3 }\n",
      "inline.yaml", FakeCatalog::Get());
  const std::string yaml = PipelineToYaml(p);
  const PipelineConfig q = ParsePipeline(yaml, "manifest.yaml", FakeCatalog::Get());
  EXPECT_EQ(q.name, p.name);
  EXPECT_EQ(q.description, "a: b");
  ASSERT_TRUE(q.detector && q.tracker && q.estimator);
  ExpectSameStage(*q.detector, *p.detector);
  ASSERT_EQ(q.stereo.size(), 1u);
  ExpectSameStage(q.stereo[0], p.stereo[0]);
  ExpectSameStage(*q.tracker, *p.tracker);
  ExpectSameStage(*q.estimator, *p.estimator);
  ExpectSameStage(q.fusion, p.fusion);
  EXPECT_EQ(q.detector->params.GetDouble("scale_factor"), 1.2345678901234567) << yaml;
  EXPECT_EQ(q.fusion.params.GetString("label"), "yes");
  // Every effective parameter is written, defaults included.
  EXPECT_NE(yaml.find("n_features: 1500"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("vision_sigma_m: 3.0"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("cost: \"census\""), std::string::npos) << yaml;
}

TEST(FormatParamValueExactTest, ShortestExactNumbers) {
  EXPECT_EQ(FormatParamValueExact(ParamValue(0.1)), "0.1");
  EXPECT_EQ(FormatParamValueExact(ParamValue(2.0)), "2.0");
  EXPECT_EQ(FormatParamValueExact(ParamValue(-3.0)), "-3.0");
  EXPECT_EQ(FormatParamValueExact(ParamValue(1e-9)), "1e-09");
  EXPECT_EQ(FormatParamValueExact(ParamValue(int64_t{7})), "7");
  EXPECT_EQ(FormatParamValueExact(ParamValue(true)), "true");
  const double x = 0.1 + 0.2;  // 0.30000000000000004: 17 significant digits
  EXPECT_EQ(std::stod(FormatParamValueExact(ParamValue(x))), x);
}

TEST(ClosestNameTest, SuggestsOnlyNearNames) {
  const std::vector<std::string> keys = {"window_px", "max_disparity_px", "cost"};
  EXPECT_EQ(ClosestName("windw_px", keys), "window_px");
  EXPECT_EQ(ClosestName("wnidow_px", keys), "window_px");  // a swap is one edit
  EXPECT_EQ(ClosestName("cots", keys), "cost");
  EXPECT_EQ(ClosestName("subpixel", keys), "");
}

// Found by tests/fuzz/pipeline_fuzz: yaml-cpp 0.7's LoadAll never returns on a stray ',' at the
// start of a document (it makes empty documents until memory runs out); the parser counts at
// most two documents instead.
TEST(PipelineErrorTest, StrayCommaBeforeTheDocumentIsAnErrorNotAHang) {
  const auto d = DiagnoseText(",\nname: x\nfusion: ekf\n");
  ASSERT_FALSE(d.empty());
  ExpectAt(d[0], "", 1, 1, "", "empty pipeline");
  const auto e = DiagnoseText("name: x\nfusion: ekf\n---\nname: y\n");
  ASSERT_EQ(e.size(), 1u);
  ExpectAt(e[0], "", 3, 1, "", "expected one YAML document, got more");
}

}  // namespace
}  // namespace stereobench
