// Experiment YAML files: variants (pipelines) x sequences (dataset specs) -> one report.
//
//   name: kim-table1
//   description: ...                  # optional
//   sequences:                        # dataset specs, or {spec: ..., label: ...}
//     - synthetic:straight?seed=1
//     - { spec: "synthetic:straight?seed=2", label: "Experiment 2" }
//     - kitti:../data/kitti-odometry/sequences/06   # relative to the experiment file's folder
//   variants:                         # pipeline files relative to the experiment file's folder,
//     - ../encoder-only.yaml          # or {pipeline: ..., label: ...}
//     - { pipeline: ../kim-proposed.yaml, label: Proposed }
//   tables: [ paper_axis_errors, feature_counts, ate, rpe, runtime ]   # see ExperimentTable
//   repeats: 1                        # runs of every (variant, sequence), >= 1
//   render: true                      # off-screen renders of the first sequence's runs
//   paper_values: { thesis_statistics: {source: ..., columns: [...], rows: [[...]]} }  # below
//   executor: slurm                   # local (default) or slurm: where the runs run
//   slurm:                            # options of the Slurm executor (all optional)
//     partition: short                #   sbatch --partition
//     account: lab-robotics           #   sbatch --account
//     time_limit_s: 1800              #   per run: sbatch --time (whole minutes, rounded up)
//     memory_mb: 4096                 #   per run: sbatch --mem
//     cpus_per_task: 2                #   sbatch --cpus-per-task
//     max_running: 50                 #   runs at the same time (sbatch --array=...%50)
//     sbatch_flags: [ "--qos=normal" ]   # more sbatch options, each "--name" or "--name=value"
//   paper_figures:                    # optional: a paper's own published figures, printed
//     source: "Kim & Kim, Table 1"    #   beside ours in the paper's tables (never measured)
//     values:                         #   one entry per (table, sequence, variant)
//       - { table: paper_axis_errors, sequence: "Experiment 1", variant: Encoder,
//           x_average: 669, x_max: 903, x_rmse: 200, y_average: -3, y_max: 1, y_rmse: 1 }
//
// Errors are collected like pipeline errors (host/pipeline_config.h): every diagnostic names
// file:line:column and the dotted key ("sequences[2].label"); the errors of a variant's pipeline
// file follow, with their own positions. LoadExperiment throws ConfigError with all of them.
#ifndef STEREOBENCH_HOST_EXPERIMENT_CONFIG_H_
#define STEREOBENCH_HOST_EXPERIMENT_CONFIG_H_

#include "stereobench/host/catalog.h"
#include "stereobench/host/dataset_spec.h"
#include "stereobench/host/pipeline_config.h"

#include <map>
#include <string>
#include <vector>

