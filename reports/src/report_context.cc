#include "report_context.h"

#include <algorithm>
#include <cstdio>

namespace stereobench::report_internal {

double Mean(const std::vector<double>& v) {
  double s = 0;
  size_t n = 0;
  for (double x : v) {
    if (std::isfinite(x)) {
      s += x;
      ++n;
    }
  }
  return n ? s / n : kNaN;
}

double PopulationStd(const std::vector<double>& v) {
  const double m = Mean(v);
  double s = 0;
  size_t n = 0;
  for (double x : v) {
    if (std::isfinite(x)) {
      s += (x - m) * (x - m);
      ++n;
    }
  }
  return n ? std::sqrt(s / n) : kNaN;
}

// One cell from the values of the repeats that have results (NaN: not computable).
Cell AggregateCell(const std::vector<double>& values, int expected, int precision) {
  if (values.empty()) return Cell::Text("failed");
  std::vector<double> finite;
  for (double v : values) {
    if (std::isfinite(v)) finite.push_back(v);
  }
  if (finite.empty()) return Cell::Text("n/a");
  if (expected <= 1) return Cell::Number(finite[0], precision);
  std::string text = Cell::Number(Mean(finite), precision).text() + " (" +
                     Cell::Number(PopulationStd(finite), precision).text() + ")";
  if (static_cast<int>(finite.size()) < expected) text += " n=" + std::to_string(finite.size());
  return Cell::Text(text);
}

std::string RepeatAveraging(int repeats) {
  return repeats > 1 ? "; with " + std::to_string(repeats) +
                           " repeats each cell is mean (std) over the repeats"
                     : "";
}

// "12.3" for captions.
std::string Short(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", v);
  return buf;
}

ReportContext::ReportContext(const ExperimentConfig& experiment, const CompareResult& result,
                             const ExperimentReportOptions& options)
    : e_(experiment), r_(result), o_(options), repeats_(std::max(1, result.repeats)) {
  data_.reserve(r_.runs.size());
  for (const CompareRun& run : r_.runs) {
    data_.push_back(run.has_results() ? LoadRun(run.dir) : RunData{});
  }
}

const RunData* ReportContext::Data(size_t v, size_t s, int rep) const {
  for (size_t i = 0; i < r_.runs.size(); ++i) {
    const CompareRun& run = r_.runs[i];
    if (run.variant == v && run.sequence == s && run.repeat == rep) {
      return data_[i].ok ? &data_[i] : nullptr;
    }
  }
  return nullptr;
}

const RunData* ReportContext::FirstData(size_t v, size_t s) const {
  for (int rep = 0; rep < repeats_; ++rep) {
    if (const RunData* d = Data(v, s, rep)) return d;
  }
  return nullptr;
}

const RunData* ReportContext::AnyWithGroundTruth(size_t s) const {
  for (size_t v = 0; v < e_.variants.size(); ++v) {
    for (int rep = 0; rep < repeats_; ++rep) {
      const RunData* d = Data(v, s, rep);
      if (d != nullptr && !d->gt.empty()) return d;
    }
  }
  return nullptr;
}

}  // namespace stereobench::report_internal
