#include "stereobench/reports/table.h"

#include "stereobench/error.h"
#include "stereobench/reports/html_page.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace stereobench {
namespace {

// A column's header as a single line: "Group: header" for grouped columns.
std::string FlatHeader(const Column& c) {
  return c.group.empty() ? c.header : c.group + ": " + c.header;
}

// Runs of consecutive columns sharing a group title.
struct Span {
  std::string title;
  size_t first = 0;
  size_t count = 0;
};

std::vector<Span> GroupSpans(const std::vector<Column>& columns) {
  std::vector<Span> spans;
  for (size_t i = 0; i < columns.size(); ++i) {
    if (!spans.empty() && spans.back().title == columns[i].group && !columns[i].group.empty()) {
      ++spans.back().count;
    } else {
      spans.push_back(Span{columns[i].group, i, 1});
    }
  }
  return spans;
}

std::string EscapeMarkdown(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|' || c == '*' || c == '_' || c == '\\') out += '\\';
    out += c == '\n' ? ' ' : c;
  }
  return out;
}

std::string EscapeCsv(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string EscapeLatex(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        out += '\\';
        out += c;
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '\\':
        out += "\\textbackslash{}";
        break;
      case '\n':
        out += ' ';
        break;
      default:
        out += c;
    }
  }
  return out;
}

const char* AlignName(ColumnAlign a) {
  return a == ColumnAlign::kLeft ? "left" : a == ColumnAlign::kCenter ? "center" : "right";
}

}  // namespace

Cell Cell::Number(double value, int precision) {
  Cell c;
  c.kind_ = Kind::kNumber;
  c.value_ = value;
  precision = std::clamp(precision, 0, 12);
  if (std::isnan(value)) {
    c.text_ = "n/a";
  } else if (std::isinf(value)) {
    c.text_ = value > 0 ? "inf" : "-inf";
  } else {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.*f", precision, value);
    c.text_ = buf;
    // "-0.00" reads as a signed result where there is none.
    if (c.text_[0] == '-' && c.text_.find_first_not_of("-0.") == std::string::npos) {
      c.text_.erase(0, 1);
    }
  }
  return c;
}

Cell Cell::Integer(int64_t value) {
  Cell c;
  c.kind_ = Kind::kNumber;
  c.value_ = static_cast<double>(value);
  c.text_ = std::to_string(value);
  return c;
}

Cell Cell::Text(std::string text) {
  Cell c;
  c.kind_ = Kind::kText;
  c.value_ = std::numeric_limits<double>::quiet_NaN();
  c.text_ = std::move(text);
  return c;
}

void Table::AddColumn(const std::string& header, ColumnAlign align) {
  columns.push_back(Column{header, align, ""});
}

void Table::AddColumnGroup(const std::string& group, const std::vector<std::string>& headers,
                           ColumnAlign align) {
  for (const std::string& h : headers) columns.push_back(Column{h, align, group});
}

void Table::AddRowGroup(const std::string& title) { row_groups.push_back(RowGroup{title, {}}); }

void Table::AddRow(std::vector<Cell> cells) {
  if (cells.size() != columns.size()) {
    throw Error(ErrorCode::kInternal, "table '" + title + "': a row has " +
                                          std::to_string(cells.size()) + " cells, the table has " +
                                          std::to_string(columns.size()) + " columns");
  }
  if (row_groups.empty()) row_groups.push_back(RowGroup{});
  row_groups.back().rows.push_back(std::move(cells));
}

std::string Table::Caption() const {
  std::string out;
  auto add = [&out](const std::string& label, const std::string& value) {
    if (value.empty()) return;
    if (!out.empty()) out += ' ';
    out += label + value;
    if (out.back() != '.') out += '.';
  };
  add("Units: ", units);
  add("Alignment: ", alignment);
  add("Averaging: ", averaging);
  if (run_count > 0) add("Runs: ", std::to_string(run_count));
  add("", note);
  return out;
}

bool Table::HasColumnGroups() const {
  return std::any_of(columns.begin(), columns.end(),
                     [](const Column& c) { return !c.group.empty(); });
}

bool Table::HasRowGroupTitles() const {
  return std::any_of(row_groups.begin(), row_groups.end(),
                     [](const RowGroup& g) { return !g.title.empty(); });
}

size_t Table::RowCount() const {
  size_t n = 0;
  for (const RowGroup& g : row_groups) n += g.rows.size();
  return n;
}

std::string RenderMarkdown(const Table& t) {
  std::string out;
  if (!t.title.empty()) out += "**" + EscapeMarkdown(t.title) + "**\n\n";
  out += "|";
  for (const Column& c : t.columns) out += " " + EscapeMarkdown(FlatHeader(c)) + " |";
  out += "\n|";
  for (const Column& c : t.columns) {
    out += c.align == ColumnAlign::kLeft     ? " :--- |"
           : c.align == ColumnAlign::kCenter ? " :---: |"
                                             : " ---: |";
  }
  out += "\n";
  for (const RowGroup& g : t.row_groups) {
    if (!g.title.empty()) {
      out += "| **" + EscapeMarkdown(g.title) + "** |";
      for (size_t i = 1; i < t.columns.size(); ++i) out += " |";
      out += "\n";
    }
    for (const auto& row : g.rows) {
      out += "|";
      for (const Cell& c : row) out += " " + EscapeMarkdown(c.text()) + " |";
      out += "\n";
    }
  }
  const std::string caption = t.Caption();
  if (!caption.empty()) out += "\n*" + EscapeMarkdown(caption) + "*\n";
  return out;
}

