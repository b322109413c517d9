#include "stereobench/host/experiment_config.h"

#include "stereobench/host/atomic_file.h"
#include "stereobench/host/loader.h"
#include "yaml_diagnostics.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>

namespace stereobench {

namespace {

namespace fs = std::filesystem;

// Every table with its YAML name: looked up by name (TableByName), never by the enum's position.
struct TableName {
  ExperimentTable table;
  const char* name;
};
constexpr std::array<TableName, 10> kTableNames = {{
    {ExperimentTable::kPaperAxisErrors, "paper_axis_errors"},
    {ExperimentTable::kFeatureCounts, "feature_counts"},
    {ExperimentTable::kAte, "ate"},
    {ExperimentTable::kRpe, "rpe"},
    {ExperimentTable::kKittiDrift, "kitti_drift"},
    {ExperimentTable::kRuntime, "runtime"},
    {ExperimentTable::kThesisLocations, "thesis_locations"},
    {ExperimentTable::kThesisStatistics, "thesis_statistics"},
    {ExperimentTable::kAteUnaligned, "ate_unaligned"},
    {ExperimentTable::kThesisFeatures, "thesis_features"},
}};

// The table named `name` (lower case), or none.
std::optional<ExperimentTable> TableByName(const std::string& name) {
  for (const TableName& t : kTableNames) {
    if (name == t.name) return t.table;
  }
  return std::nullopt;
}

constexpr std::array<const char*, 11> kTopLevelKeys = {
    "name",   "description",  "sequences",     "variants", "tables", "repeats",
    "render", "paper_values", "paper_figures", "executor", "slurm"};

constexpr std::array<const char*, 7> kSlurmKeys = {"partition",   "account",       "time_limit_s",
                                                   "memory_mb",   "cpus_per_task", "max_running",
                                                   "sbatch_flags"};

using internal::DidYouMean;
using internal::Found;
using internal::Join;

bool IsRelativePath(const std::string& location) {
  if (location.empty() || location[0] == '/' || location[0] == '~') return false;
  return location.rfind("./", 0) == 0 || location.rfind("../", 0) == 0 ||
         location.find('/') != std::string::npos;
}

std::string Absolute(const std::string& base_dir, const std::string& relative) {
  return (fs::path(base_dir) / relative).lexically_normal().string();
}

class ExperimentParser : public internal::YamlDiagnosticParser {
 public:
  ExperimentParser(std::string file, const PluginCatalog& catalog)
      : YamlDiagnosticParser(std::move(file)), catalog_(catalog) {
    base_dir_ = fs::path(file_).parent_path().string();
    if (base_dir_.empty()) base_dir_ = ".";
  }

  ExperimentConfig Parse(const std::string& text);

 private:
  void Report(const YAML::Mark& mark, std::string key, std::string message) override {
    YamlDiagnosticParser::Report(mark, std::move(key), std::move(message));
    anchors_.emplace_back(diagnostics_.back().where.line, diagnostics_.back().where.column);
  }
  // Diagnostics in the order of the experiment file; a pipeline's follow its variant entry.
  std::vector<ConfigDiagnostic> SortedDiagnostics() {
    std::vector<size_t> order(diagnostics_.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return anchors_[a] < anchors_[b]; });
    std::vector<ConfigDiagnostic> out;
    for (size_t i : order) out.push_back(std::move(diagnostics_[i]));
    return out;
  }
  std::optional<std::string> NonEmptyString(const YAML::Mark& mark, const YAML::Node& value,
                                            const std::string& dotted);
  // An entry of `sequences` / `variants`: a scalar, or a mapping of `main_key` and `label`.
  // Returns false when it is malformed (reported).
  bool ParseEntry(const YAML::Node& item, const std::string& dotted, const char* main_key,
                  std::string* value, YAML::Mark* value_mark, std::string* label);
  void ParseSequences(const YAML::Node& key, const YAML::Node& value, ExperimentConfig* config);
  void ParseVariants(const YAML::Node& key, const YAML::Node& value, ExperimentConfig* config);
  void ParseTables(const YAML::Node& key, const YAML::Node& value, ExperimentConfig* config);
  void ParsePaperValues(const YAML::Node& key, const YAML::Node& value, ExperimentConfig* config);
  void ParseSlurm(const YAML::Node& key, const YAML::Node& value, SlurmExecutorOptions* slurm);
  void ParsePaperFigures(const YAML::Node& key, const YAML::Node& value, ExperimentConfig* config);
  // After sequences and variants: every paper figure names labels of this experiment.
  void CheckPaperFigureLabels(const ExperimentConfig& config);
  // Reports labels (or their folder names) given twice.
  template <class T>
  void CheckUnique(const std::vector<T>& items, const char* list);

