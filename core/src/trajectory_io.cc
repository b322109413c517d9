#include "stereobench/host/trajectory_io.h"

#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"
#include "stereobench/text_table.h"
#include "strings.h"

#include <Eigen/SVD>

#include <algorithm>
#include <cctype>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace stereobench {
namespace {

using internal::Lower;

constexpr int64_t kKittiFramePeriodNs = 100'000'000;  // KITTI's cameras run at 10 Hz

std::string RowWhere(const std::string& file, const TextRow& row) {
  return file + ":" + std::to_string(row.line);
}

// Seconds as text -> nanoseconds. Plain decimals ("1305031102.175304") are converted digit by
// digit, because a double holds only ~16 significant digits and epoch seconds need 19 for ns;
// anything else (exponents, as in KITTI's times.txt) goes through strtod.
int64_t ParseSecondsField(const std::string& file, const TextRow& row, size_t column,
                          const char* what) {
  ExpectColumns(file, row, column + 1, what, /*at_least=*/true);
  const std::string& s = row.fields[column];
  size_t i = 0;
  bool negative = false;
  if (i < s.size() && (s[i] == '-' || s[i] == '+')) negative = s[i++] == '-';
  int64_t whole = 0;
  int64_t frac_ns = 0;
  int int_digits = 0, frac_digits = 0;
  bool plain = true;
  for (; i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])); ++i, ++int_digits) {
    if (int_digits >= 11) plain = false;  // beyond ~3000 years: let strtod report it
    if (plain) whole = whole * 10 + (s[i] - '0');
  }
  // int64 nanoseconds end at 9223372036.854775807 s: larger whole seconds would overflow below.
  if (whole > 9'223'372'035) plain = false;
  if (i < s.size() && s[i] == '.') {
    ++i;
    for (; i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])); ++i, ++frac_digits) {
      if (frac_digits < 9) frac_ns = frac_ns * 10 + (s[i] - '0');
    }
  }
  if (plain && i == s.size() && int_digits + frac_digits > 0) {
    for (int d = frac_digits; d < 9; ++d) frac_ns *= 10;
    const int64_t ns = whole * 1'000'000'000 + frac_ns;
    return negative ? -ns : ns;
  }
  const double v = ParseDoubleField(file, row, column, what);
  if (std::fabs(v) > 9.2e9) {
    throw Error(ErrorCode::kInput, RowWhere(file, row) + ": column " + std::to_string(column + 1) +
                                       " (" + what + "): time " + s + " s is out of range");
  }
  return std::llround(v * 1e9);
}

Eigen::Quaterniond CheckedQuaternion(const std::string& file, const TextRow& row, double w,
                                     double x, double y, double z) {
  Eigen::Quaterniond q(w, x, y, z);
  const double norm = q.norm();
  if (!(std::fabs(norm - 1.0) <= 1e-2)) {
    char buf[128];
    std::snprintf(buf, sizeof(buf), ": quaternion norm is %.6g, expected 1 (unit quaternion)",
                  norm);
    throw Error(ErrorCode::kInput, RowWhere(file, row) + buf);
  }
  q.normalize();
  return q;
}

void CheckIncreasing(const std::string& file, const std::vector<TextRow>& rows,
                     const std::vector<TimedPose>& poses) {
  for (size_t i = 1; i < poses.size(); ++i) {
    if (poses[i].t_ns <= poses[i - 1].t_ns) {
      throw Error(ErrorCode::kInput,
                  RowWhere(file, rows[i]) +
                      ": timestamps must strictly increase: " + std::to_string(poses[i].t_ns) +
                      " ns follows " + std::to_string(poses[i - 1].t_ns) + " ns (line " +
                      std::to_string(rows[i - 1].line) + ")");
    }
  }
}