std::string RenderCsv(const Table& t) {
  std::string out;
  out += "# " + t.title + "\n";
  out += "# " + t.Caption() + "\n";
  const bool group_column = t.HasRowGroupTitles();
  auto join = [&out](const std::vector<std::string>& fields) {
    for (size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + EscapeCsv(fields[i]);
    out += '\n';
  };
  std::vector<std::string> fields;
  if (group_column) fields.push_back("group");
  for (const Column& c : t.columns) fields.push_back(FlatHeader(c));
  join(fields);
  for (const RowGroup& g : t.row_groups) {
    for (const auto& row : g.rows) {
      fields.clear();
      if (group_column) fields.push_back(g.title);
      for (const Cell& c : row) fields.push_back(c.text());
      join(fields);
    }
  }
  return out;
}

std::string RenderLatex(const Table& t) {
  const size_t n = t.columns.size();
  std::string spec;
  for (const Column& c : t.columns) {
    spec += c.align == ColumnAlign::kLeft ? 'l' : c.align == ColumnAlign::kCenter ? 'c' : 'r';
  }
  std::string out = "\\begin{table}[htbp]\n\\centering\n";
  std::string caption = EscapeLatex(t.title);
  const std::string rest = t.Caption();
  if (!rest.empty()) caption += (caption.empty() ? "" : ". ") + EscapeLatex(rest);
  out += "\\caption{" + caption + "}\n";
  out += "\\begin{tabular}{" + spec + "}\n\\toprule\n";
  if (t.HasColumnGroups()) {
    const std::vector<Span> spans = GroupSpans(t.columns);
    std::string rules;
    for (size_t s = 0; s < spans.size(); ++s) {
      if (s > 0) out += " & ";
      if (spans[s].title.empty()) {
        for (size_t k = 1; k < spans[s].count; ++k) out += " & ";
        continue;
      }
      out += "\\multicolumn{" + std::to_string(spans[s].count) + "}{c}{" +
             EscapeLatex(spans[s].title) + "}";
      rules += "\\cmidrule(lr){" + std::to_string(spans[s].first + 1) + "-" +
               std::to_string(spans[s].first + spans[s].count) + "}";
    }
    out += " \\\\\n" + rules + "\n";
  }
  for (size_t i = 0; i < n; ++i) out += (i ? " & " : "") + EscapeLatex(t.columns[i].header);
  out += " \\\\\n\\midrule\n";
  bool first_group = true;
  for (const RowGroup& g : t.row_groups) {
    if (!g.title.empty()) {
      if (!first_group) out += "\\addlinespace\n";
      out += "\\multicolumn{" + std::to_string(n) + "}{l}{\\textit{" + EscapeLatex(g.title) +
             "}} \\\\\n";
    }
    first_group = false;
    for (const auto& row : g.rows) {
      for (size_t i = 0; i < row.size(); ++i) out += (i ? " & " : "") + EscapeLatex(row[i].text());
      out += " \\\\\n";
    }
  }
  out += "\\bottomrule\n\\end{tabular}\n\\end{table}\n";
  return out;
}

std::string RenderHtml(const Table& t) {
  const size_t n = t.columns.size();
  std::string out = "<table class=\"sb-table\">\n<caption>";
  if (!t.title.empty()) out += "<strong>" + EscapeHtml(t.title) + "</strong> ";
  out += EscapeHtml(t.Caption()) + "</caption>\n<thead>\n";
  if (t.HasColumnGroups()) {
    out += "<tr>";
    for (const Span& s : GroupSpans(t.columns)) {
      out += "<th colspan=\"" + std::to_string(s.count) + "\" style=\"text-align:center\">" +
             EscapeHtml(s.title) + "</th>";
    }
    out += "</tr>\n";
  }
  out += "<tr>";
  for (const Column& c : t.columns) {
    out += "<th style=\"text-align:" + std::string(AlignName(c.align)) + "\">" +
           EscapeHtml(c.header) + "</th>";
  }
  out += "</tr>\n</thead>\n<tbody>\n";
  for (const RowGroup& g : t.row_groups) {
    if (!g.title.empty()) {
      out += "<tr class=\"sb-group\"><th colspan=\"" + std::to_string(n) +
             "\" style=\"text-align:left\">" + EscapeHtml(g.title) + "</th></tr>\n";
    }
    for (const auto& row : g.rows) {
      out += "<tr>";
      for (size_t i = 0; i < row.size(); ++i) {
        out += "<td style=\"text-align:" + std::string(AlignName(t.columns[i].align)) + "\">" +
               EscapeHtml(row[i].text()) + "</td>";
      }
      out += "</tr>\n";
    }
  }
  out += "</tbody>\n</table>\n";
  return out;
}

std::string LatexText(const std::string& text) { return EscapeLatex(text); }

}  // namespace stereobench
