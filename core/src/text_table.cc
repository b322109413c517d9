#include "stereobench/text_table.h"

#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"
#include "strings.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace stereobench {
namespace {

using internal::Trim;

std::vector<std::string> SplitRow(const std::string& line, char separator) {
  std::vector<std::string> out;
  if (separator == ' ') {
    std::string cur;
    for (char c : line) {
      if (c == ' ' || c == '\t' || c == '\r') {
        if (!cur.empty()) out.push_back(cur);
        cur.clear();
      } else {
        cur += c;
      }
    }
    if (!cur.empty()) out.push_back(cur);
    return out;
  }
  std::string cur;
  for (char c : line) {
    if (c == separator) {
      out.push_back(Trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(Trim(cur));
  return out;
}

std::string Where(const std::string& file, const TextRow& row) {
  return file + ":" + std::to_string(row.line);
}

}  // namespace

std::vector<TextRow> ParseTextTable(const std::string& text, const std::string& name,
                                    const TextTableOptions& options) {
  (void)name;
  std::vector<TextRow> rows;
  bool header_pending = options.has_header;
  int line_no = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = Trim(text.substr(pos, end - pos));
    ++line_no;
    pos = end + 1;
    if (line.empty()) {
      if (end == text.size()) break;
      continue;
    }
    if (options.skip_comments && line[0] == '#') continue;
    if (header_pending) {
      header_pending = false;
      continue;
    }
    rows.push_back(TextRow{line_no, SplitRow(line, options.separator)});
    if (end == text.size()) break;
  }
  return rows;
}

std::vector<TextRow> ReadTextTable(const std::string& path, const TextTableOptions& options) {
  return ParseTextTable(ReadFileOrThrow(path), path, options);
}

double ParseDoubleField(const std::string& file, const TextRow& row, size_t column,
                        const char* what) {
  if (column >= row.fields.size()) {
    throw Error(ErrorCode::kInput, Where(file, row) + ": column " + std::to_string(column + 1) +
                                       " (" + what + ") is missing");
  }
  const std::string& s = row.fields[column];
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || errno != 0 || *end != '\0' || !std::isfinite(v)) {
    throw Error(ErrorCode::kInput, Where(file, row) + ": column " + std::to_string(column + 1) +
                                       " (" + what + "): expected a number, got '" + s + "'");
  }
  return v;
}

int64_t ParseIntField(const std::string& file, const TextRow& row, size_t column,
                      const char* what) {
  if (column >= row.fields.size()) {
    throw Error(ErrorCode::kInput, Where(file, row) + ": column " + std::to_string(column + 1) +
                                       " (" + what + ") is missing");
  }
  const std::string& s = row.fields[column];
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || errno != 0 || *end != '\0') {
    throw Error(ErrorCode::kInput, Where(file, row) + ": column " + std::to_string(column + 1) +
                                       " (" + what + "): expected an integer, got '" + s + "'");
  }
  return static_cast<int64_t>(v);
}

void ExpectColumns(const std::string& file, const TextRow& row, size_t count, const char* names,
                   bool at_least) {
  const bool ok = at_least ? row.fields.size() >= count : row.fields.size() == count;
  if (!ok) {
    throw Error(ErrorCode::kInput, Where(file, row) + ": expected " +
                                       (at_least ? "at least " : "") + std::to_string(count) +
                                       " columns (" + names + "), got " +
                                       std::to_string(row.fields.size()));
  }
}

}  // namespace stereobench
