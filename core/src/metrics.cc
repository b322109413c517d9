#include "stereobench/host/metrics.h"

#include "stereobench/error.h"
#include "strings.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <optional>
#include <tuple>
#include <utility>

namespace stereobench {
namespace {

using internal::Lower;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRadToDeg = 180.0 / M_PI;

struct Matched {
  std::vector<Eigen::Isometry3d> gt;
  std::vector<Eigen::Isometry3d> est;
  std::vector<int64_t> t_ns;  // gt times
  Association association;
};

std::string TimeRange(const std::vector<TimedPose>& poses) {
  if (poses.empty()) return "no poses";
  int64_t lo = poses.front().t_ns, hi = lo;
  for (const TimedPose& p : poses) {
    lo = std::min(lo, p.t_ns);
    hi = std::max(hi, p.t_ns);
  }
  // Integer arithmetic: epoch nanoseconds do not fit a double's 16 digits.
  auto seconds = [](int64_t t_ns) {
    char buf[40];
    std::snprintf(buf, sizeof(buf), "%s%lld.%09lld", t_ns < 0 ? "-" : "",
                  std::llabs(t_ns / 1'000'000'000), std::llabs(t_ns % 1'000'000'000));
    return std::string(buf);
  };
  return std::to_string(poses.size()) + " poses, t = " + seconds(lo) + " .. " + seconds(hi) + " s";
}

Matched MatchOrThrow(const std::vector<TimedPose>& gt, const std::vector<TimedPose>& est,
                     int64_t max_dt_ns, const char* what) {
  Matched m;
  m.association = AssociateByTime(gt, est, max_dt_ns);
  if (m.association.pairs.empty()) {
    char dt[32];
    std::snprintf(dt, sizeof(dt), "%.6g", max_dt_ns * 1e-9);
    throw Error(ErrorCode::kInput, std::string(what) + ": no estimate pose lies within " + dt +
                                       " s of a ground-truth pose (gt: " + TimeRange(gt) +
                                       "; est: " + TimeRange(est) +
                                       "); check the time units or raise the maximum difference");
  }
  m.gt.reserve(m.association.pairs.size());
  m.est.reserve(m.association.pairs.size());
  m.t_ns.reserve(m.association.pairs.size());
  for (const auto& [i, j] : m.association.pairs) {
    m.gt.push_back(gt[i].pose);
    m.est.push_back(est[j].pose);
    m.t_ns.push_back(gt[i].t_ns);
  }
  return m;
}

AxisErrorStats ToAxisStats(const std::vector<double>& errors_mm) {
  const ErrorStats s = ComputeErrorStats(errors_mm);
  AxisErrorStats a;
  a.average_mm = s.mean;
  a.rmse_mm = s.rmse;
  a.std_mm = s.std;
  a.min_signed_mm = s.min;
  a.max_signed_mm = s.max;
  a.max_abs_mm = s.count ? std::max(std::fabs(s.min), std::fabs(s.max)) : kNaN;
  a.count = s.count;
  return a;
}

}  // namespace

ErrorStats ComputeErrorStats(const std::vector<double>& values) {
  ErrorStats s;
  s.count = values.size();
  if (values.empty()) {
    s.rmse = s.mean = s.median = s.std = s.min = s.max = kNaN;
    return s;
  }
  const double n = static_cast<double>(values.size());
  double sum = 0.0, sum_sq = 0.0;
  s.min = s.max = values.front();
  for (double v : values) {
    sum += v;
    sum_sq += v * v;
    s.min = std::min(s.min, v);
    s.max = std::max(s.max, v);
  }
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  // Two-pass variance: sum_sq / n - mean^2 cancels badly when errors are large and similar.
  double var = 0.0;
  for (double v : values) var += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(var / n);
  std::vector<double> sorted = values;
  const size_t mid = sorted.size() / 2;
  std::nth_element(sorted.begin(), sorted.begin() + mid, sorted.end());
  s.median = sorted[mid];
  if (sorted.size() % 2 == 0) {
    s.median = 0.5 * (s.median + *std::max_element(sorted.begin(), sorted.begin() + mid));
  }
  return s;
}

CountStats ComputeCountStats(const std::vector<double>& per_frame) {
  CountStats c;
  c.count = per_frame.size();
  if (per_frame.empty()) {
    c.mean = c.min = c.max = c.sum = kNaN;
    return c;
  }
  c.min = c.max = per_frame.front();
  c.sum = 0.0;
  for (double v : per_frame) {
    c.sum += v;
    c.min = std::min(c.min, v);
    c.max = std::max(c.max, v);
  }
  c.mean = c.sum / static_cast<double>(per_frame.size());
  return c;
}

Association AssociateByTime(const std::vector<TimedPose>& gt, const std::vector<TimedPose>& est,
                            int64_t max_dt_ns) {
  if (max_dt_ns < 0) {
    throw Error(ErrorCode::kConfig,
                "association: max_dt_ns = " + std::to_string(max_dt_ns) + ", must be >= 0");
  }
  // gt indices sorted by time, so each estimate's candidates are one contiguous range.
  std::vector<size_t> gt_order(gt.size());
  std::iota(gt_order.begin(), gt_order.end(), 0);
  std::stable_sort(gt_order.begin(), gt_order.end(),
                   [&](size_t a, size_t b) { return gt[a].t_ns < gt[b].t_ns; });
  std::vector<std::tuple<int64_t, size_t, size_t>> candidates;  // |dt|, gt, est
  for (size_t j = 0; j < est.size(); ++j) {
    const int64_t t = est[j].t_ns;
    auto it = std::lower_bound(gt_order.begin(), gt_order.end(), t - max_dt_ns,
                               [&](size_t a, int64_t v) { return gt[a].t_ns < v; });
    for (; it != gt_order.end() && gt[*it].t_ns <= t + max_dt_ns; ++it) {
      candidates.emplace_back(std::llabs(gt[*it].t_ns - t), *it, j);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> gt_used(gt.size(), false), est_used(est.size(), false);
  Association a;
  for (const auto& [dt, i, j] : candidates) {
    if (gt_used[i] || est_used[j]) continue;
    gt_used[i] = est_used[j] = true;
    a.pairs.emplace_back(i, j);
  }
  std::sort(a.pairs.begin(), a.pairs.end(),
            [&](const auto& p, const auto& q) { return gt[p.first].t_ns < gt[q.first].t_ns; });
  a.unmatched_gt = gt.size() - a.pairs.size();
  a.unmatched_est = est.size() - a.pairs.size();
  return a;
}

const char* ToString(Alignment alignment) {
  switch (alignment) {
    case Alignment::kNone:
      return "none";
    case Alignment::kFirstPose:
      return "first";
    case Alignment::kSE2:
      return "se2";
    case Alignment::kSE3:
      return "se3";
    case Alignment::kSim3:
      return "sim3";
  }
  return "?";
}

Alignment ParseAlignment(const std::string& name) {
  const std::string n = Lower(name);
  for (Alignment a : {Alignment::kNone, Alignment::kFirstPose, Alignment::kSE2, Alignment::kSE3,
                      Alignment::kSim3}) {
    if (n == ToString(a)) return a;
  }
  throw Error(ErrorCode::kConfig,
              "unknown alignment '" + name + "': expected one of none, first, se2, se3, sim3");
}

Eigen::Isometry3d AlignmentTransform::Apply(const Eigen::Isometry3d& est_world_from_robot) const {
  Eigen::Isometry3d out;
  out.linear() = gt_from_est.linear() * est_world_from_robot.linear();
  out.translation() = scale * (gt_from_est.linear() * est_world_from_robot.translation()) +
                      gt_from_est.translation();
  return out;
}

namespace {

// Ratio of the second to the first eigenvalue of a point set's scatter: 0 for points on a line.
double LineDegeneracy(const std::vector<Eigen::Isometry3d>& poses) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : poses) mean += p.translation();
  mean /= static_cast<double>(poses.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : poses) {
    const Eigen::Vector3d d = p.translation() - mean;
    scatter += d * d.transpose();
  }
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues();
  return ev(2) > 0 ? ev(1) / ev(2) : 1.0;
}

// When the ground truth is a straight line, the positions leave the rotation about that line
// undetermined (Umeyama's cross-covariance has rank 1), and Umeyama returns an arbitrary roll: a
// 180-degree one is as good as none. Any rotation about the gt line leaves every distance from an
// aligned estimate to its gt point (on the line) unchanged, so the translation errors are exactly
// Umeyama's; the orientations then decide the roll: the angle phi about the line's direction a
// that maximises sum_i trace(R_gt_i^T Rot(a, phi) R R_est_i) is atan2(tr([a]x M), tr M - a^T M a)
// with M = sum_i R R_est_i R_gt_i^T. Ground truth that is only nearly straight keeps Umeyama's
// rotation untouched, as the reference tools compute it.
void ResolveRotationAboutLine(const std::vector<Eigen::Isometry3d>& gt,
                              const std::vector<Eigen::Isometry3d>& est, AlignmentTransform* t) {
  constexpr double kLineRatio = 1e-12;  // numerically collinear
  if (gt.size() < 2 || LineDegeneracy(gt) > kLineRatio) return;
  Eigen::Vector3d gt_mean = Eigen::Vector3d::Zero(), est_mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < gt.size(); ++i) {
    gt_mean += gt[i].translation();
    est_mean += est[i].translation();
  }
  gt_mean /= static_cast<double>(gt.size());
  est_mean /= static_cast<double>(gt.size());
  Eigen::Vector3d a = gt.back().translation() - gt.front().translation();
  if (a.norm() < 1e-9) return;
  a.normalize();
  const Eigen::Matrix3d r = t->gt_from_est.linear();
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < gt.size(); ++i) {
    m += r * est[i].linear() * gt[i].linear().transpose();
  }
  Eigen::Matrix3d skew;
  skew << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  const double phi = std::atan2((skew * m).trace(), m.trace() - a.dot(m * a));
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(phi, a).toRotationMatrix();
  t->gt_from_est.linear() = rot * r;
  t->gt_from_est.translation() = gt_mean - t->scale * (t->gt_from_est.linear() * est_mean);
}

}  // namespace