std::vector<TimedPose> ParseTum(const std::string& file, const std::vector<TextRow>& rows) {
  std::vector<TimedPose> out;
  out.reserve(rows.size());
  for (const TextRow& row : rows) {
    ExpectColumns(file, row, 8, "t_s x y z qx qy qz qw");
    TimedPose p;
    p.t_ns = ParseSecondsField(file, row, 0, "t_s");
    const Eigen::Vector3d t(ParseDoubleField(file, row, 1, "x"),
                            ParseDoubleField(file, row, 2, "y"),
                            ParseDoubleField(file, row, 3, "z"));
    const Eigen::Quaterniond q = CheckedQuaternion(
        file, row, ParseDoubleField(file, row, 7, "qw"), ParseDoubleField(file, row, 4, "qx"),
        ParseDoubleField(file, row, 5, "qy"), ParseDoubleField(file, row, 6, "qz"));
    p.pose.linear() = q.toRotationMatrix();
    p.pose.translation() = t;
    out.push_back(p);
  }
  CheckIncreasing(file, rows, out);
  return out;
}

std::vector<TimedPose> ParseKitti(const std::string& file, const std::vector<TextRow>& rows) {
  static const char* const kNames[12] = {"r00", "r01", "r02", "tx",  "r10", "r11",
                                         "r12", "ty",  "r20", "r21", "r22", "tz"};
  std::vector<TimedPose> out;
  out.reserve(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const TextRow& row = rows[i];
    ExpectColumns(file, row, 12, "3x4 row-major [R|t]");
    Eigen::Matrix<double, 3, 4> m;
    for (int k = 0; k < 12; ++k) m(k / 4, k % 4) = ParseDoubleField(file, row, k, kNames[k]);
    const Eigen::Matrix3d r = m.leftCols<3>();
    const double ortho_err =
        (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (!(ortho_err <= 1e-3) || r.determinant() < 0) {
      char buf[160];
      std::snprintf(buf, sizeof(buf),
                    ": the 3x3 part is not a rotation (|R^T R - I| = %.3g, det = %.3g)", ortho_err,
                    r.determinant());
      throw Error(ErrorCode::kInput, RowWhere(file, row) + buf);
    }
    // Nearest rotation (polar decomposition): the files carry 7 digits, so R is orthonormal only
    // to ~1e-7, and the metrics assume an exact rotation.
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
    TimedPose p;
    p.t_ns = static_cast<int64_t>(i) * kKittiFramePeriodNs;
    p.pose.linear() = svd.matrixU() * svd.matrixV().transpose();
    p.pose.translation() = m.col(3);
    out.push_back(p);
  }
  return out;
}

std::vector<TimedPose> ParseEuroc(const std::string& file, const std::vector<TextRow>& rows) {
  std::vector<TimedPose> out;
  out.reserve(rows.size());
  for (const TextRow& row : rows) {
    ExpectColumns(file, row, 8, "timestamp [ns], p_RS_R_x, p_RS_R_y, p_RS_R_z, q_RS_w, ..., q_RS_z",
                  /*at_least=*/true);
    TimedPose p;
    p.t_ns = ParseIntField(file, row, 0, "timestamp [ns]");
    const Eigen::Vector3d t(ParseDoubleField(file, row, 1, "p_RS_R_x"),
                            ParseDoubleField(file, row, 2, "p_RS_R_y"),
                            ParseDoubleField(file, row, 3, "p_RS_R_z"));
    const Eigen::Quaterniond q = CheckedQuaternion(
        file, row, ParseDoubleField(file, row, 4, "q_RS_w"),
        ParseDoubleField(file, row, 5, "q_RS_x"), ParseDoubleField(file, row, 6, "q_RS_y"),
        ParseDoubleField(file, row, 7, "q_RS_z"));
    p.pose.linear() = q.toRotationMatrix();
    p.pose.translation() = t;
    out.push_back(p);
  }
  CheckIncreasing(file, rows, out);
  return out;
}

bool HasCsvExtension(const std::string& path) {
  return path.size() >= 4 && Lower(path.substr(path.size() - 4)) == ".csv";
}

// Format from the first data row: a comma means EuRoC, else 8 columns TUM and 12 KITTI.
TrajectoryFormat DetectFromText(const std::string& text, const std::string& name) {
  TextTableOptions opts;
  opts.separator = ' ';
  const std::vector<TextRow> rows = ParseTextTable(text, name, opts);
  if (rows.empty()) {
    throw Error(ErrorCode::kInput, name + ": no poses (the file is empty or only comments)");
  }
  const TextRow& first = rows.front();
  bool has_comma = false;
  for (const std::string& f : first.fields) has_comma |= f.find(',') != std::string::npos;
  if (has_comma) return TrajectoryFormat::kEuroc;
  if (first.fields.size() == 8) return TrajectoryFormat::kTum;
  if (first.fields.size() == 12) return TrajectoryFormat::kKitti;
  throw Error(ErrorCode::kInput,
              RowWhere(name, first) +
                  ": cannot tell the trajectory format: expected 8 columns (TUM: t_s x y z qx qy "
                  "qz qw), 12 (KITTI: 3x4 row-major) or a comma-separated EuRoC row, got " +
                  std::to_string(first.fields.size()) + " columns; pass the format explicitly");
}

std::string FormatDouble(double v) {
  // Shortest of %.15g..%.17g that reads back as the same double: lossless, and 0.1 stays 0.1.
  char buf[40];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string FormatSeconds(int64_t t_ns) {
  char buf[48];
  const bool negative = t_ns < 0;
  const uint64_t a =
      negative ? static_cast<uint64_t>(-(t_ns + 1)) + 1 : static_cast<uint64_t>(t_ns);
  std::snprintf(buf, sizeof(buf), "%s%" PRIu64 ".%09" PRIu64, negative ? "-" : "",
                a / 1'000'000'000u, a % 1'000'000'000u);
  return buf;
}

}  // namespace

const char* ToString(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kAuto:
      return "auto";
    case TrajectoryFormat::kTum:
      return "tum";
    case TrajectoryFormat::kKitti:
      return "kitti";
    case TrajectoryFormat::kEuroc:
      return "euroc";
  }
  return "?";
}

