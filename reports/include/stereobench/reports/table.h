// One table model rendered as Markdown, CSV, LaTeX (booktabs) and HTML.
//
// Numbers are formatted once, when a Cell is made, and every renderer prints that same text, so a
// value reads identically in report.md, tables.csv, tables.tex and report.html. Every table
// states its units, alignment, averaging and run count in its caption.
//
// Example, the feature-map paper's Table 1 shape:
//   Table t;
//   t.title = "Per-axis localization error";
//   t.units = "mm"; t.alignment = "none beyond the common start";
//   t.averaging = "over all frames of one run"; t.run_count = 1;
//   t.AddColumn("Error", ColumnAlign::kLeft);
//   t.AddColumnGroup("Encoder", {"x", "y"});
//   t.AddColumnGroup("Proposed", {"x", "y"});
//   t.AddRowGroup("Experiment 1");
//   t.AddRow({Cell::Text("Average"), Cell::Number(669, 0), ...});
#ifndef STEREOBENCH_REPORTS_TABLE_H_
#define STEREOBENCH_REPORTS_TABLE_H_

#include <cstdint>
#include <string>
#include <vector>

namespace stereobench {

enum class ColumnAlign { kLeft, kCenter, kRight };

// One table cell: empty, text, or a number already formatted.
class Cell {
 public:
  enum class Kind { kEmpty, kText, kNumber };

  Cell() = default;  // empty
  // Fixed-point with `precision` digits after the point (0..12; outside is clamped); a value that
  // rounds to zero prints without a minus sign; NaN prints "n/a", infinities "inf" / "-inf".
  static Cell Number(double value, int precision);
  static Cell Integer(int64_t value);
  static Cell Text(std::string text);
  static Cell Empty() { return Cell(); }

  Kind kind() const { return kind_; }
  // The value as given (NaN for text and empty cells).
  double value() const { return value_; }
  // The formatted text every renderer prints ("" when empty).
  const std::string& text() const { return text_; }

 private:
  Kind kind_ = Kind::kEmpty;
  double value_ = 0.0;
  std::string text_;
};

struct Column {
  std::string header;
  ColumnAlign align = ColumnAlign::kRight;
  std::string group;  // the column group's title, "" when ungrouped
};

// Consecutive rows under a heading (e.g. "Experiment 1"); the title is "" for plain rows.
struct RowGroup {
  std::string title;
  std::vector<std::vector<Cell>> rows;
};

struct Table {
  std::string title;      // one line, no trailing period
  std::string units;      // e.g. "mm", "m and deg", "features per frame"
  std::string alignment;  // e.g. "SE(3) Umeyama", "none beyond the common start"
  std::string averaging;  // e.g. "mean over frames, then over runs"
  int run_count = 0;      // runs behind each number; 0 leaves it out of the caption
  std::string note;       // further caption text, optional
  std::vector<Column> columns;
  std::vector<RowGroup> row_groups;

  // Appends an ungrouped column.
  void AddColumn(const std::string& header, ColumnAlign align = ColumnAlign::kRight);
  // Appends consecutive columns under one group title ("Encoder" over "x", "y").
  void AddColumnGroup(const std::string& group, const std::vector<std::string>& headers,
                      ColumnAlign align = ColumnAlign::kRight);
  // Starts a row group; rows added afterwards belong to it.
  void AddRowGroup(const std::string& title);
  // Appends a row to the last row group (an untitled one is created if none exists). Throws
  // Error(kInternal) when the row does not have one cell per column.
  void AddRow(std::vector<Cell> cells);

  // "Units: mm. Alignment: ... . Averaging: ... . Runs: 3." plus the note; parts left empty are
  // omitted.
  std::string Caption() const;
  bool HasColumnGroups() const;
  bool HasRowGroupTitles() const;
  size_t RowCount() const;
};

// GitHub-flavoured Markdown: "**title**", a header row (grouped columns read "Group: header"),
// an alignment row, row-group headings as a bold row, and the caption in italics below.
std::string RenderMarkdown(const Table& table);
// RFC 4180 CSV. The first line is "# title", the second "# caption"; then one header row
// (grouped columns as "Group: header"), then the rows. With titled row groups a leading "group"
// column names each row's group.
std::string RenderCsv(const Table& table);
// A LaTeX table environment with booktabs rules: \multicolumn + \cmidrule for column groups,
// an italic full-width row per row group, \caption with the title and caption. Needs
// \usepackage{booktabs}.
std::string RenderLatex(const Table& table);
// An HTML <table> with <caption>, a two-row <thead> when columns are grouped (colspan), and a
// full-width row per row group. Text is escaped.
std::string RenderHtml(const Table& table);
// Text with LaTeX's special characters escaped, as RenderLatex writes cells and captions.
std::string LatexText(const std::string& text);

}  // namespace stereobench

#endif  // STEREOBENCH_REPORTS_TABLE_H_