AlignmentTransform ComputeAlignment(const std::vector<Eigen::Isometry3d>& gt,
                                    const std::vector<Eigen::Isometry3d>& est,
                                    Alignment alignment) {
  SB_CHECK(gt.size() == est.size());
  const size_t n = gt.size();
  const size_t needed = alignment == Alignment::kNone        ? 0
                        : alignment == Alignment::kFirstPose ? 1
                        : alignment == Alignment::kSE2       ? 2
                                                             : 3;
  if (n < needed) {
    throw Error(ErrorCode::kInput, std::string("alignment ") + ToString(alignment) + " needs " +
                                       std::to_string(needed) + " matched poses, got " +
                                       std::to_string(n));
  }
  AlignmentTransform t;
  switch (alignment) {
    case Alignment::kNone:
      return t;
    case Alignment::kFirstPose:
      t.gt_from_est = gt.front() * est.front().inverse();
      return t;
    case Alignment::kSE2: {
      // Planar Procrustes in closed form: with centred points a_k (est) and b_k (gt), the
      // rotation minimizing sum ||b_k - R a_k||^2 has angle atan2(sum a x b, sum a . b). (Also
      // avoids a GCC false positive in Eigen::umeyama's fixed-size 2-D path.)
      Eigen::Vector2d est_mean = Eigen::Vector2d::Zero(), gt_mean = Eigen::Vector2d::Zero();
      for (size_t k = 0; k < n; ++k) {
        est_mean += est[k].translation().head<2>();
        gt_mean += gt[k].translation().head<2>();
      }
      est_mean /= static_cast<double>(n);
      gt_mean /= static_cast<double>(n);
      double dot = 0.0, cross = 0.0;
      for (size_t k = 0; k < n; ++k) {
        const Eigen::Vector2d a = est[k].translation().head<2>() - est_mean;
        const Eigen::Vector2d b = gt[k].translation().head<2>() - gt_mean;
        dot += a.dot(b);
        cross += a.x() * b.y() - a.y() * b.x();
      }
      const double yaw_rad = std::atan2(cross, dot);
      const Eigen::Matrix2d r = Eigen::Rotation2Dd(yaw_rad).toRotationMatrix();
      t.gt_from_est.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).matrix();
      t.gt_from_est.translation() << gt_mean - r * est_mean, 0.0;
      return t;
    }
    case Alignment::kSE3:
    case Alignment::kSim3: {
      Eigen::Matrix3Xd src(3, n), dst(3, n);
      for (size_t k = 0; k < n; ++k) {
        src.col(k) = est[k].translation();
        dst.col(k) = gt[k].translation();
      }
      const bool with_scale = alignment == Alignment::kSim3;
      if (with_scale) {
        const Eigen::Vector3d mean = src.rowwise().mean();
        if ((src.colwise() - mean).squaredNorm() / static_cast<double>(n) < 1e-18) {
          throw Error(ErrorCode::kInput,
                      "alignment sim3: the estimate positions do not spread (all equal), so the "
                      "scale is undefined; use se3 or first");
        }
      }
      const Eigen::Matrix4d m = Eigen::umeyama(src, dst, with_scale);
      const Eigen::Matrix3d sr = m.topLeftCorner<3, 3>();
      // Umeyama returns [sR | t]; every column of sR has norm s.
      t.scale = with_scale ? sr.col(0).norm() : 1.0;
      t.gt_from_est.linear() = sr / t.scale;
      t.gt_from_est.translation() = m.topRightCorner<3, 1>();
      ResolveRotationAboutLine(gt, est, &t);
      return t;
    }
  }
  return t;
}