  std::string base_dir_;
  const PluginCatalog& catalog_;
  std::vector<std::pair<int, int>> anchors_;  // per diagnostic: (line, column) it sorts by
  // Per accepted entry: where it is and its dotted key, for the label checks.
  std::vector<YAML::Mark> sequence_marks_, variant_marks_;
  std::vector<std::string> sequence_keys_, variant_keys_;
  std::map<ExperimentTable, YAML::Mark> paper_marks_;  // where each table's paper values are
  // Per paper figure: where its sequence and variant labels are, and its dotted key.
  std::vector<YAML::Mark> figure_sequence_marks_, figure_variant_marks_;
  std::vector<std::string> figure_keys_;
};

std::optional<std::string> ExperimentParser::NonEmptyString(const YAML::Mark& mark,
                                                            const YAML::Node& value,
                                                            const std::string& dotted) {
  if (!value.IsScalar() || value.Scalar().empty()) {
    Report(mark, dotted, "expected a non-empty string, got " + Found(value));
    return std::nullopt;
  }
  return value.Scalar();
}

bool ExperimentParser::ParseEntry(const YAML::Node& item, const std::string& dotted,
                                  const char* main_key, std::string* value, YAML::Mark* value_mark,
                                  std::string* label) {
  *value_mark = item.Mark();
  if (item.IsScalar()) {
    const auto s = NonEmptyString(item.Mark(), item, dotted);
    if (s) *value = *s;
    return s.has_value();
  }
  if (!item.IsMap()) {
    Report(item.Mark(), dotted,
           "expected a string or a mapping {" + std::string(main_key) + ": ..., label: ...}, got " +
               Found(item));
    return false;
  }
  bool ok = true, has_main = false;
  for (const auto& [k, v] : Entries(item, dotted)) {
    const std::string& name = k.Scalar();
    const std::string sub = dotted + "." + name;
    if (name == main_key) {
      has_main = true;
      *value_mark = ValueMark(k, v);
      const auto s = NonEmptyString(*value_mark, v, sub);
      if (s) *value = *s;
      ok &= s.has_value();
    } else if (name == "label") {
      const auto s = NonEmptyString(ValueMark(k, v), v, sub);
      if (s) *label = *s;
      ok &= s.has_value();
    } else {
      const std::vector<std::string> known = {main_key, "label"};
      const std::string hint = DidYouMean(name, known);
      Report(k.Mark(), sub,
             "unknown key" + (hint.empty() ? " (expected " + Join(known) + ")" : hint));
      ok = false;
    }
  }
  if (!has_main) {
    Report(item.Mark(), dotted, "missing key '" + std::string(main_key) + "'");
    return false;
  }
  return ok;
}

void ExperimentParser::ParseSequences(const YAML::Node& key, const YAML::Node& value,
                                      ExperimentConfig* config) {
  if (!value.IsSequence() || value.size() == 0) {
    Report(ValueMark(key, value), "sequences",
           "expected a non-empty list of dataset specs, got " +
               (value.IsSequence() ? std::string("an empty sequence") : Found(value)));
    return;
  }
  for (size_t i = 0; i < value.size(); ++i) {
    const std::string dotted = "sequences[" + std::to_string(i) + "]";
    std::string spec, label;
    YAML::Mark mark;
    if (!ParseEntry(value[i], dotted, "spec", &spec, &mark, &label)) continue;
    ExperimentSequence s;
    s.spec = spec;
    s.where = Position(mark);
    s.resolved_spec = ResolveDatasetSpecPaths(spec, base_dir_, catalog_);
    try {
      s.dataset = ParseDatasetSpec(s.resolved_spec, catalog_);
    } catch (const Error& e) {
      Report(mark, dotted + (value[i].IsMap() ? ".spec" : ""), e.what());
      continue;
    }
    s.label = label.empty() ? DefaultSequenceLabel(s.dataset) : label;
    s.dir_name = SafeFolderName(s.label);
    config->sequences.push_back(std::move(s));
    sequence_marks_.push_back(mark);
    sequence_keys_.push_back(dotted);
  }
}

void ExperimentParser::ParseVariants(const YAML::Node& key, const YAML::Node& value,
                                     ExperimentConfig* config) {
  if (!value.IsSequence() || value.size() == 0) {
    Report(ValueMark(key, value), "variants",
           "expected a non-empty list of pipeline files, got " +
               (value.IsSequence() ? std::string("an empty sequence") : Found(value)));
    return;
  }
  for (size_t i = 0; i < value.size(); ++i) {
    const std::string dotted = "variants[" + std::to_string(i) + "]";
    std::string file, label;
    YAML::Mark mark;
    if (!ParseEntry(value[i], dotted, "pipeline", &file, &mark, &label)) continue;
    const std::string key_name = dotted + (value[i].IsMap() ? ".pipeline" : "");
    ExperimentVariant v;
    v.pipeline_file = file;
    v.path = file[0] == '/' ? file : Absolute(base_dir_, file);
    v.where = Position(mark);
    std::error_code ec;
    if (!fs::is_regular_file(v.path, ec)) {
      Report(mark, key_name,
             "pipeline file '" + v.path +
                 "' not found (relative paths are read from the experiment file's folder, " +
                 base_dir_ + ")");
      continue;
    }
    try {
      v.pipeline = LoadPipeline(v.path, catalog_);
    } catch (const ConfigError& e) {
      Report(mark, key_name,
             "pipeline '" + file + "' has " + std::to_string(e.diagnostics().size()) +
                 " error(s), listed below");
      for (const ConfigDiagnostic& d : e.diagnostics()) {
        diagnostics_.push_back(d);
        anchors_.push_back(anchors_.back());
      }
      continue;
    } catch (const Error& e) {
      Report(mark, key_name, e.what());
      continue;
    }
    v.label = label.empty() ? v.pipeline.name : label;
    v.dir_name = SafeFolderName(v.label);
    config->variants.push_back(std::move(v));
    variant_marks_.push_back(mark);
    variant_keys_.push_back(dotted);
  }
}

void ExperimentParser::ParseTables(const YAML::Node& key, const YAML::Node& value,
                                   ExperimentConfig* config) {
  const std::vector<std::string> names = ExperimentTableNames();
  if (!value.IsSequence()) {
    Report(ValueMark(key, value), "tables",
           "expected a list of table names (" + Join(names) + "), got " + Found(value));
    return;
  }
  std::map<std::string, int> first_line;
  for (size_t i = 0; i < value.size(); ++i) {
    const std::string dotted = "tables[" + std::to_string(i) + "]";
    const YAML::Node& item = value[i];
    if (!item.IsScalar()) {
      Report(item.Mark(), dotted,
             "expected a table name (" + Join(names) + "), got " + Found(item));
      continue;
    }
    std::string name = item.Scalar();
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    const std::optional<ExperimentTable> table = TableByName(name);
    if (!table) {
      const std::string hint = DidYouMean(name, names);
      Report(item.Mark(), dotted,
             "unknown table '" + item.Scalar() + "'" +
                 (hint.empty() ? " (expected one of " + Join(names) + ")" : hint));
      continue;
    }
    const int line = Position(item.Mark()).line;
    if (!first_line.emplace(name, line).second) {
      Report(item.Mark(), dotted,
             "table '" + name + "' listed twice (first on line " +
                 std::to_string(first_line[name]) + ")");
      continue;
    }
    config->tables.push_back(*table);
  }
}

void ExperimentParser::ParsePaperValues(const YAML::Node& key, const YAML::Node& value,
                                        ExperimentConfig* config) {
  const std::vector<std::string> names = ExperimentTableNames();
  if (!value.IsMap()) {
    Report(ValueMark(key, value), "paper_values",
           "expected a mapping of table names to a paper's figures, got " + Found(value));
    return;
  }
  for (const auto& [table_key, table] : Entries(value, "paper_values")) {
    const std::string name = table_key.Scalar();
    const std::string dotted = "paper_values." + name;
    const std::optional<ExperimentTable> named = TableByName(name);
    if (!named) {
      const std::string hint = DidYouMean(name, names);
      Report(table_key.Mark(), dotted,
             "unknown table '" + name + "'" +
                 (hint.empty() ? " (expected one of " + Join(names) + ")" : hint));
      continue;
    }
    if (!table.IsMap()) {
      Report(ValueMark(table_key, table), dotted,
             "expected a mapping with source, columns and rows, got " + Found(table));
      continue;
    }
    PaperValues pv;
    pv.where = Position(ValueMark(table_key, table));
    bool has_source = false, has_columns = false, has_rows = false, ok = true;
    YAML::Node rows_node;
    YAML::Mark rows_mark;
    for (const auto& [k, v] : Entries(table, dotted)) {
      const std::string field = k.Scalar();
      const std::string at = dotted + "." + field;
      if (field == "source" || field == "note") {
        if (!v.IsScalar() || (field == "source" && v.Scalar().empty())) {
          Report(ValueMark(k, v), at, "expected a non-empty string, got " + Found(v));
          ok = false;
        } else {
          (field == "source" ? pv.source : pv.note) = v.Scalar();
          has_source = has_source || field == "source";
        }
      } else if (field == "columns") {
        has_columns = true;
        if (!v.IsSequence() || v.size() == 0) {
          Report(ValueMark(k, v), at,
                 "expected a non-empty list of column headers, got " + Found(v));
          ok = false;
          continue;
        }
        for (size_t i = 0; i < v.size(); ++i) {
          if (!v[i].IsScalar()) {
            Report(v[i].Mark(), at + "[" + std::to_string(i) + "]",
                   "expected a column header, got " + Found(v[i]));
            ok = false;
          } else {
            pv.columns.push_back(v[i].Scalar());
          }
        }
      } else if (field == "rows") {
        has_rows = true;
        rows_node = v;
        rows_mark = ValueMark(k, v);
      } else {
        const std::vector<std::string> known = {"source", "columns", "rows", "note"};
        const std::string hint = DidYouMean(field, known);
        Report(k.Mark(), at,
               "unknown key" + (hint.empty() ? " (expected one of " + Join(known) + ")" : hint));
        ok = false;
      }
    }
    if (has_rows) {
      if (!rows_node.IsSequence()) {
        Report(rows_mark, dotted + ".rows",
               "expected a list of rows (lists of cells), got " + Found(rows_node));
        ok = false;
      } else {
        for (size_t r = 0; r < rows_node.size(); ++r) {
          const YAML::Node& row = rows_node[r];
          const std::string at = dotted + ".rows[" + std::to_string(r) + "]";
          if (!row.IsSequence()) {
            Report(row.Mark(), at, "expected a list of cells, got " + Found(row));
            ok = false;
            continue;
          }
          if (has_columns && row.size() != pv.columns.size()) {
            Report(row.Mark(), at,
                   "expected " + std::to_string(pv.columns.size()) +
                       " cells (one per column), "
                       "got " +
                       std::to_string(row.size()));
            ok = false;
            continue;
          }
          std::vector<std::string> cells;
          for (size_t c = 0; c < row.size(); ++c) {
            if (!row[c].IsScalar() && !row[c].IsNull()) {
              Report(row[c].Mark(), at + "[" + std::to_string(c) + "]",
                     "expected a number or text, got " + Found(row[c]));
              ok = false;
            }
            cells.push_back(row[c].IsScalar() ? row[c].Scalar() : "");
          }
          pv.rows.push_back(std::move(cells));
        }
      }
    }
    const std::pair<bool, const char*> required[] = {
        {has_source, "source"}, {has_columns, "columns"}, {has_rows, "rows"}};
    for (const auto& [present, what] : required) {
      if (!present) {
        Report(table.Mark(), dotted + "." + what,
               std::string("missing required key: expected the paper's ") +
                   (std::string(what) == "source" ? "name and table ('thesis, Table 4')" : what));
        ok = false;
      }
    }
    const ExperimentTable t = *named;
    if (ok) {
      config->paper_values[t] = std::move(pv);
      paper_marks_[t] = table_key.Mark();
    }
  }
}

void ExperimentParser::ParseSlurm(const YAML::Node& key, const YAML::Node& value,
                                  SlurmExecutorOptions* slurm) {
  const std::vector<std::string> known(kSlurmKeys.begin(), kSlurmKeys.end());
  if (!value.IsMap()) {
    Report(ValueMark(key, value), "slurm",
           "expected a mapping of Slurm options (" + Join(known) + "), got " + Found(value));
    return;
  }
  // A word that goes into an sbatch option as it is: no spaces, quotes or control characters.
  const auto word = [&](const YAML::Mark& mark, const YAML::Node& v, const std::string& dotted,
                        std::string* out) {
    const auto s = NonEmptyString(mark, v, dotted);
    if (!s) return false;
    for (unsigned char c : *s) {
      if (c <= ' ' || c == '"' || c == '\'' || c == '\\' || c == 0x7f) {
        Report(mark, dotted,
               "expected a word without spaces, quotes or control characters, got " + Found(v));
        return false;
      }
    }
    *out = *s;
    return true;
  };
  const auto integer = [&](const YAML::Mark& mark, const YAML::Node& v, const std::string& dotted,
                           int64_t max, int64_t* out) {
    char* end = nullptr;
    const std::string s = v.IsScalar() ? v.Scalar() : "";
    const long long n = std::strtoll(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || n < 1 || n > max) {
      Report(mark, dotted,
             "expected an integer in [1, " + std::to_string(max) + "], got " + Found(v));
      return false;
    }
    *out = n;
    return true;
  };
  for (const auto& [k, v] : Entries(value, "slurm")) {
    const std::string& name = k.Scalar();
    const std::string dotted = "slurm." + name;
    const YAML::Mark mark = ValueMark(k, v);
    int64_t n = 0;
    if (name == "partition") {
      word(mark, v, dotted, &slurm->partition);
    } else if (name == "account") {
      word(mark, v, dotted, &slurm->account);
    } else if (name == "time_limit_s") {
      char* end = nullptr;
      const std::string s = v.IsScalar() ? v.Scalar() : "";
      const double t = std::strtod(s.c_str(), &end);
      if (s.empty() || *end != '\0' || !(t > 0) || t > 365.0 * 86400) {
        Report(mark, dotted, "expected a number of seconds in (0, 31536000], got " + Found(v));
      } else {
        slurm->time_limit_s = t;
      }
    } else if (name == "memory_mb") {
      if (integer(mark, v, dotted, int64_t{1} << 40, &n)) slurm->memory_mb = n;
    } else if (name == "cpus_per_task") {
      if (integer(mark, v, dotted, 4096, &n)) slurm->cpus_per_task = static_cast<int>(n);
    } else if (name == "max_running") {
      if (integer(mark, v, dotted, 1000000, &n)) slurm->max_running = static_cast<int>(n);
    } else if (name == "sbatch_flags") {
      if (!v.IsSequence()) {
        Report(mark, dotted,
               "expected a list of sbatch options (\"--qos=normal\"), got " + Found(v));
        continue;
      }
      for (size_t i = 0; i < v.size(); ++i) {
        const std::string item_key = dotted + "[" + std::to_string(i) + "]";
        std::string flag;
        if (!word(v[i].Mark(), v[i], item_key, &flag)) continue;
        if (flag.rfind("--", 0) != 0 || flag.size() < 3) {
          Report(
              v[i].Mark(), item_key,
              "expected a long sbatch option \"--name\" or \"--name=value\", got " + Found(v[i]));
          continue;
        }
        static const char* kOwn[] = {"--array", "--output", "--error", "--parsable", "--wrap"};
        const std::string flag_name = flag.substr(0, flag.find('='));
        if (std::find(std::begin(kOwn), std::end(kOwn), flag_name) != std::end(kOwn)) {
          Report(v[i].Mark(), item_key,
                 "'" + flag_name +
                     "' is set by compare itself (one array task per run, its log "
                     "in the run folder); remove it");
          continue;
        }
        slurm->sbatch_flags.push_back(flag);
      }
    } else {
      const std::string hint = DidYouMean(name, known);
      Report(k.Mark(), dotted,
             "unknown key" + (hint.empty() ? " (expected one of " + Join(known) + ")" : hint));
    }
  }
}

void ExperimentParser::ParsePaperFigures(const YAML::Node& key, const YAML::Node& value,
                                         ExperimentConfig* config) {
  if (!value.IsMap()) {
    Report(ValueMark(key, value), "paper_figures",
           "expected a mapping {source: ..., values: [...]}, got " + Found(value));
    return;
  }
  bool has_source = false, has_values = false;
  for (const auto& [k, v] : Entries(value, "paper_figures")) {
    const std::string& name = k.Scalar();
    const std::string dotted = "paper_figures." + name;
    if (name == "source") {
      has_source = true;
      config->paper_figures.source = NonEmptyString(ValueMark(k, v), v, dotted).value_or("");
    } else if (name == "values") {
      has_values = true;
      if (!v.IsSequence()) {
        Report(ValueMark(k, v), dotted, "expected a list of figure entries, got " + Found(v));
        continue;
      }
      for (size_t i = 0; i < v.size(); ++i) {
        const std::string entry_key = dotted + "[" + std::to_string(i) + "]";
        const YAML::Node& item = v[i];
        if (!item.IsMap()) {
          Report(item.Mark(), entry_key,
                 "expected a mapping {table: ..., sequence: ..., variant: ..., <figure>: <number>"
                 "}, got " +
                     Found(item));
          continue;
        }
        PaperFigure f;
        f.where = Position(item.Mark());
        bool ok = true, has_table = false;
        YAML::Mark sequence_mark = item.Mark(), variant_mark = item.Mark();
        std::vector<std::pair<YAML::Node, YAML::Node>> numbers;
        for (const auto& [ik, iv] : Entries(item, entry_key)) {
          const std::string& field = ik.Scalar();
          const std::string sub = entry_key + "." + field;
          if (field == "table") {
            has_table = true;
            std::string t = iv.IsScalar() ? iv.Scalar() : "";
            std::transform(t.begin(), t.end(), t.begin(),
                           [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
            const std::optional<ExperimentTable> table = TableByName(t);
            if (!table || PaperFigureKeys(*table).empty()) {
              Report(ValueMark(ik, iv), sub,
                     "expected a table that shows paper figures (paper_axis_errors, "
                     "feature_counts), got " +
                         Found(iv));
              ok = false;
            } else {
              f.table = *table;
            }
          } else if (field == "sequence" || field == "variant") {
            const auto label = NonEmptyString(ValueMark(ik, iv), iv, sub);
            ok &= label.has_value();
            (field == "sequence" ? f.sequence : f.variant) = label.value_or("");
            (field == "sequence" ? sequence_mark : variant_mark) = ValueMark(ik, iv);
          } else {
            numbers.emplace_back(ik, iv);
          }
        }
        if (!has_table) {
          Report(item.Mark(), entry_key, "missing key 'table'");
          ok = false;
        }
        if (f.sequence.empty() && ok) {
          Report(item.Mark(), entry_key, "missing key 'sequence' (a sequence label)");
          ok = false;
        }
        if (f.variant.empty() && ok) {
          Report(item.Mark(), entry_key, "missing key 'variant' (a variant label)");
          ok = false;
        }
        if (!ok) continue;
        const std::vector<std::string> allowed = PaperFigureKeys(f.table);
        for (const auto& [nk, nv] : numbers) {
          const std::string& field = nk.Scalar();
          const std::string sub = entry_key + "." + field;
          if (std::find(allowed.begin(), allowed.end(), field) == allowed.end()) {
            const std::string hint = DidYouMean(field, allowed);
            Report(nk.Mark(), sub,
                   "unknown figure for table " + std::string(ToString(f.table)) +
                       (hint.empty() ? " (expected " + Join(allowed) + ")" : hint));
            ok = false;
            continue;
          }
          char* end = nullptr;
          const std::string text = nv.IsScalar() ? nv.Scalar() : "";
          const double number = std::strtod(text.c_str(), &end);
          if (text.empty() || *end != '\0' || !std::isfinite(number)) {
            Report(ValueMark(nk, nv), sub, "expected a number, got " + Found(nv));
            ok = false;
            continue;
          }
          f.values[field] = number;
        }
        if (!ok) continue;
        if (f.values.empty()) {
          Report(item.Mark(), entry_key, "no figures: expected some of " + Join(allowed));
          continue;
        }
        if (const PaperFigure* twice = config->paper_figures.Find(f.table, f.sequence, f.variant)) {
          Report(item.Mark(), entry_key,
                 "table " + std::string(ToString(f.table)) + ", sequence '" + f.sequence +
                     "', variant '" + f.variant + "' has figures on line " +
                     std::to_string(twice->where.line) + " already");
          continue;
        }
        config->paper_figures.values.push_back(std::move(f));
        figure_sequence_marks_.push_back(sequence_mark);
        figure_variant_marks_.push_back(variant_mark);
        figure_keys_.push_back(entry_key);
      }
    } else {
      const std::vector<std::string> known = {"source", "values"};
      const std::string hint = DidYouMean(name, known);
      Report(k.Mark(), dotted,
             "unknown key" + (hint.empty() ? " (expected " + Join(known) + ")" : hint));
    }
  }
  if (has_values && !has_source) {
    Report(value.Mark(), "paper_figures.source",
           "missing key: say which paper and table the figures come from");
  }
}

void ExperimentParser::CheckPaperFigureLabels(const ExperimentConfig& config) {
  const std::vector<PaperFigure>& figures = config.paper_figures.values;
  for (size_t i = 0; i < figures.size(); ++i) {
    std::vector<std::string> sequences, variants;
    for (const ExperimentSequence& s : config.sequences) sequences.push_back(s.label);
    for (const ExperimentVariant& v : config.variants) variants.push_back(v.label);
    if (std::find(sequences.begin(), sequences.end(), figures[i].sequence) == sequences.end()) {
      Report(figure_sequence_marks_[i], figure_keys_[i] + ".sequence",
             "no sequence is labelled '" + figures[i].sequence + "' (labels: " + Join(sequences) +
                 ")");
    }
    if (std::find(variants.begin(), variants.end(), figures[i].variant) == variants.end()) {
      Report(
          figure_variant_marks_[i], figure_keys_[i] + ".variant",
          "no variant is labelled '" + figures[i].variant + "' (labels: " + Join(variants) + ")");
    }
  }
}

template <class T>
void ExperimentParser::CheckUnique(const std::vector<T>& items, const char* list) {
  const bool sequences = std::string(list) == "sequences";
  const std::vector<YAML::Mark>& marks = sequences ? sequence_marks_ : variant_marks_;
  const std::vector<std::string>& keys = sequences ? sequence_keys_ : variant_keys_;
  std::map<std::string, size_t> by_folder;
  for (size_t i = 0; i < items.size(); ++i) {
    const auto [it, inserted] = by_folder.emplace(items[i].dir_name, i);
    if (inserted) continue;
    const T& first = items[it->second];
    Report(
        marks[i], keys[i],
        "label '" + items[i].label + "' " +
            (first.label == items[i].label ? "is also the label of the entry on line "
                                           : "gives the same folder name '" + items[i].dir_name +
                                                 "' as the label '" + first.label + "' on line ") +
            std::to_string(first.where.line) + "; give one of them another label");
  }
}

ExperimentConfig ExperimentParser::Parse(const std::string& text) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    Report(e.mark, "", "malformed YAML: " + e.msg);
    throw ConfigError(std::move(diagnostics_));
  }
  const std::vector<std::string> known(kTopLevelKeys.begin(), kTopLevelKeys.end());
  if (!root.IsMap()) {
    Report(root.Mark(), "",
           "expected a mapping of experiment keys (" + Join(known) + "), got " + Found(root));
    throw ConfigError(std::move(diagnostics_));
  }
  ExperimentConfig config;
  config.file = file_;
  bool has_name = false, has_sequences = false, has_variants = false, has_tables = false;
  for (const auto& [key, value] : Entries(root, "")) {
    const std::string& k = key.Scalar();
    const YAML::Mark mark = ValueMark(key, value);
    if (k == "name") {
      has_name = true;
      config.name = NonEmptyString(mark, value, k).value_or("");
    } else if (k == "description") {
      if (!value.IsScalar()) {
        Report(mark, k, "expected a string, got " + Found(value));
      } else {
        config.description = value.Scalar();
      }
    } else if (k == "sequences") {
      has_sequences = true;
      ParseSequences(key, value, &config);
    } else if (k == "variants") {
      has_variants = true;
      ParseVariants(key, value, &config);
    } else if (k == "tables") {
      has_tables = true;
      ParseTables(key, value, &config);
    } else if (k == "repeats") {
      char* end = nullptr;
      const std::string s = value.IsScalar() ? value.Scalar() : "";
      const long n = std::strtol(s.c_str(), &end, 10);
      if (s.empty() || *end != '\0' || n < 1 || n > 1000) {
        Report(mark, k, "expected an integer in [1, 1000], got " + Found(value));
      } else {
        config.repeats = static_cast<int>(n);
      }
    } else if (k == "paper_values") {
      ParsePaperValues(key, value, &config);
    } else if (k == "paper_figures") {
      ParsePaperFigures(key, value, &config);
    } else if (k == "render") {
      bool b = false;
      if (!value.IsScalar() || !YAML::convert<bool>::decode(value, b)) {
        Report(mark, k, "expected true or false, got " + Found(value));
      } else {
        config.render = b;
      }
    } else if (k == "executor") {
      const std::string s = value.IsScalar() ? value.Scalar() : "";
      if (s == "local") {
        config.executor = ExperimentExecutor::kLocal;
      } else if (s == "slurm") {
        config.executor = ExperimentExecutor::kSlurm;
      } else {
        Report(mark, k, "expected local or slurm, got " + Found(value));
      }
    } else if (k == "slurm") {
      ParseSlurm(key, value, &config.slurm);
    } else {
      const std::string hint = DidYouMean(k, known);
      Report(key.Mark(), k,
             "unknown key" + (hint.empty() ? " (expected one of " + Join(known) + ")" : hint));
    }
  }
  if (!has_name) {
    Report(root.Mark(), "name", "missing required key: expected the experiment's name");
  }
  if (!has_sequences) {
    Report(root.Mark(), "sequences", "missing required key: expected a list of dataset specs");
  }
  if (!has_variants) {
    Report(root.Mark(), "variants", "missing required key: expected a list of pipeline files");
  }
  if (!has_tables) {
    config.tables = {ExperimentTable::kAte, ExperimentTable::kRpe, ExperimentTable::kRuntime};
  }
  CheckUnique(config.sequences, "sequences");
  CheckUnique(config.variants, "variants");
  for (const auto& [table, values] : config.paper_values) {
    if (std::find(config.tables.begin(), config.tables.end(), table) == config.tables.end()) {
      Report(paper_marks_[table], std::string("paper_values.") + ToString(table),
             std::string("paper values for table '") + ToString(table) +
                 "', which the experiment's tables do not list");
    }
  }
  CheckPaperFigureLabels(config);
  if (!diagnostics_.empty()) throw ConfigError(SortedDiagnostics());
  return config;
}

}  // namespace

