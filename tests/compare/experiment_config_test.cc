// Experiment YAML: parsing, defaults, relative paths, and every error at its exact position.
#include "stereobench/host/experiment_config.h"

#include "stereobench/host/atomic_file.h"
#include "stereobench/host/loader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace stereobench {
namespace {

const PluginRegistry& Registry() {
  static const PluginRegistry* registry = [] {
    auto* r = new PluginRegistry;
    const char* build = std::getenv("STEREOBENCH_BUILD_DIR");
    r->Scan({std::string(build ? build : SB_BINARY_DIR) + "/lib/stereobench/plugins"});
    return r;
  }();
  return *registry;
}

const std::string kFixtures = COMPARE_FIXTURE_DIR;

TEST(ExperimentConfig, ParsesEntriesLabelsAndDefaults) {
  const std::string text =
      "name: small\n"
      "sequences:\n"
      "  - synthetic:straight?seed=1&frames=15\n"
      "  - { spec: \"synthetic:lab-wall\", label: Lab wall }\n"
      "variants:\n"
      "  - ../../../pipelines/encoder-only.yaml\n"
      "  - { pipeline: ../../../pipelines/thesis-klt.yaml, label: KLT }\n";
  const ExperimentConfig e = ParseExperiment(text, kFixtures + "/small.yaml", Registry());
  EXPECT_EQ(e.name, "small");
  ASSERT_EQ(e.sequences.size(), 2u);
  EXPECT_EQ(e.sequences[0].label, "straight seed=1 frames=15");
  EXPECT_EQ(e.sequences[0].dir_name, "straight-seed=1-frames=15");
  EXPECT_EQ(e.sequences[0].dataset.source_plugin, "synthetic");
  EXPECT_EQ(e.sequences[0].dataset.params.GetInt("frames"), 15);
  EXPECT_EQ(e.sequences[1].label, "Lab wall");
  EXPECT_EQ(e.sequences[1].dir_name, "Lab-wall");
  EXPECT_EQ(e.sequences[1].where.line, 4);
  ASSERT_EQ(e.variants.size(), 2u);
  EXPECT_EQ(e.variants[0].label, "encoder-only");  // the pipeline's name
  EXPECT_EQ(e.variants[0].pipeline.fusion.plugin, "dead_reckoning");
  EXPECT_EQ(e.variants[1].label, "KLT");
  EXPECT_EQ(e.variants[1].pipeline.detector->plugin, "shi_tomasi");
  EXPECT_EQ(e.variants[1].path, std::string(SB_SOURCE_DIR) + "/pipelines/thesis-klt.yaml");
  // Defaults of the optional keys.
  EXPECT_EQ(e.repeats, 1);
  EXPECT_FALSE(e.render);
  ASSERT_EQ(e.tables.size(), 3u);
  EXPECT_EQ(e.tables[0], ExperimentTable::kAte);
  EXPECT_EQ(e.tables[1], ExperimentTable::kRpe);
  EXPECT_EQ(e.tables[2], ExperimentTable::kRuntime);
}

TEST(ExperimentConfig, TablesRepeatsAndRender) {
  const std::string text =
      "name: t\n"
      "sequences: [ synthetic:straight ]\n"
      "variants: [ ../../../pipelines/encoder-only.yaml ]\n"
      "tables: [ Paper_Axis_Errors, thesis_statistics, kitti_drift ]\n"
      "repeats: 3\n"
      "render: yes\n";
  const ExperimentConfig e = ParseExperiment(text, kFixtures + "/t.yaml", Registry());
  ASSERT_EQ(e.tables.size(), 3u);
  EXPECT_EQ(e.tables[0], ExperimentTable::kPaperAxisErrors);  // names are case-insensitive
  EXPECT_EQ(e.tables[1], ExperimentTable::kThesisStatistics);
  EXPECT_EQ(e.tables[2], ExperimentTable::kKittiDrift);
  EXPECT_EQ(e.repeats, 3);
  EXPECT_TRUE(e.render);
  EXPECT_EQ(ExperimentTableNames().size(), 10u);  // thesis_features added
  EXPECT_STREQ(ToString(ExperimentTable::kAteUnaligned), "ate_unaligned");
  EXPECT_STREQ(ToString(ExperimentTable::kThesisLocations), "thesis_locations");
}

// fixtures/errors.yaml holds one error per line from line 4 on; all of them are reported, in the
// file's order, with the bad pipeline's own error right after its variant entry.
TEST(ExperimentConfig, ReportsEveryErrorAtItsPosition) {
  const std::string file = kFixtures + "/errors.yaml";
  std::vector<std::string> got;
  try {
    LoadExperiment(file, Registry());
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    for (const ConfigDiagnostic& d : e.diagnostics()) got.push_back(d.ToString());
    EXPECT_EQ(e.exit_code(), 2);
  }
  const std::string f = file + ":";
  const std::vector<std::string> expected = {
      f + "4:13: sequences[1].spec: dataset 'synthetic:straight?sede=2': sede: unknown parameter "
          "of source plugin 'synthetic'; did you mean 'seed'?",
      f + "5:42: sequences[2].lable: unknown key; did you mean 'label'?",
      f + "8:5: variants[1]: pipeline file '" + kFixtures +
          "/missing.yaml' not found (relative paths are read from the experiment file's folder, " +
          kFixtures + ")",
      f + "9:17: variants[2].pipeline: pipeline 'bad-pipeline.yaml' has 1 error(s), listed below",
      kFixtures +
          "/bad-pipeline.yaml:5:3: fusion.sourse: unknown parameter of fusion plugin "
          "'dead_reckoning'; did you mean 'source'?",
      f + "10:17: variants[3]: label 'encoder-only' is also the label of the entry on line 7; "
          "give one of them another label",
      f + "11:16: tables[1]: unknown table 'rpee'; did you mean 'rpe'?",
      f + "11:22: tables[2]: table 'ate' listed twice (first on line 11)",
      f + "12:10: repeats: expected an integer in [1, 1000], got 0",
      f + "13:9: render: expected true or false, got 'maybe'",
      f + "14:1: tabels: unknown key; did you mean 'tables'?",
  };
  EXPECT_EQ(got, expected);
}

TEST(ExperimentConfig, PaperFiguresAreReadAndFoundByTableSequenceAndVariant) {
  const std::string text =
      "name: p\n"
      "sequences: [ { spec: synthetic:straight, label: Experiment 1 } ]\n"
      "variants: [ { pipeline: ../../../pipelines/encoder-only.yaml, label: Encoder } ]\n"
      "tables: [ paper_axis_errors, feature_counts ]\n"
      "paper_figures:\n"
      "  source: Kim & Kim, Table 1\n"
      "  values:\n"
      "    - { table: paper_axis_errors, sequence: Experiment 1, variant: Encoder, x_average: 669,"
      " x_max: 903, y_average: -3, y_max: 1 }\n"
      "    - { table: Feature_Counts, sequence: Experiment 1, variant: Encoder,"
      " points_per_frame: 480 }\n";
  const ExperimentConfig e = ParseExperiment(text, kFixtures + "/p.yaml", Registry());
  EXPECT_EQ(e.paper_figures.source, "Kim & Kim, Table 1");
  ASSERT_EQ(e.paper_figures.values.size(), 2u);
  const PaperFigure* axis =
      e.paper_figures.Find(ExperimentTable::kPaperAxisErrors, "Experiment 1", "Encoder");
  ASSERT_NE(axis, nullptr);
  EXPECT_EQ(axis->values.at("x_max"), 903);
  EXPECT_EQ(axis->values.at("y_average"), -3);
  EXPECT_EQ(axis->values.count("x_rmse"), 0u);  // not given: the report prints "-"
  EXPECT_EQ(axis->where.line, 8);
  const PaperFigure* counts =
      e.paper_figures.Find(ExperimentTable::kFeatureCounts, "Experiment 1", "Encoder");
  ASSERT_NE(counts, nullptr);
  EXPECT_EQ(counts->values.at("points_per_frame"), 480);
  EXPECT_EQ(e.paper_figures.Find(ExperimentTable::kFeatureCounts, "Experiment 2", "Encoder"),
            nullptr);
  // Absent: no figures.
  const ExperimentConfig none = ParseExperiment(
      "name: n\nsequences: [ synthetic:straight ]\n"
      "variants: [ ../../../pipelines/encoder-only.yaml ]\n",
      kFixtures + "/n.yaml", Registry());
  EXPECT_TRUE(none.paper_figures.values.empty());
}

TEST(ExperimentConfig, PaperFigureErrorsNameTheKey) {
  const std::string file = kFixtures + "/figures.yaml";
  std::vector<std::string> got;
  try {
    ParseExperiment(
        "name: p\n"
        "sequences: [ { spec: synthetic:straight, label: Experiment 1 } ]\n"
        "variants: [ { pipeline: ../../../pipelines/encoder-only.yaml, label: Encoder } ]\n"
        "paper_figures:\n"
        "  values:\n"
        "    - { table: ate, sequence: Experiment 1, variant: Encoder, x_max: 1 }\n"
        "    - { table: paper_axis_errors, sequence: Experiment 2, variant: Encoder, x_max: 1 }\n"
        "    - { table: paper_axis_errors, sequence: Experiment 1, variant: Enc, x_maxx: 1 }\n"
        "    - { table: paper_axis_errors, sequence: Experiment 1, variant: Encoder, x_max: a }\n"
        "    - { table: feature_counts, sequence: Experiment 1, variant: Encoder,"
        " points_per_frame: 3 }\n"
        "    - { table: feature_counts, sequence: Experiment 1, variant: Encoder,"
        " points_per_frame: 4 }\n"
        "  sourse: x\n",
        file, Registry());
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    for (const ConfigDiagnostic& d : e.diagnostics()) got.push_back(d.ToString());
  }
  const std::string f = file + ":";
  const std::vector<std::string> expected = {
      f + "5:3: paper_figures.source: missing key: say which paper and table the figures come "
          "from",
      f + "6:16: paper_figures.values[0].table: expected a table that shows paper figures "
          "(paper_axis_errors, feature_counts), got 'ate'",
      f + "7:45: paper_figures.values[1].sequence: no sequence is labelled 'Experiment 2' "
          "(labels: Experiment 1)",
      f + "8:73: paper_figures.values[2].x_maxx: unknown figure for table paper_axis_errors; did "
          "you mean 'x_max'?",
      f + "9:84: paper_figures.values[3].x_max: expected a number, got 'a'",
      f + "11:7: paper_figures.values[5]: table feature_counts, sequence 'Experiment 1', variant "
          "'Encoder' has figures on line 10 already",
      f + "12:3: paper_figures.sourse: unknown key; did you mean 'source'?",
  };
  EXPECT_EQ(got, expected);
}

TEST(ExperimentConfig, MissingKeysAndWrongShapes) {
  const std::string file = kFixtures + "/shapes.yaml";
  std::vector<std::string> got;
  try {
    ParseExperiment(
        "description: [a]\n"
        "sequences: []\n"
        "variants:\n"
        "  - { label: x }\n"
        "  - [ a ]\n",
        file, Registry());
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    for (const ConfigDiagnostic& d : e.diagnostics()) got.push_back(d.ToString());
  }
  const std::string f = file + ":";
  const std::vector<std::string> expected = {
      f + "1:1: name: missing required key: expected the experiment's name",
      f + "1:14: description: expected a string, got a sequence",
      f + "2:12: sequences: expected a non-empty list of dataset specs, got an empty sequence",
      f + "4:5: variants[0]: missing key 'pipeline'",
      f + "5:5: variants[1]: expected a string or a mapping {pipeline: ..., label: ...}, got a "
          "sequence",
  };
  EXPECT_EQ(got, expected);
}

TEST(ExperimentConfig, ExecutorAndSlurmOptions) {
  const std::string base =
      "name: s\n"
      "sequences: [ synthetic:straight ]\n"
      "variants: [ ../../../pipelines/encoder-only.yaml ]\n";
  const ExperimentConfig local = ParseExperiment(base, kFixtures + "/s.yaml", Registry());
  EXPECT_EQ(local.executor, ExperimentExecutor::kLocal);
  EXPECT_TRUE(local.slurm.partition.empty());
  const ExperimentConfig e =
      ParseExperiment(base +
                          "executor: slurm\n"
                          "slurm:\n"
                          "  partition: short\n"
                          "  account: lab\n"
                          "  time_limit_s: 90.5\n"
                          "  memory_mb: 4096\n"
                          "  cpus_per_task: 2\n"
                          "  max_running: 8\n"
                          "  sbatch_flags: [ \"--qos=normal\", \"--requeue\" ]\n",
                      kFixtures + "/s.yaml", Registry());
  EXPECT_EQ(e.executor, ExperimentExecutor::kSlurm);
  EXPECT_STREQ(ToString(e.executor), "slurm");
  EXPECT_EQ(e.slurm.partition, "short");
  EXPECT_EQ(e.slurm.account, "lab");
  EXPECT_DOUBLE_EQ(e.slurm.time_limit_s, 90.5);
  EXPECT_EQ(e.slurm.memory_mb, 4096);
  EXPECT_EQ(e.slurm.cpus_per_task, 2);
  EXPECT_EQ(e.slurm.max_running, 8);
  EXPECT_EQ(e.slurm.sbatch_flags, (std::vector<std::string>{"--qos=normal", "--requeue"}));

  const std::string file = kFixtures + "/bad-slurm.yaml";
  std::vector<std::string> got;
  try {
    ParseExperiment(base +
                        "executor: cluster\n"
                        "slurm:\n"
                        "  partition: \"a b\"\n"
                        "  time_limit_s: -5\n"
                        "  memory_mb: 1.5\n"
                        "  cpus_per_tsk: 2\n"
                        "  sbatch_flags: [ \"-q\", \"--array=0-3\", \"--qos=x\" ]\n",
                    file, Registry());
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& err) {
    for (const ConfigDiagnostic& d : err.diagnostics()) got.push_back(d.ToString());
  }
  const std::string f = file + ":";
  const std::vector<std::string> expected = {
      f + "4:11: executor: expected local or slurm, got 'cluster'",
      f + "6:14: slurm.partition: expected a word without spaces, quotes or control characters, "
          "got 'a b'",
      f + "7:17: slurm.time_limit_s: expected a number of seconds in (0, 31536000], got -5",
      f + "8:14: slurm.memory_mb: expected an integer in [1, 1099511627776], got 1.5",
      f + "9:3: slurm.cpus_per_tsk: unknown key; did you mean 'cpus_per_task'?",
      f + "10:19: slurm.sbatch_flags[0]: expected a long sbatch option \"--name\" or "
          "\"--name=value\", got '-q'",
      f + "10:25: slurm.sbatch_flags[1]: '--array' is set by compare itself (one array task per "
          "run, its log in the run folder); remove it",
  };
  EXPECT_EQ(got, expected);
}

TEST(ExperimentConfig, LabelsThatCollideAsFolderNamesAreErrors) {
  const std::string file = kFixtures + "/labels.yaml";
  try {
    ParseExperiment(
        "name: l\n"
        "sequences:\n"
        "  - { spec: synthetic:straight, label: \"a b\" }\n"
        "  - { spec: synthetic:loop, label: \"a/b\" }\n"
        "variants: [ ../../../pipelines/encoder-only.yaml ]\n",
        file, Registry());
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    EXPECT_EQ(e.diagnostics()[0].ToString(),
              file +
                  ":4:13: sequences[1]: label 'a/b' gives the same folder name 'a-b' as the label "
                  "'a b' on line 3; give one of them another label");
  }
}

TEST(ExperimentConfig, UnreadableFileIsAConfigError) {
  try {
    LoadExperiment(kFixtures + "/no-such-experiment.yaml", Registry());
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("no-such-experiment.yaml"), std::string::npos);
  }
}