AteResult ComputeAte(const std::vector<TimedPose>& gt, const std::vector<TimedPose>& est,
                     const AteOptions& options) {
  const Matched m = MatchOrThrow(gt, est, options.max_dt_ns, "ATE");
  AteResult r;
  r.alignment = options.alignment;
  r.transform = ComputeAlignment(m.gt, m.est, options.alignment);
  r.matched = m.gt.size();
  r.unmatched_gt = m.association.unmatched_gt;
  r.unmatched_est = m.association.unmatched_est;
  std::vector<double> rot_deg;
  rot_deg.reserve(r.matched);
  r.translation_errors_m.reserve(r.matched);
  r.aligned_est.reserve(r.matched);
  r.t_ns = m.t_ns;
  for (size_t k = 0; k < r.matched; ++k) {
    const Eigen::Isometry3d aligned = r.transform.Apply(m.est[k]);
    r.translation_errors_m.push_back((aligned.translation() - m.gt[k].translation()).norm());
    rot_deg.push_back(RotationAngleDeg(m.gt[k].linear().transpose() * aligned.linear()));
    r.aligned_est.push_back(TimedPose{est[m.association.pairs[k].second].t_ns, aligned});
  }
  r.translation_m = ComputeErrorStats(r.translation_errors_m);
  r.rotation_deg = ComputeErrorStats(rot_deg);
  return r;
}

