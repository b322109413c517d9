#include "stereobench/host/run_record.h"

#include "stereobench/error.h"
#include "stereobench/text_table.h"
#include "strings.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace stereobench {
namespace {

using internal::Fixed;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Int(int64_t v) { return std::to_string(v); }
std::string Flag(bool v) { return v ? "1" : "0"; }

std::string Significant(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

// A column of one entry (I, J) of FrameRecord::covariance_xy_theta.
template <int I, int J>
FrameColumn Covariance(const char* name) {
  return {name, FrameColumnKind::kValue, false,
          [](const FrameRecord& r) { return Significant(r.covariance_xy_theta(I, J)); },
          [](const FrameRecord& r) { return r.covariance_xy_theta(I, J); }};
}

}  // namespace

const std::vector<FrameColumn>& FrameColumns() {
  namespace c = frames_csv;
  using K = FrameColumnKind;
  using R = const FrameRecord&;
  // Positions: 6 decimals; milliseconds: 3.
  static const std::vector<FrameColumn> columns = {
      {c::kFrame, K::kKey, false, [](R r) { return Int(r.index); },
       [](R r) { return double(r.index); }},
      {c::kTNs, K::kKey, false, [](R r) { return Int(r.t_ns); },
       [](R r) { return double(r.t_ns); }},
      {c::kDetected, K::kCount, true, [](R r) { return Int(r.detected); },
       [](R r) { return double(r.detected); }},
      {c::kTracked, K::kCount, true, [](R r) { return Int(r.tracked); },
       [](R r) { return double(r.tracked); }},
      {c::kReplaced, K::kCount, true, [](R r) { return Int(r.replaced); },
       [](R r) { return double(r.replaced); }},
      {c::kMatched, K::kCount, true, [](R r) { return Int(r.matched); },
       [](R r) { return double(r.matched); }},
      {"matched_<stage>_<plugin>", K::kMatchedByStage, true, nullptr, nullptr},
      {c::kPoints, K::kCount, true, [](R r) { return Int(r.points); },
       [](R r) { return double(r.points); }},
      {c::kEstimateValid, K::kFlag, false, [](R r) { return Flag(r.estimate_valid); },
       [](R r) { return double(r.estimate_valid); }},
      {"estimate_rejected", K::kFlag, false, [](R r) { return Flag(r.estimate_rejected); },
       [](R r) { return double(r.estimate_rejected); }},
      {c::kEstimateUsed, K::kCount, true, [](R r) { return Int(r.estimate_used); },
       [](R r) { return double(r.estimate_used); }},
      {c::kEstimateInliers, K::kCount, true, [](R r) { return Int(r.estimate_inliers); },
       [](R r) { return double(r.estimate_inliers); }},
      {"estimate_fitness", K::kValue, false,
       [](R r) {
         return std::isfinite(r.estimate_fitness) ? Fixed(r.estimate_fitness, 6)
                                                  : std::string("nan");
       },
       [](R r) { return r.estimate_fitness; }},
      {"vision_used", K::kFlag, false, [](R r) { return Flag(r.vision_used); },
       [](R r) { return double(r.vision_used); }},
      {"vision_rejected", K::kFlag, false, [](R r) { return Flag(r.vision_rejected); },
       [](R r) { return double(r.vision_rejected); }},
      {"fusion_fallback", K::kFlag, false, [](R r) { return Flag(r.fusion_fallback); },
       [](R r) { return double(r.fusion_fallback); }},
      {"x_m", K::kValue, false, [](R r) { return Fixed(r.x_m, 6); }, [](R r) { return r.x_m; }},
      {"y_m", K::kValue, false, [](R r) { return Fixed(r.y_m, 6); }, [](R r) { return r.y_m; }},
      {"z_m", K::kValue, false, [](R r) { return Fixed(r.z_m, 6); }, [](R r) { return r.z_m; }},
      {"roll_rad", K::kValue, false, [](R r) { return Fixed(r.roll_rad, 6); },
       [](R r) { return r.roll_rad; }},
      {"pitch_rad", K::kValue, false, [](R r) { return Fixed(r.pitch_rad, 6); },
       [](R r) { return r.pitch_rad; }},
      {"yaw_rad", K::kValue, false, [](R r) { return Fixed(r.yaw_rad, 6); },
       [](R r) { return r.yaw_rad; }},
      {c::kDecodeMs, K::kTiming, true, [](R r) { return Fixed(r.decode_ms, 3); },
       [](R r) { return r.decode_ms; }},
      {c::kWaitMs, K::kTiming, true, [](R r) { return Fixed(r.wait_ms, 3); },
       [](R r) { return r.wait_ms; }},
      {c::kDetectMs, K::kTiming, true, [](R r) { return Fixed(r.detect_ms, 3); },
       [](R r) { return r.detect_ms; }},
      {c::kTrackMs, K::kTiming, true, [](R r) { return Fixed(r.track_ms, 3); },
       [](R r) { return r.track_ms; }},
      {c::kStereoMs, K::kTiming, true, [](R r) { return Fixed(r.stereo_ms, 3); },
       [](R r) { return r.stereo_ms; }},
      {c::kEstimateMs, K::kTiming, true, [](R r) { return Fixed(r.estimate_ms, 3); },
       [](R r) { return r.estimate_ms; }},
      {c::kFusionMs, K::kTiming, true, [](R r) { return Fixed(r.fusion_ms, 3); },
       [](R r) { return r.fusion_ms; }},
      {c::kTotalMs, K::kTiming, true, [](R r) { return Fixed(r.total_ms, 3); },
       [](R r) { return r.total_ms; }},
      // Added after metrics.json's counts were fixed: not summarised there.
      {c::kDetectedRight, K::kCount, false, [](R r) { return Int(r.detected_right); },
       [](R r) { return double(r.detected_right); }},
      // The fusion's (x, y, yaw) covariance, upper triangle: small variances need significant
      // digits, not fixed decimals.
      Covariance<0, 0>("cov_x_x_m2"),
      Covariance<0, 1>("cov_x_y_m2"),
      Covariance<0, 2>("cov_x_yaw_m_rad"),
      Covariance<1, 1>("cov_y_y_m2"),
      Covariance<1, 2>("cov_y_yaw_m_rad"),
      Covariance<2, 2>("cov_yaw_yaw_rad2"),
      // Free text, last: no separator, quote or line break may split the row (ReadTextTable
      // knows no quoting), so ',' becomes ';' and the others a space.
      {"estimate_reason", K::kValue, false,
       [](R r) {
         std::string reason = r.estimate_reason;
         for (char& ch : reason) {
           if (ch == ',' || ch == '"' || ch == '\n' || ch == '\r') ch = ch == ',' ? ';' : ' ';
         }
         return reason;
       },
       [](R) { return kNaN; }},
  };
  return columns;
}

std::string MatchedByStageColumn(size_t stage, const std::string& plugin) {
  return std::string(frames_csv::kMatched) + "_" + std::to_string(stage) + "_" + plugin;
}

const FrameColumn* FindFrameColumn(const std::string& name) {
  const std::string prefix = std::string(frames_csv::kMatched) + "_";
  for (const FrameColumn& c : FrameColumns()) {
    if (c.kind == FrameColumnKind::kMatchedByStage ? name.rfind(prefix, 0) == 0 : name == c.name) {
      return &c;
    }
  }
  return nullptr;
}

std::string FormatFramesCsv(const RunSummary& summary) {
  std::string out;
  const auto separate = [&out]() {
    if (!out.empty() && out.back() != '\n') out += ',';
  };
  for (const FrameColumn& c : FrameColumns()) {
    if (c.kind != FrameColumnKind::kMatchedByStage) {
      separate();
      out += c.name;
      continue;
    }
    for (size_t s = 0; s < summary.stage_names.size(); ++s) {
      separate();
      out += MatchedByStageColumn(s, summary.stage_names[s]);
    }
  }
  out += '\n';
  for (const FrameRecord& r : summary.records) {
    bool first = true;
    for (const FrameColumn& c : FrameColumns()) {
      if (c.kind != FrameColumnKind::kMatchedByStage) {
        if (!first) out += ',';
        out += c.cell(r);
        first = false;
        continue;
      }
      for (size_t s = 0; s < summary.stage_names.size(); ++s) {
        if (!first) out += ',';
        out += std::to_string(s < r.matched_by_stage.size() ? r.matched_by_stage[s] : 0);
        first = false;
      }
    }
    out += '\n';
  }
  return out;
}

std::string FormatFeatureTruthCsv(const RunSummary& summary) {
  namespace c = feature_truth_csv;
  std::string out;
  for (const char* name : {c::kFrame, c::kId, c::kUPx, c::kVPx, c::kXM, c::kYM, c::kZM, c::kTrueXM,
                           c::kTrueYM, c::kTrueZM}) {
    if (!out.empty()) out += ',';
    out += name;
  }
  out += '\n';
  for (const FeatureTruth& t : summary.feature_truth) {
    out += Int(t.frame) + ',' + Int(t.id) + ',' + Fixed(t.u_px, 2) + ',' + Fixed(t.v_px, 2);
    for (const Eigen::Vector3d* p : {&t.measured, &t.truth}) {
      for (int i = 0; i < 3; ++i) out += ',' + Fixed((*p)[i], 4);
    }
    out += '\n';
  }
  return out;
}

const std::vector<double>* RunCsvColumns::Find(const std::string& name) const {
  for (size_t k = 0; k < names.size(); ++k) {
    if (names[k] == name) return &values[k];
  }
  return nullptr;
}

double RunCsvColumns::At(const std::string& name, size_t row) const {
  const std::vector<double>* c = Find(name);
  return c != nullptr && row < c->size() ? (*c)[row] : kNaN;
}

RunCsvColumns ReadRunCsvColumns(const std::string& path) {
  TextTableOptions csv;
  csv.skip_comments = false;
  const std::vector<TextRow> rows = ReadTextTable(path, csv);
  if (rows.empty()) throw Error(ErrorCode::kInput, path + ": empty, expected a header");
  RunCsvColumns c;
  c.names = rows[0].fields;
  c.values.resize(c.names.size());
  for (size_t r = 1; r < rows.size(); ++r) {
    ExpectColumns(path, rows[r], c.names.size(), "as many as the header");
    for (size_t k = 0; k < rows[r].fields.size(); ++k) {
      const std::string& cell = rows[r].fields[k];
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      c.values[k].push_back(end == cell.c_str() ? kNaN : v);
    }
  }
  return c;
}

}  // namespace stereobench