const char* ToString(ExperimentExecutor executor) {
  return executor == ExperimentExecutor::kSlurm ? "slurm" : "local";
}

const char* ToString(ExperimentTable table) {
  for (const TableName& t : kTableNames) {
    if (t.table == table) return t.name;
  }
  return "unknown";
}

std::vector<std::string> PaperFigureKeys(ExperimentTable table) {
  switch (table) {
    case ExperimentTable::kPaperAxisErrors:
      return {"x_average", "x_max", "x_rmse", "y_average", "y_max", "y_rmse"};
    case ExperimentTable::kFeatureCounts:
      return {"points_per_frame"};
    default:
      return {};
  }
}

const PaperFigure* PaperFigures::Find(ExperimentTable table, const std::string& sequence,
                                      const std::string& variant) const {
  for (const PaperFigure& f : values) {
    if (f.table == table && f.sequence == sequence && f.variant == variant) return &f;
  }
  return nullptr;
}

std::vector<std::string> ExperimentTableNames() {
  std::vector<std::string> names;
  for (const TableName& t : kTableNames) names.push_back(t.name);
  return names;
}

std::string ResolveDatasetSpecPaths(const std::string& spec, const std::string& base_dir,
                                    const PluginCatalog& catalog) {
  const size_t name_end = spec.find_first_of(":?");
  const bool names_source = name_end != std::string::npos &&
                            catalog.Find(SB_KIND_SOURCE, spec.substr(0, name_end)) != nullptr;
  if (!names_source) return IsRelativePath(spec) ? Absolute(base_dir, spec) : spec;
  if (spec[name_end] != ':') return spec;
  const size_t query_start = spec.find('?', name_end);
  const size_t location_end = query_start == std::string::npos ? spec.size() : query_start;
  const std::string location = spec.substr(name_end + 1, location_end - name_end - 1);
  if (!IsRelativePath(location)) return spec;
  return spec.substr(0, name_end + 1) + Absolute(base_dir, location) + spec.substr(location_end);
}