RpeResult ComputeRpe(const std::vector<TimedPose>& gt, const std::vector<TimedPose>& est,
                     const RpeOptions& options) {
  if (options.unit == RpeDeltaUnit::kFrames &&
      !(options.delta >= 1 && options.delta == std::floor(options.delta))) {
    throw Error(ErrorCode::kConfig, "RPE: delta = " + std::to_string(options.delta) +
                                        " frames, must be an integer >= 1");
  }
  if (options.unit == RpeDeltaUnit::kMeters && !(options.delta > 0)) {
    throw Error(ErrorCode::kConfig,
                "RPE: delta = " + std::to_string(options.delta) + " m, must be > 0");
  }
  if (!(options.est_scale > 0)) {
    throw Error(ErrorCode::kConfig,
                "RPE: est_scale = " + std::to_string(options.est_scale) + ", must be > 0");
  }
  const Matched m = MatchOrThrow(gt, est, options.max_dt_ns, "RPE");
  const size_t n = m.gt.size();
  std::vector<std::pair<size_t, size_t>> ij;
  if (options.unit == RpeDeltaUnit::kFrames) {
    const size_t d = static_cast<size_t>(options.delta);
    for (size_t i = 0; i + d < n; i += options.all_pairs ? 1 : d) ij.emplace_back(i, i + d);
  } else {
    const std::vector<double> dist = PathDistances(m.gt);
    size_t i = 0;
    size_t j = 0;
    while (i < n) {
      // dist is non-decreasing, so j only moves forward as i does.
      j = std::max(j, i + 1);
      while (j < n && dist[j] - dist[i] < options.delta) ++j;
      if (j >= n) break;
      ij.emplace_back(i, j);
      i = options.all_pairs ? i + 1 : j;
    }
  }
  RpeResult r;
  r.matched = n;
  r.pairs = ij.size();
  std::vector<double> trans, rot;
  trans.reserve(ij.size());
  rot.reserve(ij.size());
  for (const auto& [i, j] : ij) {
    const Eigen::Isometry3d gt_rel = m.gt[i].inverse() * m.gt[j];
    Eigen::Isometry3d est_rel = m.est[i].inverse() * m.est[j];
    est_rel.translation() *= options.est_scale;
    const Eigen::Isometry3d e = gt_rel.inverse() * est_rel;
    trans.push_back(e.translation().norm());
    rot.push_back(RotationAngleDeg(e.linear()));
  }
  r.translation_m = ComputeErrorStats(trans);
  r.rotation_deg = ComputeErrorStats(rot);
  return r;
}