namespace stereobench {

// The tables a report can hold.
enum class ExperimentTable {
  kPaperAxisErrors,   // "paper_axis_errors": Kim et al. Table 1 (x/y Average, Max, RMSE in mm)
  kFeatureCounts,     // "feature_counts": Kim et al. Table 2 (stereo-matched features)
  kAte,               // "ate": absolute trajectory error, SE(3) Umeyama
  kRpe,               // "rpe": relative pose error over 1 frame
  kKittiDrift,        // "kitti_drift": KITTI devkit drift
  kRuntime,           // "runtime": ms per frame per stage, fps
  kThesisLocations,   // "thesis_locations": thesis Tables 1/2 (true, odometry, estimate)
  kThesisStatistics,  // "thesis_statistics": thesis Table 4 (found, matched, tracked, used)
  kAteUnaligned,      // "ate_unaligned": absolute trajectory error from the common start
  kThesisFeatures,    // "thesis_features": thesis Table 3 (measured against true 3D positions)
};

// The YAML name of a table ("paper_axis_errors", ...).
const char* ToString(ExperimentTable table);
// Every table name, in the enum's order.
std::vector<std::string> ExperimentTableNames();

struct ExperimentSequence {
  std::string spec;           // as written in the file
  std::string resolved_spec;  // with a relative path resolved against the experiment's folder
  DatasetSpec dataset;        // resolved_spec, parsed and validated
  std::string label;          // for tables and plots: given, or derived from the spec
  std::string dir_name;       // the label made safe as a folder name (unique in the experiment)
  SourcePosition where;
};

struct ExperimentVariant {
  std::string pipeline_file;  // as written in the file
  std::string path;           // resolved against the experiment's folder
  PipelineConfig pipeline;    // loaded and validated
  std::string label;          // given, or the pipeline's name
  std::string dir_name;       // the label made safe as a folder name (unique in the experiment)
  SourcePosition where;
};

// A paper's own figures for one of the experiment's tables, as written in the experiment file
// (paper_values), printed beside the workbench's: never computed, never compared automatically.
//
//   paper_values:
//     thesis_statistics:
//       source: "thesis, Table 4"       # whose figures these are (required)
//       columns: [Found, Matched, Tracked, Used]
//       rows:                           # one list per row, as many cells as columns
//         - ["22,25", 16, "", ""]       # text as printed; "" for an empty cell
//       note: "..."                     # optional
struct PaperValues {
  std::string source;
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  std::string note;
  SourcePosition where;
};

// Where the runs of an experiment run (host/compare.h, host/slurm_executor.h).
enum class ExperimentExecutor { kLocal, kSlurm };
const char* ToString(ExperimentExecutor executor);  // "local", "slurm"

// The `slurm:` block of an experiment file; 0 / "" = not given (Slurm's defaults).
struct SlurmExecutorOptions {
  std::string partition;
  std::string account;
  double time_limit_s = 0.0;
  int64_t memory_mb = 0;
  int cpus_per_task = 0;
  int max_running = 0;
  std::vector<std::string> sbatch_flags;
};

// One entry of paper_figures.values: the figures a paper prints for one (table, sequence,
// variant) cell group. The keys a table takes are PaperFigureKeys(table).
struct PaperFigure {
  ExperimentTable table = ExperimentTable::kPaperAxisErrors;
  std::string sequence;  // a sequence label of the experiment
  std::string variant;   // a variant label of the experiment
  std::map<std::string, double> values;
  SourcePosition where;
};

struct PaperFigures {
  std::string source;  // which paper and table(s) they come from (required with values)
  std::vector<PaperFigure> values;
  // The entry for (table, sequence label, variant label), or null.
  const PaperFigure* Find(ExperimentTable table, const std::string& sequence,
                          const std::string& variant) const;
};

// The value keys paper_figures accepts for `table`: paper_axis_errors: x_average, x_max,
// x_rmse, y_average, y_max, y_rmse (mm, the paper's Table 1: Max is the signed maximum);
// feature_counts: points_per_frame. Empty for a table that shows no paper figures.
std::vector<std::string> PaperFigureKeys(ExperimentTable table);

struct ExperimentConfig {
  std::string file;
  std::string name;
  std::string description;
  std::vector<ExperimentSequence> sequences;  // at least one
  std::vector<ExperimentVariant> variants;    // at least one
  // Default when the key is absent: ate, rpe, runtime.
  std::vector<ExperimentTable> tables;
  int repeats = 1;      // >= 1
  bool render = false;  // render the first sequence's runs
  // The papers' own figures per table (key paper_values; each table at most once, and only for
  // a table the experiment lists).
  std::map<ExperimentTable, PaperValues> paper_values;
  ExperimentExecutor executor = ExperimentExecutor::kLocal;
  SlurmExecutorOptions slurm;
  // A paper's own figures keyed by (table, sequence, variant) (key paper_figures; empty when
  // absent), placed beside ours in the paper's tables.
  PaperFigures paper_figures;
};

// Parses and validates `path`: top-level keys name (string, required), description (string),
// sequences and variants (required, non-empty sequences), tables (a sequence of table names,
// each once), repeats (integer >= 1), render (bool), paper_values (above), paper_figures
// (source: string, values: a list of {table, sequence, variant, <PaperFigureKeys(table)>:
// number}, each (table, sequence, variant) once, labels of this experiment), executor (local
// or slurm), slurm (a mapping of the keys above: strings without spaces, positive numbers, a
// list of "--flag[=value]"); unknown keys are errors. Every pipeline is
// loaded (LoadPipeline) and every dataset spec parsed (ParseDatasetSpec) against `catalog`; their
// errors are reported at the entry's position. Labels must be unique, also as folder names.
// Throws ConfigError with every diagnostic, or Error(kConfig) when the file cannot be read.
ExperimentConfig LoadExperiment(const std::string& path, const PluginCatalog& catalog);

// The same from text; `file` names the file in messages, and relative paths resolve against its
// folder.
ExperimentConfig ParseExperiment(const std::string& text, const std::string& file,
                                 const PluginCatalog& catalog);

// `spec` with its location made absolute against `base_dir` when it is a relative path: the
// location of a spec `NAME:LOCATION?query` whose NAME is an installed source plugin and whose
// LOCATION starts with "./" or "../" or contains '/', or a bare spec that is such a path (a
// native folder). Scenario names (`synthetic:straight`) and absolute paths are kept as they are.
std::string ResolveDatasetSpecPaths(const std::string& spec, const std::string& base_dir,
                                    const PluginCatalog& catalog);

// A label made safe as a folder name: runs of characters other than [A-Za-z0-9._=+-] become one
// '-', leading and trailing '-' and '.' are dropped; "run" when nothing is left.
std::string SafeFolderName(const std::string& label);

// The label of a spec when none is given: a path's last component ("06"), else the location and
// the query's values ("straight seed=1 frames=15").
std::string DefaultSequenceLabel(const DatasetSpec& spec);

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_EXPERIMENT_CONFIG_H_