TEST(ExperimentConfig, RelativeDatasetPathsResolveAgainstTheExperimentFolder) {
  const PluginRegistry& r = Registry();
  EXPECT_EQ(ResolveDatasetSpecPaths("kitti:../data/seq/06", "/x/exp", r), "kitti:/x/data/seq/06");
  EXPECT_EQ(ResolveDatasetSpecPaths("kitti:./06?on_error=skip", "/x/exp", r),
            "kitti:/x/exp/06?on_error=skip");
  EXPECT_EQ(ResolveDatasetSpecPaths("native:recorded/run1", "/x/exp", r),
            "native:/x/exp/recorded/run1");
  // A bare folder is a native dataset.
  EXPECT_EQ(ResolveDatasetSpecPaths("../recorded/run1", "/x/exp", r), "/x/recorded/run1");
  // Scenario names and absolute paths stay.
  EXPECT_EQ(ResolveDatasetSpecPaths("synthetic:straight?seed=2", "/x/exp", r),
            "synthetic:straight?seed=2");
  EXPECT_EQ(ResolveDatasetSpecPaths("kitti:/data/06", "/x/exp", r), "kitti:/data/06");

  // Through the parser: the spec that is run is the resolved one; the label is the folder name.
  const ExperimentConfig e = ParseExperiment(
      "name: k\n"
      "sequences: [ \"kitti:../../../../shared/data/kitti-odometry/sequences/06\" ]\n"
      "variants: [ ../../../pipelines/encoder-only.yaml ]\n",
      kFixtures + "/k.yaml", Registry());
  const std::string shared =
      std::filesystem::path(std::string(SB_SOURCE_DIR) + "/../shared").lexically_normal().string();
  EXPECT_EQ(e.sequences[0].resolved_spec, "kitti:" + shared + "/data/kitti-odometry/sequences/06");
  EXPECT_EQ(e.sequences[0].label, "06");
}