namespace {

// The devkit's 4x4 libviso Matrix (FLOAT = double), with its own product and inverse, so that the
// doubles cast to float below are the devkit's to the last bit.
struct DevkitMatrix {
  double val[4][4];
};

// loadPoses: Matrix::eye(4), then the 3x4 values; the last row stays exactly 0 0 0 1.
DevkitMatrix ToDevkitMatrix(const Eigen::Isometry3d& pose) {
  DevkitMatrix m{};
  const Eigen::Matrix4d p = pose.matrix();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) m.val[i][j] = p(i, j);
  }
  m.val[3][3] = 1.0;
  return m;
}

// Matrix::operator*: C starts at zero and accumulates over k in order.
DevkitMatrix DevkitProduct(const DevkitMatrix& a, const DevkitMatrix& b) {
  DevkitMatrix c{};
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      for (int k = 0; k < 4; ++k) c.val[i][j] += a.val[i][k] * b.val[k][j];
    }
  }
  return c;
}

// Matrix::inv: B = eye(4), B.solve(A), Gauss-Jordan elimination with full pivoting (Numerical
// Recipes' gaussj). B ends up the inverse with its rows in order; the devkit's final column
// unscramble touches only A. Poses are rigid or nearly (a file's 7-digit rotations), so the
// devkit's singularity test (|pivot| < 1e-20) never fires.
DevkitMatrix DevkitInverse(const DevkitMatrix& m) {
  DevkitMatrix a = m;
  DevkitMatrix b{};
  for (int i = 0; i < 4; ++i) b.val[i][i] = 1.0;
  int ipiv[4] = {0, 0, 0, 0};
  int irow = 0, icol = 0;
  for (int i = 0; i < 4; ++i) {
    double big = 0.0;
    for (int j = 0; j < 4; ++j) {
      if (ipiv[j] == 1) continue;
      for (int k = 0; k < 4; ++k) {
        if (ipiv[k] == 0 && std::fabs(a.val[j][k]) >= big) {
          big = std::fabs(a.val[j][k]);
          irow = j;
          icol = k;
        }
      }
    }
    ++ipiv[icol];
    if (irow != icol) {
      for (int l = 0; l < 4; ++l) std::swap(a.val[irow][l], a.val[icol][l]);
      for (int l = 0; l < 4; ++l) std::swap(b.val[irow][l], b.val[icol][l]);
    }
    const double pivinv = 1.0 / a.val[icol][icol];
    a.val[icol][icol] = 1.0;
    for (int l = 0; l < 4; ++l) a.val[icol][l] *= pivinv;
    for (int l = 0; l < 4; ++l) b.val[icol][l] *= pivinv;
    for (int ll = 0; ll < 4; ++ll) {
      if (ll == icol) continue;
      const double dum = a.val[ll][icol];
      a.val[ll][icol] = 0.0;
      for (int l = 0; l < 4; ++l) a.val[ll][l] -= a.val[icol][l] * dum;
      for (int l = 0; l < 4; ++l) b.val[ll][l] -= b.val[icol][l] * dum;
    }
  }
  return b;
}

