// Line-oriented reading of the text formats stereobench consumes (CSV, whitespace-separated
// numbers: KITTI, TUM, EuRoC), with every error naming file:line and what was expected.
#ifndef STEREOBENCH_TEXT_TABLE_H_
#define STEREOBENCH_TEXT_TABLE_H_

#include <cstdint>
#include <string>
#include <vector>

namespace stereobench {

struct TextRow {
  int line = 0;  // 1-based line number in the file
  std::vector<std::string> fields;
};

struct TextTableOptions {
  // ',' for CSV; ' ' splits at any run of spaces and tabs.
  char separator = ',';
  // Lines whose first non-blank character is '#' are skipped (EuRoC and TUM headers).
  bool skip_comments = true;
  // Skip the first non-comment line (a CSV header without '#').
  bool has_header = false;
};

// Reads `path` into rows, skipping blank lines (and comments). Fields are trimmed. Throws
// Error(kInput) "path: cannot open: reason" when the file cannot be read.
std::vector<TextRow> ReadTextTable(const std::string& path, const TextTableOptions& options = {});
// The same on text already in memory; `name` is used in messages.
std::vector<TextRow> ParseTextTable(const std::string& text, const std::string& name,
                                    const TextTableOptions& options = {});

// Field parsers: throw Error(kInput) "file:line: column N (what): expected a number, got 'x'".
double ParseDoubleField(const std::string& file, const TextRow& row, size_t column,
                        const char* what);
int64_t ParseIntField(const std::string& file, const TextRow& row, size_t column, const char* what);
// Throws Error(kInput) "file:line: expected N columns (names), got M" unless the row has exactly
// `count` fields (or at least `count` when `at_least`).
void ExpectColumns(const std::string& file, const TextRow& row, size_t count, const char* names,
                   bool at_least = false);

}  // namespace stereobench

#endif  // STEREOBENCH_TEXT_TABLE_H_
