// `stereobench eval`: trajectory metrics of an estimate against ground truth (ATE, RPE, KITTI
// drift, the feature-map paper's per-axis table), as text or JSON.
#include "commands.h"
#include "stereobench/error.h"
#include "stereobench/host/metrics.h"
#include "stereobench/host/trajectory_io.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

namespace stereobench {
namespace {

const char kUsage[] =
    "usage: stereobench eval --gt FILE --est FILE [options]\n"
    "\n"
    "  --gt FILE, --est FILE   trajectories: TUM (t x y z qx qy qz qw), KITTI (3x4 per line,\n"
    "                          10 Hz) or EuRoC ground-truth CSV\n"
    "  --gt-format F           auto|tum|kitti|euroc (default auto: extension, column count)\n"
    "  --est-format F          the same for --est\n"
    "  --align A               none|first|se2|se3|sim3 for ATE (default se3)\n"
    "  --max-dt S              association tolerance in seconds (default 0.01)\n"
    "  --rpe-delta N           RPE frame delta (default 1)\n"
    "  --rpe-distance M        also RPE over M metres travelled along gt\n"
    "  --kitti-lengths L,...   KITTI segment lengths in metres (default 100,200,...,800)\n"
    "  --kitti-step N          KITTI: a segment start every N frames (default 10)\n"
    "  --json                  print JSON instead of text\n";

struct EvalArgs {
  std::string gt_path;
  std::string est_path;
  TrajectoryFormat gt_format = TrajectoryFormat::kAuto;
  TrajectoryFormat est_format = TrajectoryFormat::kAuto;
  Alignment alignment = Alignment::kSE3;
  int64_t max_dt_ns = kDefaultMaxDtNs;
  int rpe_delta_frames = 1;
  std::optional<double> rpe_distance_m;
  KittiDriftOptions kitti;
  bool json = false;
};

// Usage errors are reported as messages, not exceptions: they exit with 2 and the usage text.
struct UsageError {
  std::string message;
};

double ParseNumber(const std::string& flag, const std::string& value) {
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != '\0' || !std::isfinite(v)) {
    throw UsageError{flag + ": expected a number, got '" + value + "'"};
  }
  return v;
}

int ParsePositiveInt(const std::string& flag, const std::string& value) {
  const double v = ParseNumber(flag, value);
  if (v < 1 || v != std::floor(v) || v > 1e9) {
    throw UsageError{flag + ": expected an integer >= 1, got '" + value + "'"};
  }
  return static_cast<int>(v);
}

EvalArgs ParseArgs(const Args& args) {
  EvalArgs a;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& flag = args[i];
    if (flag == "--json") {
      a.json = true;
      continue;
    }
    if (i + 1 >= args.size()) throw UsageError{flag + ": missing value"};
    const std::string& value = args[++i];
    try {
      if (flag == "--gt") {
        a.gt_path = value;
      } else if (flag == "--est") {
        a.est_path = value;
      } else if (flag == "--gt-format") {
        a.gt_format = ParseTrajectoryFormat(value);
      } else if (flag == "--est-format") {
        a.est_format = ParseTrajectoryFormat(value);
      } else if (flag == "--align") {
        a.alignment = ParseAlignment(value);
      } else if (flag == "--max-dt") {
        const double s = ParseNumber(flag, value);
        if (s < 0) throw UsageError{flag + ": expected seconds >= 0, got '" + value + "'"};
        a.max_dt_ns = std::llround(s * 1e9);
      } else if (flag == "--rpe-delta") {
        a.rpe_delta_frames = ParsePositiveInt(flag, value);
      } else if (flag == "--rpe-distance") {
        const double m = ParseNumber(flag, value);
        if (!(m > 0)) throw UsageError{flag + ": expected metres > 0, got '" + value + "'"};
        a.rpe_distance_m = m;
      } else if (flag == "--kitti-lengths") {
        a.kitti.lengths_m.clear();
        size_t pos = 0;
        while (pos <= value.size()) {
          size_t comma = value.find(',', pos);
          if (comma == std::string::npos) comma = value.size();
          const double len = ParseNumber(flag, value.substr(pos, comma - pos));
          if (!(len > 0)) throw UsageError{flag + ": lengths must be > 0, got '" + value + "'"};
          a.kitti.lengths_m.push_back(len);
          pos = comma + 1;
        }
      } else if (flag == "--kitti-step") {
        a.kitti.step_frames = ParsePositiveInt(flag, value);
      } else {
        throw UsageError{"unknown option '" + flag + "'"};
      }
    } catch (const Error& e) {
      // Bad enum names (format, alignment) are usage errors here.
      throw UsageError{flag + ": " + e.what()};
    }
  }
  if (a.gt_path.empty() || a.est_path.empty()) throw UsageError{"--gt and --est are required"};
  a.kitti.max_dt_ns = a.max_dt_ns;
  return a;
}