// trajectoryDistances: vector<float>; dx, dy, dz are double differences stored in float, and the
// norm and the running sum are float.
std::vector<float> DevkitDistances(const std::vector<Eigen::Isometry3d>& poses) {
  std::vector<float> dist;
  dist.reserve(poses.size());
  if (poses.empty()) return dist;
  dist.push_back(0.0f);
  for (size_t i = 1; i < poses.size(); ++i) {
    const Eigen::Vector3d& p1 = poses[i - 1].translation();
    const Eigen::Vector3d& p2 = poses[i].translation();
    const float dx = static_cast<float>(p1.x() - p2.x());
    const float dy = static_cast<float>(p1.y() - p2.y());
    const float dz = static_cast<float>(p1.z() - p2.z());
    dist.push_back(dist[i - 1] + std::sqrt(dx * dx + dy * dy + dz * dz));
  }
  return dist;
}

// rotationError: `float d = 0.5*(a+b+c-1.0);` sums a + b + c in float, subtracts the double 1.0
// and halves in double, stores in float; acos of the clamped float is acosf.
float DevkitRotationError(const DevkitMatrix& e) {
  const float a = static_cast<float>(e.val[0][0]);
  const float b = static_cast<float>(e.val[1][1]);
  const float c = static_cast<float>(e.val[2][2]);
  const float d = static_cast<float>(0.5 * (static_cast<double>(a + b + c) - 1.0));
  return std::acos(std::max(std::min(d, 1.0f), -1.0f));
}

// translationError: dx, dy, dz float, the norm in float.
float DevkitTranslationError(const DevkitMatrix& e) {
  const float dx = static_cast<float>(e.val[0][3]);
  const float dy = static_cast<float>(e.val[1][3]);
  const float dz = static_cast<float>(e.val[2][3]);
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// calcSequenceErrors in the devkit's arithmetic; `dist` is DevkitDistances(gt).
std::vector<KittiSegmentError> DevkitSegments(const std::vector<Eigen::Isometry3d>& gt,
                                              const std::vector<Eigen::Isometry3d>& est,
                                              const KittiDriftOptions& options) {
  const std::vector<float> dist = DevkitDistances(gt);
  std::vector<DevkitMatrix> gt_m, est_m;
  gt_m.reserve(gt.size());
  est_m.reserve(est.size());
  for (const auto& p : gt) gt_m.push_back(ToDevkitMatrix(p));
  for (const auto& p : est) est_m.push_back(ToDevkitMatrix(p));
  std::vector<KittiSegmentError> out;
  const size_t n = gt.size();
  for (size_t first = 0; first < n; first += static_cast<size_t>(options.step_frames)) {
    for (double len_m : options.lengths_m) {
      const float len = static_cast<float>(len_m);  // the devkit's lengths[] are float
      size_t last = first;
      while (last < n && !(dist[last] > dist[first] + len)) ++last;
      if (last >= n) continue;
      const DevkitMatrix delta_gt = DevkitProduct(DevkitInverse(gt_m[first]), gt_m[last]);
      const DevkitMatrix delta_est = DevkitProduct(DevkitInverse(est_m[first]), est_m[last]);
      const DevkitMatrix pose_error = DevkitProduct(DevkitInverse(delta_est), delta_gt);
      const float r_err = DevkitRotationError(pose_error);
      const float t_err = DevkitTranslationError(pose_error);
      KittiSegmentError s;
      s.first_frame = first;
      s.last_frame = last;
      s.length_m = len;
      // errors(first_frame, r_err/len, t_err/len, ...): float members.
      s.t_err = t_err / len;
      s.r_err_rad_per_m = r_err / len;
      out.push_back(s);
    }
  }
  return out;
}

// saveStats (and saveErrorPlots per length): float sums in segment order, divided by the float
// count in float. `only_length` (the float length) selects one length's segments.
struct DevkitMean {
  float t_err = 0.0f;  // m/m
  float r_err = 0.0f;  // rad/m
  size_t segments = 0;
};
DevkitMean DevkitMeans(const std::vector<KittiSegmentError>& segments,
                       std::optional<float> only_length) {
  float t_err = 0.0f, r_err = 0.0f, num = 0.0f;
  DevkitMean mean;
  for (const KittiSegmentError& s : segments) {
    if (only_length && s.length_m != *only_length) continue;
    t_err += static_cast<float>(s.t_err);
    r_err += static_cast<float>(s.r_err_rad_per_m);
    num += 1.0f;
    ++mean.segments;
  }
  mean.t_err = t_err / num;
  mean.r_err = r_err / num;
  return mean;
}

}  // namespace