// paper_values: a paper's own figures per table, kept as written; each row has one cell per
// column, the table must be one the experiment lists, and the source is required.
TEST(ExperimentConfig, PaperValues) {
  const std::string file = kFixtures + "/paper.yaml";
  const std::string head =
      "name: p\n"
      "sequences: [ synthetic:lab-wall ]\n"
      "variants: [ ../../../pipelines/encoder-only.yaml ]\n"
      "tables: [ thesis_statistics, thesis_features ]\n";
  const ExperimentConfig e =
      ParseExperiment(head +
                          "paper_values:\n"
                          "  thesis_statistics:\n"
                          "    source: \"Thesis, Table 4\"\n"
                          "    columns: [Found, Used]\n"
                          "    rows: [[\"22,25\", \"\"], [\"25,08\", \"-\"]]\n",
                      file, Registry());
  ASSERT_EQ(e.paper_values.size(), 1u);
  const PaperValues& pv = e.paper_values.at(ExperimentTable::kThesisStatistics);
  EXPECT_EQ(pv.source, "Thesis, Table 4");
  EXPECT_EQ(pv.columns, (std::vector<std::string>{"Found", "Used"}));
  ASSERT_EQ(pv.rows.size(), 2u);
  EXPECT_EQ(pv.rows[0], (std::vector<std::string>{"22,25", ""}));
  EXPECT_EQ(pv.rows[1], (std::vector<std::string>{"25,08", "-"}));
  EXPECT_STREQ(ToString(ExperimentTable::kThesisFeatures), "thesis_features");

  std::vector<std::string> got;
  try {
    ParseExperiment(head +
                        "paper_values:\n"
                        "  thesis_statistics: { source: T4, columns: [a, b], rows: [[1, 2, 3]] }\n"
                        "  thesis_location: { source: T1, columns: [a], rows: [] }\n"
                        "  ate: { columns: [a], rows: [[1]] }\n"
                        "  thesis_features: { source: T3, columns: [a], rows: [[1]], nte: x }\n",
                    file, Registry());
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    for (const ConfigDiagnostic& d : e.diagnostics()) got.push_back(d.ToString());
  }
  const std::string f = file + ":";
  const std::vector<std::string> expected = {
      f + "6:60: paper_values.thesis_statistics.rows[0]: expected 2 cells (one per column), got 3",
      f + "7:3: paper_values.thesis_location: unknown table 'thesis_location'; did you mean "
          "'thesis_locations'?",
      f + "8:8: paper_values.ate.source: missing required key: expected the paper's name and "
          "table ('thesis, Table 4')",
      f + "9:61: paper_values.thesis_features.nte: unknown key; did you mean 'note'?",
  };
  EXPECT_EQ(got, expected);

  // Paper values for a table the experiment does not show are refused.
  try {
    ParseExperiment(head +
                        "paper_values:\n"
                        "  thesis_locations: { source: T1, columns: [a], rows: [[1]] }\n",
                    file, Registry());
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    EXPECT_EQ(e.diagnostics()[0].ToString(),
              f + "6:3: paper_values.thesis_locations: paper values for table 'thesis_locations', "
                  "which the experiment's tables do not list");
  }
}