TrajectoryFormat ParseTrajectoryFormat(const std::string& name) {
  const std::string n = Lower(name);
  for (TrajectoryFormat f : {TrajectoryFormat::kAuto, TrajectoryFormat::kTum,
                             TrajectoryFormat::kKitti, TrajectoryFormat::kEuroc}) {
    if (n == ToString(f)) return f;
  }
  throw Error(ErrorCode::kConfig,
              "unknown trajectory format '" + name + "': expected one of auto, tum, kitti, euroc");
}

TrajectoryFormat DetectTrajectoryFormat(const std::string& path) {
  if (HasCsvExtension(path)) return TrajectoryFormat::kEuroc;
  return DetectFromText(ReadFileOrThrow(path), path);
}

std::vector<TimedPose> ParseTrajectory(const std::string& text, const std::string& name,
                                       TrajectoryFormat format) {
  if (format == TrajectoryFormat::kAuto) format = DetectFromText(text, name);
  TextTableOptions opts;
  opts.separator = format == TrajectoryFormat::kEuroc ? ',' : ' ';
  const std::vector<TextRow> rows = ParseTextTable(text, name, opts);
  if (rows.empty()) {
    throw Error(ErrorCode::kInput, name + ": no poses (the file is empty or only comments)");
  }
  switch (format) {
    case TrajectoryFormat::kTum:
      return ParseTum(name, rows);
    case TrajectoryFormat::kKitti:
      return ParseKitti(name, rows);
    case TrajectoryFormat::kEuroc:
      return ParseEuroc(name, rows);
    case TrajectoryFormat::kAuto:
      break;
  }
  throw Error(ErrorCode::kInternal, "ParseTrajectory: unhandled format");
}