KittiDriftResult ComputeKittiDrift(const std::vector<TimedPose>& gt,
                                   const std::vector<TimedPose>& est,
                                   const KittiDriftOptions& options) {
  if (options.step_frames < 1) {
    throw Error(ErrorCode::kConfig, "KITTI drift: step_frames = " +
                                        std::to_string(options.step_frames) + ", must be >= 1");
  }
  if (options.lengths_m.empty()) {
    throw Error(ErrorCode::kConfig, "KITTI drift: lengths_m is empty, give at least one length");
  }
  for (double len : options.lengths_m) {
    if (!(len > 0)) {
      throw Error(ErrorCode::kConfig,
                  "KITTI drift: segment length " + std::to_string(len) + " m, must be > 0");
    }
  }
  const Matched m = MatchOrThrow(gt, est, options.max_dt_ns, "KITTI drift");
  const std::vector<double> dist = PathDistances(m.gt);
  KittiDriftResult r;
  r.matched = m.gt.size();
  r.path_length_m = dist.back();
  if (options.devkit_float) {
    r.per_segment = DevkitSegments(m.gt, m.est, options);
    r.segments = r.per_segment.size();
    if (r.segments == 0) {
      r.t_err_percent = r.r_err_deg_per_100m = kNaN;
      return r;
    }
    // The float means, converted in double: x 100 to per cent, x 180/pi x 100 to deg/100 m.
    const DevkitMean all = DevkitMeans(r.per_segment, std::nullopt);
    r.t_err_percent = 100.0 * static_cast<double>(all.t_err);
    r.r_err_deg_per_100m = 100.0 * kRadToDeg * static_cast<double>(all.r_err);
    for (double len : options.lengths_m) {
      const DevkitMean one = DevkitMeans(r.per_segment, static_cast<float>(len));
      if (one.segments == 0) continue;
      KittiLengthError l;
      l.length_m = len;
      l.segments = one.segments;
      l.t_err_percent = 100.0 * static_cast<double>(one.t_err);
      l.r_err_deg_per_100m = 100.0 * kRadToDeg * static_cast<double>(one.r_err);
      r.per_length.push_back(l);
    }
    return r;
  }
  const size_t n = m.gt.size();
  for (size_t first = 0; first < n; first += static_cast<size_t>(options.step_frames)) {
    for (double len : options.lengths_m) {
      // The devkit's lastFrameFromSegmentLength: strictly more than `len` along gt.
      size_t last = first;
      while (last < n && !(dist[last] > dist[first] + len)) ++last;
      if (last >= n) continue;
      const Eigen::Isometry3d delta_gt = m.gt[first].inverse() * m.gt[last];
      const Eigen::Isometry3d delta_est = m.est[first].inverse() * m.est[last];
      const Eigen::Isometry3d pose_error = delta_est.inverse() * delta_gt;
      KittiSegmentError s;
      s.first_frame = first;
      s.last_frame = last;
      s.length_m = len;
      s.t_err = pose_error.translation().norm() / len;
      s.r_err_rad_per_m = RotationAngleDeg(pose_error.linear()) / kRadToDeg / len;
      r.per_segment.push_back(s);
    }
  }
  r.segments = r.per_segment.size();
  if (r.segments == 0) {
    r.t_err_percent = r.r_err_deg_per_100m = kNaN;
    return r;
  }
  double t_sum = 0.0, r_sum = 0.0;
  for (const KittiSegmentError& s : r.per_segment) {
    t_sum += s.t_err;
    r_sum += s.r_err_rad_per_m;
  }
  r.t_err_percent = 100.0 * t_sum / static_cast<double>(r.segments);
  r.r_err_deg_per_100m = 100.0 * kRadToDeg * r_sum / static_cast<double>(r.segments);
  for (double len : options.lengths_m) {
    KittiLengthError l;
    l.length_m = len;
    double ts = 0.0, rs = 0.0;
    for (const KittiSegmentError& s : r.per_segment) {
      if (s.length_m != len) continue;
      ++l.segments;
      ts += s.t_err;
      rs += s.r_err_rad_per_m;
    }
    if (l.segments == 0) continue;
    l.t_err_percent = 100.0 * ts / static_cast<double>(l.segments);
    l.r_err_deg_per_100m = 100.0 * kRadToDeg * rs / static_cast<double>(l.segments);
    r.per_length.push_back(l);
  }
  return r;
}