TEST(ExperimentConfig, SafeFolderNames) {
  EXPECT_EQ(SafeFolderName("Experiment 1"), "Experiment-1");
  EXPECT_EQ(SafeFolderName("straight seed=1 frames=15"), "straight-seed=1-frames=15");
  EXPECT_EQ(SafeFolderName("../a//b c"), "a-b-c");
  EXPECT_EQ(SafeFolderName("///"), "run");
  EXPECT_EQ(SafeFolderName("KLT (25 features)"), "KLT-25-features");
}

TEST(ExperimentConfig, ShippedExperimentsValidate) {
  for (const char* name :
       {"kim-table1", "kim-scenes", "thesis-lab-wall", "kitti-06", "stereo-vo"}) {
    const std::string path =
        std::string(SB_SOURCE_DIR) + "/pipelines/experiments/" + name + ".yaml";
    ExperimentConfig e;
    ASSERT_NO_THROW(e = LoadExperiment(path, Registry())) << path;
    EXPECT_EQ(e.name, name);
    EXPECT_TRUE(e.render);
  }
  const ExperimentConfig kim = LoadExperiment(
      std::string(SB_SOURCE_DIR) + "/pipelines/experiments/kim-table1.yaml", Registry());
  ASSERT_EQ(kim.sequences.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(kim.sequences[i].dataset.params.GetInt("seed"), i + 1);
  }
  // Encoder, the paper's two methods, and the same two with the relative-increment EKF.
  ASSERT_EQ(kim.variants.size(), 5u);
  EXPECT_EQ(kim.variants[2].pipeline.stereo.size(), 2u);  // row_descriptor + block_matching
  EXPECT_EQ(kim.variants[4].pipeline.stereo.size(), 2u);
  // The paper's own Table 1 and Table 2 figures for its three methods on all five experiments.
  EXPECT_FALSE(kim.paper_figures.source.empty());
  for (const ExperimentSequence& s : kim.sequences) {
    for (const char* v : {"Encoder", "Feature Matching", "Proposed"}) {
      const PaperFigure* f = kim.paper_figures.Find(ExperimentTable::kPaperAxisErrors, s.label, v);
      ASSERT_NE(f, nullptr) << s.label << " " << v;
      EXPECT_EQ(f->values.size(), 6u) << s.label << " " << v;
    }
    EXPECT_NE(kim.paper_figures.Find(ExperimentTable::kFeatureCounts, s.label, "Proposed"),
              nullptr);
  }
  EXPECT_EQ(kim.paper_figures.Find(ExperimentTable::kPaperAxisErrors, "Experiment 1", "Encoder")
                ->values.at("x_max"),
            903);
}

}  // namespace
}  // namespace stereobench
