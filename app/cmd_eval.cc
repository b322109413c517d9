// `stereobench eval`: trajectory metrics of an estimate against ground truth (ATE, RPE, KITTI
// drift, the feature-map paper's per-axis table), as text or JSON. It first checks that both files
// describe the same body (CheckBodyFrames) and refuses a robot-frame file against camera-frame
// poses, whose every number would compare different axes.
#include "cli.h"
#include "commands.h"
#include "stereobench/error.h"
#include "stereobench/host/metrics.h"
#include "stereobench/host/trajectory_io.h"
#include "stereobench/text_table.h"
#include "stereobench/types.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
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
    "  --kitti-double          KITTI drift in double on rotations projected onto SO(3), instead\n"
    "                          of the devkit's float arithmetic on the files' own matrices\n"
    "  --body-frame B          auto|robot|camera: the files' body frame, for the per-axis table\n"
    "                          in robot axes (x forward, y left). robot: as given; camera: z\n"
    "                          forward, x right, y down (KITTI's poses/NN.txt); auto (default):\n"
    "                          camera when gt travels closer to its +z than to its +x\n"
    "  --allow-frame-mismatch  evaluate even when gt and est travel along different axes of their\n"
    "                          body frames (a robot-frame file against camera-frame poses), with\n"
    "                          a warning; without it eval refuses (exit 3)\n"
    "  --json                  print JSON instead of text\n";

enum class BodyFrameChoice { kAuto, kRobot, kCamera };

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
  BodyFrameChoice body_frame = BodyFrameChoice::kAuto;
  bool allow_frame_mismatch = false;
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

// The command line's words, before their values are checked.
struct EvalFlags {
  std::string gt, est;
  std::optional<std::string> gt_format, est_format, align, max_dt, rpe_delta, rpe_distance,
      kitti_lengths, kitti_step, body_frame;
  bool json = false, kitti_double = false, allow_frame_mismatch = false;
};

// The options, declared on `cli`, filled into `f` by its Parse().
void DeclareFlags(CommandLine* cli, EvalFlags* f) {
  cli->Value("--gt", &f->gt);
  cli->Value("--est", &f->est);
  cli->Value("--gt-format", &f->gt_format);
  cli->Value("--est-format", &f->est_format);
  cli->Value("--align", &f->align);
  cli->Value("--max-dt", &f->max_dt);
  cli->Value("--rpe-delta", &f->rpe_delta);
  cli->Value("--rpe-distance", &f->rpe_distance);
  cli->Value("--kitti-lengths", &f->kitti_lengths);
  cli->Value("--kitti-step", &f->kitti_step);
  cli->Value("--body-frame", &f->body_frame);
  cli->Flag("--json", &f->json);
  cli->Flag("--kitti-double", &f->kitti_double);
  cli->Flag("--allow-frame-mismatch", &f->allow_frame_mismatch);
}