PaperAxisErrors ComputePaperAxisErrors(const std::vector<TimedPose>& gt,
                                       const std::vector<TimedPose>& est, int64_t max_dt_ns,
                                       const Eigen::Matrix3d& robot_from_body_rotation) {
  const Matched m = MatchOrThrow(gt, est, max_dt_ns, "paper axis errors");
  const Eigen::Isometry3d gt0_inv = m.gt.front().inverse();
  const Eigen::Isometry3d est0_inv = m.est.front().inverse();
  std::vector<double> ex_mm, ey_mm;
  ex_mm.reserve(m.gt.size());
  ey_mm.reserve(m.gt.size());
  for (size_t k = 0; k < m.gt.size(); ++k) {
    // In the first body frame, then in the robot's axes (the identity changes no bit: 1 x + 0 y
    // + 0 z is x exactly).
    const Eigen::Vector3d e = robot_from_body_rotation * ((est0_inv * m.est[k]).translation() -
                                                          (gt0_inv * m.gt[k]).translation());
    ex_mm.push_back(1000.0 * e.x());
    ey_mm.push_back(1000.0 * e.y());
  }
  PaperAxisErrors p;
  p.x = ToAxisStats(ex_mm);
  p.y = ToAxisStats(ey_mm);
  p.matched = m.gt.size();
  return p;
}

BodyFrameCheck CheckBodyFrames(const std::vector<TimedPose>& gt, const std::vector<TimedPose>& est,
                               int64_t max_dt_ns) {
  const Matched m = MatchOrThrow(gt, est, max_dt_ns, "body frame check");
  // Sum of t(pose_{i-1}^-1 pose_i) = R_{i-1}^T (p_i - p_{i-1}), and the path length.
  auto travel = [](const std::vector<Eigen::Isometry3d>& poses, Eigen::Vector3d* direction,
                   double* path_m, double* straightness) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double path = 0.0;
    for (size_t i = 1; i < poses.size(); ++i) {
      const Eigen::Vector3d d = poses[i].translation() - poses[i - 1].translation();
      path += d.norm();
      sum += poses[i - 1].linear().transpose() * d;
    }
    *path_m = path;
    *straightness = path > 0 ? sum.norm() / path : 0.0;
    *direction = sum.norm() > 0 ? Eigen::Vector3d(sum.normalized()) : Eigen::Vector3d::Zero();
    return path > kBodyFrameMinPathM && *straightness >= kBodyFrameMinStraightness;
  };
  BodyFrameCheck c;
  c.matched = m.gt.size();
  c.gt_decidable = travel(m.gt, &c.gt_direction, &c.gt_path_length_m, &c.gt_straightness);
  c.est_decidable = travel(m.est, &c.est_direction, &c.est_path_length_m, &c.est_straightness);
  c.decidable = c.gt_decidable && c.est_decidable;
  // atan2 of the cross and dot products: acos of the dot loses digits near 0 and 180 degrees.
  c.angle_deg = c.decidable ? kRadToDeg * std::atan2(c.gt_direction.cross(c.est_direction).norm(),
                                                     c.gt_direction.dot(c.est_direction))
                            : kNaN;
  return c;
}

double RotationAngleDeg(const Eigen::Matrix3d& rotation) {
  // Through the quaternion rather than acos(trace): acos loses half the digits near 0 rad.
  const Eigen::Quaterniond q(rotation);
  return kRadToDeg * 2.0 * std::atan2(q.vec().norm(), std::fabs(q.w()));
}

std::vector<double> PathDistances(const std::vector<Eigen::Isometry3d>& poses) {
  std::vector<double> dist;
  dist.reserve(poses.size());
  if (poses.empty()) return dist;
  dist.push_back(0.0);
  for (size_t i = 1; i < poses.size(); ++i) {
    dist.push_back(dist.back() + (poses[i].translation() - poses[i - 1].translation()).norm());
  }
  return dist;
}

}  // namespace stereobench