std::string SafeFolderName(const std::string& label) {
  std::string out;
  for (char c : label) {
    const bool safe = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' ||
                      c == '=' || c == '+' || c == '-';
    if (safe) {
      out += c;
    } else if (out.empty() || out.back() != '-') {
      out += '-';
    }
  }
  const size_t begin = out.find_first_not_of("-.");
  if (begin == std::string::npos) return "run";
  const size_t end = out.find_last_not_of("-.");
  return out.substr(begin, end - begin + 1);
}

std::string DefaultSequenceLabel(const DatasetSpec& spec) {
  const std::string& loc = spec.location;
  if (loc.find('/') != std::string::npos) {
    std::string trimmed = loc;
    while (trimmed.size() > 1 && trimmed.back() == '/') trimmed.pop_back();
    const std::string last = fs::path(trimmed).filename().string();
    if (!last.empty()) return last;
  }
  std::string label = loc.empty() ? spec.source_plugin : loc;
  const size_t q = spec.text.find('?');
  if (q != std::string::npos) {
    std::string query = spec.text.substr(q + 1);
    std::replace(query.begin(), query.end(), '&', ' ');
    label += " " + query;
  }
  return label;
}

ExperimentConfig ParseExperiment(const std::string& text, const std::string& file,
                                 const PluginCatalog& catalog) {
  return ExperimentParser(file, catalog).Parse(text);
}

ExperimentConfig LoadExperiment(const std::string& path, const PluginCatalog& catalog) {
  std::string text;
  try {
    text = ReadFileOrThrow(path);
  } catch (const Error& e) {
    throw Error(ErrorCode::kConfig, std::string(e.what()) + " (experiment file)");
  }
  return ParseExperiment(text, path, catalog);
}

}  // namespace stereobench
