#include "stereobench/reports/results_csv.h"

#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"
#include "stereobench/host/run_metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

namespace stereobench {
namespace {

using json = nlohmann::ordered_json;

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::string LastKey(const std::string& path) {
  const size_t dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

// Numbers (and nulls where a number belongs) under `node`, as dotted paths.
void Flatten(const json& node, const std::string& path,
             std::vector<std::pair<std::string, double>>* out) {
  if (node.is_object()) {
    if (node.contains("error")) return;  // a metric the run was too short for
    for (auto it = node.begin(); it != node.end(); ++it) {
      Flatten(it.value(), path.empty() ? it.key() : path + "." + it.key(), out);
    }
  } else if (node.is_number()) {
    out->emplace_back(path, node.get<double>());
  } else if (node.is_null()) {
    out->emplace_back(path, std::numeric_limits<double>::quiet_NaN());
  }
  // Strings (commands, formats) and arrays (the KITTI lengths) are descriptions, not figures.
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string MetricUnit(const std::string& metric) {
  const std::string k = LastKey(metric);
  static const char* kCountKeys[] = {"count",        "frames",        "pairs", "matched",
                                     "unmatched_gt", "unmatched_est", "poses", "segments",
                                     "step_frames",  "delta_frames"};
  for (const char* c : kCountKeys) {
    if (k == c) return "count";
  }
  if (metric.rfind("timings_ms.", 0) == 0) return "ms";
  if (metric.rfind("counts.", 0) == 0) return k == "total" ? "count" : "count/frame";
  if (metric == "run.wall_s") return "s";
  if (k == "t_err_percent") return "%";
  if (k == "r_err_deg_per_100m") return "deg/100m";
  if (EndsWith(k, "_mm")) return "mm";
  if (metric.find(".rotation_deg.") != std::string::npos) return "deg";
  if (metric.find(".translation_m.") != std::string::npos || EndsWith(k, "_m")) return "m";
  return "1";
}

std::vector<ResultRow> CollectResults(const ExperimentConfig& experiment,
                                      const CompareResult& result,
                                      std::vector<std::string>* problems) {
  std::vector<const CompareRun*> runs;
  for (const CompareRun& r : result.runs) {
    if (r.has_results()) runs.push_back(&r);
  }
  std::sort(runs.begin(), runs.end(), [](const CompareRun* a, const CompareRun* b) {
    return std::tie(a->sequence, a->variant, a->repeat) <
           std::tie(b->sequence, b->variant, b->repeat);
  });
  std::vector<ResultRow> rows;
  for (const CompareRun* r : runs) {
    const std::string& variant = experiment.variants.at(r->variant).label;
    const std::string& sequence = experiment.sequences.at(r->sequence).label;
    const std::string file = r->dir + "/" + kRunMetricsFile;
    json j;
    try {
      std::error_code ec;
      // Run folders written before metrics.json existed: the same figures from their files.
      const std::string text = std::filesystem::is_regular_file(file, ec)
                                   ? ReadFileOrThrow(file)
                                   : ComputeRunMetricsJson(r->dir);
      j = json::parse(text);
    } catch (const std::exception& e) {
      problems->push_back(variant + " on " + sequence + ": no results.csv rows: " + e.what());
      continue;
    }
    std::vector<std::pair<std::string, double>> figures;
    if (j.contains("evaluation")) Flatten(j["evaluation"], "", &figures);
    for (const char* section : {"frames", "counts", "timings_ms"}) {
      if (j.contains(section)) Flatten(j[section], section, &figures);
    }
    if (r->state == RunState::kOk) figures.emplace_back("run.wall_s", r->seconds);
    for (const auto& [metric, value] : figures) {
      rows.push_back({variant, sequence, r->repeat + 1, metric, value, MetricUnit(metric)});
    }
  }
  return rows;
}

std::string FormatResultsCsv(const std::vector<ResultRow>& rows) {
  std::string out = "variant,sequence,repeat,metric,value,unit\n";
  for (const ResultRow& r : rows) {
    char value[40] = "";
    if (std::isfinite(r.value)) std::snprintf(value, sizeof(value), "%.9g", r.value);
    out += CsvField(r.variant) + ',' + CsvField(r.sequence) + ',' + std::to_string(r.repeat) + ',' +
           CsvField(r.metric) + ',' + value + ',' + CsvField(r.unit) + '\n';
  }
  return out;
}

}  // namespace stereobench