// Checks the values; throws UsageError naming the flag.
EvalArgs CheckFlags(const EvalFlags& f) {
  EvalArgs a;
  a.json = f.json;
  a.allow_frame_mismatch = f.allow_frame_mismatch;
  if (f.kitti_double) a.kitti.devkit_float = false;
  a.gt_path = f.gt;
  a.est_path = f.est;
  // Bad enum names (format, alignment) are usage errors here.
  const auto enum_value = [](const char* flag, const std::string& value, auto parse) {
    try {
      return parse(value);
    } catch (const Error& e) {
      throw UsageError{std::string(flag) + ": " + e.what()};
    }
  };
  if (f.gt_format) a.gt_format = enum_value("--gt-format", *f.gt_format, ParseTrajectoryFormat);
  if (f.est_format) {
    a.est_format = enum_value("--est-format", *f.est_format, ParseTrajectoryFormat);
  }
  if (f.align) a.alignment = enum_value("--align", *f.align, ParseAlignment);
  if (f.max_dt) {
    const double s = ParseNumber("--max-dt", *f.max_dt);
    if (s < 0) throw UsageError{"--max-dt: expected seconds >= 0, got '" + *f.max_dt + "'"};
    a.max_dt_ns = std::llround(s * 1e9);
  }
  if (f.rpe_delta) a.rpe_delta_frames = ParsePositiveInt("--rpe-delta", *f.rpe_delta);
  if (f.rpe_distance) {
    const double m = ParseNumber("--rpe-distance", *f.rpe_distance);
    if (!(m > 0)) {
      throw UsageError{"--rpe-distance: expected metres > 0, got '" + *f.rpe_distance + "'"};
    }
    a.rpe_distance_m = m;
  }
  if (f.kitti_lengths) {
    const std::string& value = *f.kitti_lengths;
    a.kitti.lengths_m.clear();
    size_t pos = 0;
    while (pos <= value.size()) {
      size_t comma = value.find(',', pos);
      if (comma == std::string::npos) comma = value.size();
      const double len = ParseNumber("--kitti-lengths", value.substr(pos, comma - pos));
      if (!(len > 0)) {
        throw UsageError{"--kitti-lengths: lengths must be > 0, got '" + value + "'"};
      }
      a.kitti.lengths_m.push_back(len);
      pos = comma + 1;
    }
  }
  if (f.kitti_step) a.kitti.step_frames = ParsePositiveInt("--kitti-step", *f.kitti_step);
  if (f.body_frame) {
    const std::string& value = *f.body_frame;
    if (value == "auto") {
      a.body_frame = BodyFrameChoice::kAuto;
    } else if (value == "robot") {
      a.body_frame = BodyFrameChoice::kRobot;
    } else if (value == "camera") {
      a.body_frame = BodyFrameChoice::kCamera;
    } else {
      throw UsageError{"--body-frame: expected auto, robot or camera, got '" + value + "'"};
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

// `v` as printf's `format` prints it, read back: JSON shows the digits the text shows.
double Rounded(double v, const char* format) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return std::strtod(buf, nullptr);
}

// A metric in JSON: 9 significant digits, null when it is not finite.
nlohmann::ordered_json JsonNumber(double v) {
  if (!std::isfinite(v)) return nullptr;
  return Rounded(v, "%.9g");
}

nlohmann::ordered_json JsonStats(const ErrorStats& s) {
  return {{"rmse", JsonNumber(s.rmse)},
          {"mean", JsonNumber(s.mean)},
          {"median", JsonNumber(s.median)},
          {"std", JsonNumber(s.std)},
          {"min", JsonNumber(s.min)},
          {"max", JsonNumber(s.max)},
          {"count", s.count}};
}

nlohmann::ordered_json JsonAxis(const AxisErrorStats& a) {
  return {{"average_mm", JsonNumber(a.average_mm)},
          {"max_abs_mm", JsonNumber(a.max_abs_mm)},
          {"rmse_mm", JsonNumber(a.rmse_mm)},
          {"std_mm", JsonNumber(a.std_mm)},
          {"min_signed_mm", JsonNumber(a.min_signed_mm)},
          {"max_signed_mm", JsonNumber(a.max_signed_mm)},
          {"count", a.count}};
}

void PrintStatsRow(const char* name, const ErrorStats& s) {
  std::printf("  %-18s %10s %10s %10s %10s %10s %10s\n", name, Num(s.rmse).c_str(),
              Num(s.mean).c_str(), Num(s.median).c_str(), Num(s.std).c_str(), Num(s.min).c_str(),
              Num(s.max).c_str());
}

// "+x", "-z", ... when the unit vector lies within about 25 degrees of an axis, else its
// components.
std::string DirectionText(const Eigen::Vector3d& dir) {
  if (dir.isZero(0.0)) return "nowhere (no motion)";
  Eigen::Index axis = 0;
  dir.cwiseAbs().maxCoeff(&axis);
  if (std::fabs(dir(axis)) >= 0.9) {
    return std::string(dir(axis) > 0 ? "+" : "-") + "xyz"[axis];
  }
  char buf[64];
  std::snprintf(buf, sizeof(buf), "(%.2f, %.2f, %.2f)", dir.x(), dir.y(), dir.z());
  return buf;
}

nlohmann::ordered_json JsonVector(const Eigen::Vector3d& v) {
  return {JsonNumber(v.x()), JsonNumber(v.y()), JsonNumber(v.z())};
}

// Names the likely cause of a mismatch: robot frames travel along +x, camera frames along +z.
std::string MismatchCause(const BodyFrameCheck& c) {
  const bool gt_x = c.gt_direction.x() >= 0.9, gt_z = c.gt_direction.z() >= 0.9;
  const bool est_x = c.est_direction.x() >= 0.9, est_z = c.est_direction.z() >= 0.9;
  if (est_x && gt_z) {
    return "most likely est is a robot-frame file (x forward, y left, z up: world_from_robot) and "
           "gt camera-frame poses (z forward, x right, y down, as KITTI's poses/NN.txt)";
  }
  if (gt_x && est_z) {
    return "most likely gt is a robot-frame file (x forward, y left, z up: world_from_robot) and "
           "est camera-frame poses (z forward, x right, y down, as KITTI's poses/NN.txt)";
  }
  return "most likely the files hold different bodies' poses (e.g. a robot-frame file, x forward, "
         "against camera-frame poses, z forward)";
}

std::string MismatchText(const EvalArgs& a, const BodyFrameCheck& c) {
  char angle[160];
  std::snprintf(angle, sizeof(angle),
                " (%.1f deg apart, more than %.0f, over %zu matched poses; paths: est %.1f m, gt "
                "%.1f m)",
                c.angle_deg, kBodyFrameMaxAngleDeg, c.matched, c.est_path_length_m,
                c.gt_path_length_m);
  return "--est " + a.est_path + " and --gt " + a.gt_path +
         " describe different body frames: est travels along " + DirectionText(c.est_direction) +
         " of its body frame, gt along " + DirectionText(c.gt_direction) + angle + "; " +
         MismatchCause(c) + ", so every metric would compare different axes";
}

// A KITTI file's own 3x4 matrices, with the times ReadTrajectory gave `read` (which has validated
// the file). ReadTrajectory projects each rotation onto SO(3); the devkit uses the 7-digit matrices
// as they are, and the trace of a small rotation error moves with that ~1e-7 as much as with the
// devkit's float rounding, so its r_err is reproduced only from these.
std::vector<TimedPose> KittiFileMatrices(const std::string& path,
                                         const std::vector<TimedPose>& read) {
  TextTableOptions options;
  options.separator = ' ';
  const std::vector<TextRow> rows = ReadTextTable(path, options);
  SB_CHECK(rows.size() == read.size());
  std::vector<TimedPose> out = read;
  for (size_t i = 0; i < rows.size(); ++i) {
    for (int k = 0; k < 12; ++k) {
      out[i].pose.matrix()(k / 4, k % 4) = ParseDoubleField(path, rows[i], k, "3x4 [R|t]");
    }
  }
  return out;
}

// The first metric that has data but is not a finite number ("ATE translation [m] rmse = inf"),
// or "": huge coordinates in a file overflow the sums of squares to inf (and inf - inf to NaN).
std::string NonFiniteMetric(const AteResult& ate, const RpeResult& rpe,
                            const std::optional<RpeResult>& rpe_dist, const KittiDriftResult& kitti,
                            const PaperAxisErrors& axis) {
  std::string found;
  const auto check = [&found](const std::string& name, double v) {
    if (found.empty() && !std::isfinite(v)) found = name + " = " + Num(v, "%g");
  };
  const auto stats = [&check](const std::string& name, const ErrorStats& e) {
    if (e.count == 0) return;  // no data: NaN by definition, printed as n/a
    for (const auto& [field, v] : {std::pair<const char*, double>{"rmse", e.rmse},
                                   {"mean", e.mean},
                                   {"median", e.median},
                                   {"std", e.std},
                                   {"min", e.min},
                                   {"max", e.max}}) {
      check(name + " " + field, v);
    }
  };
  const auto axis_stats = [&check](const std::string& name, const AxisErrorStats& e) {
    if (e.count == 0) return;
    check(name + " average", e.average_mm);
    check(name + " max |e|", e.max_abs_mm);
    check(name + " rmse", e.rmse_mm);
    check(name + " std", e.std_mm);
  };
  check("ATE alignment scale", ate.transform.scale);
  stats("ATE translation [m]", ate.translation_m);
  stats("ATE rotation [deg]", ate.rotation_deg);
  stats("RPE translation [m]", rpe.translation_m);
  stats("RPE rotation [deg]", rpe.rotation_deg);
  if (rpe_dist) {
    stats("RPE (distance) translation [m]", rpe_dist->translation_m);
    stats("RPE (distance) rotation [deg]", rpe_dist->rotation_deg);
  }
  if (kitti.has_segments()) {
    check("KITTI t_err [%]", kitti.t_err_percent);
    check("KITTI r_err [deg/100 m]", kitti.r_err_deg_per_100m);
  }
  axis_stats("per-axis x [mm]", axis.x);
  axis_stats("per-axis y [mm]", axis.y);
  return found;
}

// The pose of both files farthest from its origin: the likely bad input behind a non-finite
// metric, as "--est FILE: pose 4 of 60 (t = 0.3 s) at (1e+300, 0, 0) m".
std::string LargestPose(const std::string& gt_path, const std::vector<TimedPose>& gt,
                        const std::string& est_path, const std::vector<TimedPose>& est) {
  std::string where;
  double largest = -1;
  for (const auto& [flag, path, poses] :
       {std::make_tuple("--gt", &gt_path, &gt), std::make_tuple("--est", &est_path, &est)}) {
    for (size_t i = 0; i < poses->size(); ++i) {
      const Eigen::Vector3d t = (*poses)[i].pose.translation();
      const double size = t.allFinite() ? t.cwiseAbs().maxCoeff() : HUGE_VAL;
      if (!(size > largest)) continue;
      largest = size;
      char text[160];
      std::snprintf(text, sizeof(text), "pose %zu of %zu (t = %.9g s) at (%g, %g, %g) m", i + 1,
                    poses->size(), (*poses)[i].t_ns * 1e-9, t.x(), t.y(), t.z());
      where = std::string(flag) + " " + *path + ": " + text;
    }
  }
  return where;
}

// No number is printed when one of them is inf or NaN (`bad` names it): they would all be
// meaningless. Throws Error(kInput) naming the metric and the likely bad pose.
void RefuseNonFinite(const EvalArgs& a, const std::vector<TimedPose>& gt,
                     const std::vector<TimedPose>& est, const std::string& bad) {
  if (bad.empty()) return;
  throw Error(ErrorCode::kInput,
              bad +
                  ": the metrics are not finite numbers, most likely because of a pose with "
                  "huge coordinates; the pose farthest from its origin is " +
                  LargestPose(a.gt_path, gt, a.est_path, est) +
                  ". Check that file (units, a corrupt or misparsed line)");
}

std::string LengthsText(const std::vector<double>& lengths) {
  std::string out;
  for (size_t i = 0; i < lengths.size(); ++i) out += (i ? "," : "") + Num(lengths[i], "%g");
  return out;
}

}  // namespace

int CmdEval(const Args& args) {
  EvalFlags flags;
  CommandLine cli("stereobench eval", kUsage);
  DeclareFlags(&cli, &flags);
  if (const int rc = cli.Parse(args); rc >= 0) return rc;
  EvalArgs a;
  try {
    a = CheckFlags(flags);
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
  // Before the body-frame check, whose directions such a pose would decide.
  RefuseNonFinite(a, gt, est, NonFiniteMetric(ate, rpe, rpe_dist, {}, {}));
  // After ATE, which names a failed association; before any number is printed.
  const BodyFrameCheck frames = CheckBodyFrames(gt, est, a.max_dt_ns);
  const bool frame_mismatch = frames.decidable && frames.angle_deg > kBodyFrameMaxAngleDeg;
  if (frame_mismatch) {
    if (!a.allow_frame_mismatch) {
      throw Error(ErrorCode::kInput,
                  MismatchText(a, frames) +
                      ". Convert one file to the other's body (robot_from_cam: robot x = camera "
                      "z, y = -camera x, z = -camera y), or pass --allow-frame-mismatch to "
                      "evaluate anyway");
    }
    std::fprintf(stderr,
                 "WARNING: stereobench eval: %s. Evaluating anyway (--allow-frame-mismatch): "
                 "the numbers below are not meaningful\n",
                 MismatchText(a, frames).c_str());
  }

  // The per-axis table's body frame: the files' axes rotated into the robot's.
  bool camera_body = false;
  std::string body_frame_reason;
  if (a.body_frame == BodyFrameChoice::kCamera) {
    camera_body = true;
    body_frame_reason = "--body-frame camera";
  } else if (a.body_frame == BodyFrameChoice::kRobot) {
    body_frame_reason = "--body-frame robot";
  } else if (!frames.gt_decidable) {
    char buf[160];
    std::snprintf(buf, sizeof(buf),
                  "auto: gt's direction of travel is undecidable (path %.3f m, straightness "
                  "%.2f), so as given",
                  frames.gt_path_length_m, frames.gt_straightness);
    body_frame_reason = buf;
  } else {
    // Closer to +z than to +x: a camera's forward axis.
    camera_body = frames.gt_direction.z() > frames.gt_direction.x();
    body_frame_reason = "auto: gt travels along " + DirectionText(frames.gt_direction);
  }
  const char* body_frame = camera_body ? "camera" : "robot";
  const Eigen::Matrix3d robot_from_body =
      camera_body ? Eigen::Matrix3d(StereoCalibration::ForwardLookingRobotFromCam().linear())
                  : Eigen::Matrix3d::Identity();

  // The devkit's arithmetic on what the devkit reads: KITTI files' own matrices.
  const bool gt_file_matrices = a.kitti.devkit_float && gt_format == TrajectoryFormat::kKitti;
  const bool est_file_matrices = a.kitti.devkit_float && est_format == TrajectoryFormat::kKitti;
  const KittiDriftResult kitti =
      ComputeKittiDrift(gt_file_matrices ? KittiFileMatrices(a.gt_path, gt) : gt,
                        est_file_matrices ? KittiFileMatrices(a.est_path, est) : est, a.kitti);
  const PaperAxisErrors axis = ComputePaperAxisErrors(gt, est, a.max_dt_ns, robot_from_body);
  RefuseNonFinite(a, gt, est, NonFiniteMetric(ate, rpe, rpe_dist, kitti, axis));

  if (a.json) {
    using J = nlohmann::ordered_json;
    J lengths = J::array();
    for (double len : a.kitti.lengths_m) lengths.push_back(Rounded(len, "%g"));
    J j;
    j["gt"] = {{"path", a.gt_path}, {"format", ToString(gt_format)}, {"poses", gt.size()}};
    j["est"] = {{"path", a.est_path}, {"format", ToString(est_format)}, {"poses", est.size()}};
    j["association"] = {{"max_dt_s", JsonNumber(a.max_dt_ns * 1e-9)},
                        {"matched", ate.matched},
                        {"unmatched_gt", ate.unmatched_gt},
                        {"unmatched_est", ate.unmatched_est}};
    j["body_frames"] = {{"decidable", frames.decidable},
                        {"gt_direction", JsonVector(frames.gt_direction)},
                        {"est_direction", JsonVector(frames.est_direction)},
                        {"gt_travels", DirectionText(frames.gt_direction)},
                        {"est_travels", DirectionText(frames.est_direction)},
                        {"angle_deg", JsonNumber(frames.angle_deg)},
                        {"max_angle_deg", JsonNumber(kBodyFrameMaxAngleDeg)},
                        {"gt_path_length_m", JsonNumber(frames.gt_path_length_m)},
                        {"est_path_length_m", JsonNumber(frames.est_path_length_m)},
                        {"gt_straightness", JsonNumber(frames.gt_straightness)},
                        {"est_straightness", JsonNumber(frames.est_straightness)},
                        {"mismatch", frame_mismatch},
                        {"allowed", a.allow_frame_mismatch}};
    j["ate"] = {{"alignment", ToString(ate.alignment)},
                {"scale", JsonNumber(ate.transform.scale)},
                {"translation_m", JsonStats(ate.translation_m)},
                {"rotation_deg", JsonStats(ate.rotation_deg)}};
    j["rpe"] = {{"delta_frames", a.rpe_delta_frames},
                {"pairs", rpe.pairs},
                {"translation_m", JsonStats(rpe.translation_m)},
                {"rotation_deg", JsonStats(rpe.rotation_deg)}};
    if (rpe_dist) {
      j["rpe_distance"] = {{"delta_m", JsonNumber(*a.rpe_distance_m)},
                           {"pairs", rpe_dist->pairs},
                           {"translation_m", JsonStats(rpe_dist->translation_m)},
                           {"rotation_deg", JsonStats(rpe_dist->rotation_deg)}};
    }
    j["kitti"] = {{"lengths_m", lengths},
                  {"step_frames", a.kitti.step_frames},
                  {"arithmetic", a.kitti.devkit_float ? "devkit float" : "double"},
                  {"file_matrices", {{"gt", gt_file_matrices}, {"est", est_file_matrices}}},
                  {"segments", kitti.segments},
                  {"path_length_m", JsonNumber(kitti.path_length_m)},
                  {"t_err_percent", JsonNumber(kitti.t_err_percent)},
                  {"r_err_deg_per_100m", JsonNumber(kitti.r_err_deg_per_100m)}};
    j["paper_axis"] = {{"frame", "relative to the common start"},
                       {"axes", "robot ground plane: x forward, y left"},
                       {"body_frame", body_frame},
                       {"body_frame_reason", body_frame_reason},
                       {"x", JsonAxis(axis.x)},
                       {"y", JsonAxis(axis.y)}};
    // Paths that are not UTF-8 are replaced rather than refused.
    std::printf("%s\n", j.dump(2, ' ', false, J::error_handler_t::replace).c_str());
    return 0;
  }

  std::printf("gt:  %s (%zu poses, %s)\n", a.gt_path.c_str(), gt.size(), ToString(gt_format));
  std::printf("est: %s (%zu poses, %s)\n", a.est_path.c_str(), est.size(), ToString(est_format));
  std::printf("association: %zu matched, %zu gt and %zu est unmatched (max dt %g s)\n", ate.matched,
              ate.unmatched_gt, ate.unmatched_est, a.max_dt_ns * 1e-9);
  if (frames.decidable) {
    std::printf("body frames: gt travels along %s of its body frame, est along %s (%.1f deg%s)\n\n",
                DirectionText(frames.gt_direction).c_str(),
                DirectionText(frames.est_direction).c_str(), frames.angle_deg,
                frame_mismatch ? ", MISMATCH allowed by --allow-frame-mismatch" : "");
  } else {
    std::printf(
        "body frames: not checked (gt path %.3f m, est %.3f m; needs > %g m each with a dominant "
        "direction)\n\n",
        frames.gt_path_length_m, frames.est_path_length_m, kBodyFrameMinPathM);
  }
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
  std::printf("\nKITTI drift (devkit protocol, %s), lengths %s m, a start every %d frames\n",
              a.kitti.devkit_float ? "its float arithmetic" : "in double",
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
      "\nPer-axis errors (Kim et al. Table 1 style), mm, est - gt relative to the common start, in "
      "robot ground-plane axes (x forward, y left); files' body frame: %s (%s)\n",
      body_frame, body_frame_reason.c_str());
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