std::vector<TimedPose> ReadTrajectory(const std::string& path, TrajectoryFormat format) {
  if (format == TrajectoryFormat::kAuto && HasCsvExtension(path)) format = TrajectoryFormat::kEuroc;
  return ParseTrajectory(ReadFileOrThrow(path), path, format);
}

std::vector<TimedPose> ReadTrajectory(const std::string& path, TrajectoryFormat format,
                                      const std::vector<int64_t>& times_ns) {
  std::vector<TimedPose> poses = ReadTrajectory(path, format);
  if (times_ns.size() != poses.size()) {
    throw Error(ErrorCode::kInput, path + ": " + std::to_string(poses.size()) + " poses but " +
                                       std::to_string(times_ns.size()) +
                                       " timestamps were given: the counts must agree");
  }
  for (size_t i = 0; i < poses.size(); ++i) {
    if (i > 0 && times_ns[i] <= times_ns[i - 1]) {
      throw Error(ErrorCode::kInput, path + ": the given timestamps must strictly increase (pose " +
                                         std::to_string(i) + ")");
    }
    poses[i].t_ns = times_ns[i];
  }
  return poses;
}

std::vector<int64_t> ReadKittiTimes(const std::string& path) {
  TextTableOptions opts;
  opts.separator = ' ';
  const std::vector<TextRow> rows = ReadTextTable(path, opts);
  std::vector<int64_t> out;
  out.reserve(rows.size());
  for (const TextRow& row : rows) {
    ExpectColumns(path, row, 1, "t_s");
    out.push_back(ParseSecondsField(path, row, 0, "t_s"));
  }
  return out;
}

std::string FormatTum(const std::vector<TimedPose>& trajectory) {
  std::string out;
  out.reserve(trajectory.size() * 120);
  for (const TimedPose& p : trajectory) {
    const Eigen::Quaterniond q(p.pose.linear());
    const Eigen::Vector3d t = p.pose.translation();
    out += FormatSeconds(p.t_ns);
    for (double v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) {
      out += ' ';
      out += FormatDouble(v);
    }
    out += '\n';
  }
  return out;
}

std::string FormatKitti(const std::vector<TimedPose>& trajectory) {
  std::string out;
  out.reserve(trajectory.size() * 200);
  for (const TimedPose& p : trajectory) {
    const Eigen::Matrix<double, 3, 4> m = p.pose.matrix().topRows<3>();
    for (int k = 0; k < 12; ++k) {
      if (k > 0) out += ' ';
      out += FormatDouble(m(k / 4, k % 4));
    }
    out += '\n';
  }
  return out;
}

std::vector<double> ReadCsvColumn(const std::string& path, const std::string& column) {
  TextTableOptions opts;
  opts.skip_comments = false;  // a header may start with '#', as EuRoC's do
  const std::vector<TextRow> rows = ReadTextTable(path, opts);
  if (rows.empty()) throw Error(ErrorCode::kInput, path + ": empty, expected a CSV header line");
  const std::vector<std::string>& header = rows.front().fields;
  size_t index = header.size();
  std::string names;
  for (size_t i = 0; i < header.size(); ++i) {
    std::string h = header[i];
    if (i == 0 && !h.empty() && h[0] == '#') h = h.substr(1);
    if (h == column) index = i;
    names += (i ? ", " : "") + h;
  }
  if (index == header.size()) {
    throw Error(ErrorCode::kInput, RowWhere(path, rows.front()) + ": no column '" + column +
                                       "' in the header; columns are: " + names);
  }
  std::vector<double> out;
  out.reserve(rows.size() - 1);
  for (size_t r = 1; r < rows.size(); ++r) {
    out.push_back(ParseDoubleField(path, rows[r], index, column.c_str()));
  }
  return out;
}

}  // namespace stereobench