std::string Num(double v, const char* fmt = "%.6f") {
  if (std::isnan(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

std::string Json(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string JsonStats(const ErrorStats& s) {
  return "{\"rmse\": " + Json(s.rmse) + ", \"mean\": " + Json(s.mean) +
         ", \"median\": " + Json(s.median) + ", \"std\": " + Json(s.std) +
         ", \"min\": " + Json(s.min) + ", \"max\": " + Json(s.max) +
         ", \"count\": " + std::to_string(s.count) + "}";
}

std::string JsonAxis(const AxisErrorStats& a) {
  return "{\"average_mm\": " + Json(a.average_mm) + ", \"max_abs_mm\": " + Json(a.max_abs_mm) +
         ", \"rmse_mm\": " + Json(a.rmse_mm) + ", \"std_mm\": " + Json(a.std_mm) +
         ", \"min_signed_mm\": " + Json(a.min_signed_mm) +
         ", \"max_signed_mm\": " + Json(a.max_signed_mm) +
         ", \"count\": " + std::to_string(a.count) + "}";
}

void PrintStatsRow(const char* name, const ErrorStats& s) {
  std::printf("  %-18s %10s %10s %10s %10s %10s %10s\n", name, Num(s.rmse).c_str(),
              Num(s.mean).c_str(), Num(s.median).c_str(), Num(s.std).c_str(), Num(s.min).c_str(),
              Num(s.max).c_str());
}

std::string LengthsText(const std::vector<double>& lengths) {
  std::string out;
  for (size_t i = 0; i < lengths.size(); ++i) out += (i ? "," : "") + Num(lengths[i], "%g");
  return out;
}

}  // namespace

int CmdEval(const Args& args) {
  for (const std::string& a : args) {
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
  }
  EvalArgs a;
  try {
    a = ParseArgs(args);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "stereobench eval: %s\n\n%s", e.message.c_str(), kUsage);
    return 2;
  }

  const std::vector<TimedPose> gt = ReadTrajectory(a.gt_path, a.gt_format);
  const std::vector<TimedPose> est = ReadTrajectory(a.est_path, a.est_format);
  const TrajectoryFormat gt_format =
      a.gt_format == TrajectoryFormat::kAuto ? DetectTrajectoryFormat(a.gt_path) : a.gt_format;
  const TrajectoryFormat est_format =
      a.est_format == TrajectoryFormat::kAuto ? DetectTrajectoryFormat(a.est_path) : a.est_format;

  AteOptions ate_options;
  ate_options.alignment = a.alignment;
  ate_options.max_dt_ns = a.max_dt_ns;
  const AteResult ate = ComputeAte(gt, est, ate_options);

  // A Sim(3) alignment says the estimate's scale is off; RPE then uses the same correction.
  RpeOptions rpe_options;
  rpe_options.delta = a.rpe_delta_frames;
  rpe_options.max_dt_ns = a.max_dt_ns;
  rpe_options.est_scale = ate.transform.scale;
  const RpeResult rpe = ComputeRpe(gt, est, rpe_options);
  std::optional<RpeResult> rpe_dist;
  if (a.rpe_distance_m) {
    RpeOptions o = rpe_options;
    o.unit = RpeDeltaUnit::kMeters;
    o.delta = *a.rpe_distance_m;
    rpe_dist = ComputeRpe(gt, est, o);
  }
  const KittiDriftResult kitti = ComputeKittiDrift(gt, est, a.kitti);
  const PaperAxisErrors axis = ComputePaperAxisErrors(gt, est, a.max_dt_ns);

  if (a.json) {
    std::string j = "{\n";
    j += "  \"gt\": {\"path\": " + JsonString(a.gt_path) + ", \"format\": \"" +
         ToString(gt_format) + "\", \"poses\": " + std::to_string(gt.size()) + "},\n";
    j += "  \"est\": {\"path\": " + JsonString(a.est_path) + ", \"format\": \"" +
         ToString(est_format) + "\", \"poses\": " + std::to_string(est.size()) + "},\n";
    j += "  \"association\": {\"max_dt_s\": " + Json(a.max_dt_ns * 1e-9) +
         ", \"matched\": " + std::to_string(ate.matched) +
         ", \"unmatched_gt\": " + std::to_string(ate.unmatched_gt) +
         ", \"unmatched_est\": " + std::to_string(ate.unmatched_est) + "},\n";
    j += "  \"ate\": {\"alignment\": \"" + std::string(ToString(ate.alignment)) +
         "\", \"scale\": " + Json(ate.transform.scale) +
         ", \"translation_m\": " + JsonStats(ate.translation_m) +
         ", \"rotation_deg\": " + JsonStats(ate.rotation_deg) + "},\n";
    j += "  \"rpe\": {\"delta_frames\": " + std::to_string(a.rpe_delta_frames) +
         ", \"pairs\": " + std::to_string(rpe.pairs) +
         ", \"translation_m\": " + JsonStats(rpe.translation_m) +
         ", \"rotation_deg\": " + JsonStats(rpe.rotation_deg) + "},\n";
    if (rpe_dist) {
      j += "  \"rpe_distance\": {\"delta_m\": " + Json(*a.rpe_distance_m) +
           ", \"pairs\": " + std::to_string(rpe_dist->pairs) +
           ", \"translation_m\": " + JsonStats(rpe_dist->translation_m) +
           ", \"rotation_deg\": " + JsonStats(rpe_dist->rotation_deg) + "},\n";
    }
    j += "  \"kitti\": {\"lengths_m\": [" + LengthsText(a.kitti.lengths_m) +
         "], \"step_frames\": " + std::to_string(a.kitti.step_frames) +
         ", \"segments\": " + std::to_string(kitti.segments) +
         ", \"path_length_m\": " + Json(kitti.path_length_m) +
         ", \"t_err_percent\": " + Json(kitti.t_err_percent) +
         ", \"r_err_deg_per_100m\": " + Json(kitti.r_err_deg_per_100m) + "},\n";
    j += "  \"paper_axis\": {\"frame\": \"relative to the common start\", \"x\": " +
         JsonAxis(axis.x) + ", \"y\": " + JsonAxis(axis.y) + "}\n";
    j += "}\n";
    std::fputs(j.c_str(), stdout);
    return 0;
  }

  std::printf("gt:  %s (%zu poses, %s)\n", a.gt_path.c_str(), gt.size(), ToString(gt_format));
  std::printf("est: %s (%zu poses, %s)\n", a.est_path.c_str(), est.size(), ToString(est_format));
  std::printf("association: %zu matched, %zu gt and %zu est unmatched (max dt %g s)\n\n",
              ate.matched, ate.unmatched_gt, ate.unmatched_est, a.max_dt_ns * 1e-9);
  const char* header = "  %-18s %10s %10s %10s %10s %10s %10s\n";
  std::printf("ATE, alignment %s (scale %.6f), %zu poses\n", ToString(ate.alignment),
              ate.transform.scale, ate.matched);
  std::printf(header, "", "rmse", "mean", "median", "std", "min", "max");
  PrintStatsRow("translation [m]", ate.translation_m);
  PrintStatsRow("rotation [deg]", ate.rotation_deg);
  std::printf("\nRPE, delta %d frame%s, %zu pairs\n", a.rpe_delta_frames,
              a.rpe_delta_frames == 1 ? "" : "s", rpe.pairs);
  std::printf(header, "", "rmse", "mean", "median", "std", "min", "max");
  PrintStatsRow("translation [m]", rpe.translation_m);
  PrintStatsRow("rotation [deg]", rpe.rotation_deg);
  if (rpe_dist) {
    std::printf("\nRPE, delta %g m along gt, %zu pairs\n", *a.rpe_distance_m, rpe_dist->pairs);
    std::printf(header, "", "rmse", "mean", "median", "std", "min", "max");
    PrintStatsRow("translation [m]", rpe_dist->translation_m);
    PrintStatsRow("rotation [deg]", rpe_dist->rotation_deg);
  }
  std::printf("\nKITTI drift (devkit protocol), lengths %s m, a start every %d frames\n",
              LengthsText(a.kitti.lengths_m).c_str(), a.kitti.step_frames);
  if (kitti.has_segments()) {
    std::printf("  %zu segments: t_err %.4f %%, r_err %.4f deg/100 m\n", kitti.segments,
                kitti.t_err_percent, kitti.r_err_deg_per_100m);
  } else {
    std::printf(
        "  no segment fits: the gt path is %.3f m long; give shorter --kitti-lengths (e.g. "
        "5,10,20)\n",
        kitti.path_length_m);
  }
  std::printf(
      "\nPer-axis errors (Kim et al. Table 1 style), mm, est - gt relative to the common start\n");
  std::printf("  %-6s %10s %10s %10s %10s\n", "axis", "average", "max |e|", "rmse", "std");
  for (const auto& [name, s] : {std::pair<const char*, const AxisErrorStats&>{"x", axis.x},
                                std::pair<const char*, const AxisErrorStats&>{"y", axis.y}}) {
    std::printf("  %-6s %10s %10s %10s %10s\n", name, Num(s.average_mm, "%.1f").c_str(),
                Num(s.max_abs_mm, "%.1f").c_str(), Num(s.rmse_mm, "%.1f").c_str(),
                Num(s.std_mm, "%.1f").c_str());
  }
  return 0;
}

}  // namespace stereobench
