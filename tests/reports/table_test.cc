// One table rendered four ways: every number must read identically in each.
#include "stereobench/reports/table.h"

#include "stereobench/error.h"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <string>

namespace stereobench {
namespace {

// Occurrences of `needle` in `text` not glued to further digits, signs or points (so "669.1"
// does not count inside "1669.15").
int CountNumber(const std::string& text, const std::string& needle) {
  auto numeric = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) || c == '.'; };
  int n = 0;
  for (size_t pos = text.find(needle); pos != std::string::npos; pos = text.find(needle, pos + 1)) {
    const bool left_ok = pos == 0 || (!numeric(text[pos - 1]) && text[pos - 1] != '-');
    const size_t end = pos + needle.size();
    const bool right_ok = end >= text.size() || !numeric(text[end]);
    n += left_ok && right_ok;
  }
  return n;
}

// The paper's Table 1 shape, two experiments, with distinct values.
Table PaperTable() {
  Table t;
  t.title = "Per-axis localization error";
  t.units = "mm";
  t.alignment = "none beyond the common start";
  t.averaging = "over the frames of each run, then over runs";
  t.run_count = 3;
  t.AddColumn("Error", ColumnAlign::kLeft);
  t.AddColumnGroup("Encoder", {"x", "y"});
  t.AddColumnGroup("Proposed", {"x", "y"});
  t.AddRowGroup("Experiment 1");
  t.AddRow({Cell::Text("Average"), Cell::Number(669.125, 1), Cell::Number(-3.25, 2),
            Cell::Number(205.4, 1), Cell::Number(-1.0049, 3)});
  t.AddRow({Cell::Text("Max"), Cell::Number(903.0, 0), Cell::Integer(17), Cell::Number(447.0, 0),
            Cell::Number(0.5, 1)});
  t.AddRowGroup("Experiment 2");
  t.AddRow({Cell::Text("RMSE"), Cell::Number(321.98766, 4), Cell::Number(NAN, 2),
            Cell::Number(-0.0004, 3), Cell::Empty()});
  return t;
}

TEST(Cell, FormatsOnce) {
  EXPECT_EQ(Cell::Number(669.125, 1).text(), "669.1");
  EXPECT_EQ(Cell::Number(2.5, 0).text(), "2");          // round-half-even of printf
  EXPECT_EQ(Cell::Number(-0.0004, 3).text(), "0.000");  // no "-0.000"
  EXPECT_EQ(Cell::Number(NAN, 2).text(), "n/a");
  EXPECT_EQ(Cell::Number(-INFINITY, 2).text(), "-inf");
  EXPECT_EQ(Cell::Integer(-42).text(), "-42");
  EXPECT_DOUBLE_EQ(Cell::Number(1.23456, 2).value(), 1.23456);
  EXPECT_EQ(Cell::Text("x").kind(), Cell::Kind::kText);
  EXPECT_EQ(Cell::Empty().text(), "");
}

TEST(Table, SameNumbersInEveryFormat) {
  const Table t = PaperTable();
  const std::string renders[] = {RenderMarkdown(t), RenderCsv(t), RenderLatex(t), RenderHtml(t)};
  const char* names[] = {"markdown", "csv", "latex", "html"};
  for (int r = 0; r < 4; ++r) {
    for (const char* number :
         {"669.1", "-3.25", "205.4", "-1.005", "903", "17", "447", "0.5", "321.9877", "0.000"}) {
      EXPECT_EQ(CountNumber(renders[r], number), 1) << names[r] << " lacks " << number << ":\n"
                                                    << renders[r];
    }
    EXPECT_NE(renders[r].find("n/a"), std::string::npos) << names[r];
    // The caption states units, alignment, averaging and runs.
    for (const char* part : {"Units: mm.", "Alignment: none beyond the common start.",
                             "Averaging: over the frames", "Runs: 3."}) {
      EXPECT_NE(renders[r].find(part), std::string::npos) << names[r] << " lacks " << part;
    }
    EXPECT_NE(renders[r].find("Experiment 2"), std::string::npos) << names[r];
  }
}

TEST(Table, StructurePerFormat) {
  const Table t = PaperTable();
  const std::string md = RenderMarkdown(t);
  EXPECT_NE(md.find("| Error | Encoder: x | Encoder: y | Proposed: x | Proposed: y |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| :--- | ---: |"), std::string::npos) << md;
  EXPECT_NE(md.find("| **Experiment 1** |"), std::string::npos) << md;

  const std::string csv = RenderCsv(t);
  EXPECT_NE(csv.find("\ngroup,Error,Encoder: x,Encoder: y,Proposed: x,Proposed: y\n"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find("\nExperiment 2,RMSE,321.9877,n/a,0.000,\n"), std::string::npos) << csv;

  const std::string tex = RenderLatex(t);
  EXPECT_NE(tex.find("\\toprule"), std::string::npos);
  EXPECT_NE(tex.find(" & \\multicolumn{2}{c}{Encoder} & \\multicolumn{2}{c}{Proposed} \\\\"),
            std::string::npos)
      << tex;
  EXPECT_NE(tex.find("\\cmidrule(lr){2-3}\\cmidrule(lr){4-5}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\multicolumn{5}{l}{\\textit{Experiment 1}}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\begin{tabular}{lrrrr}"), std::string::npos) << tex;

  const std::string html = RenderHtml(t);
  EXPECT_NE(html.find("<th colspan=\"2\" style=\"text-align:center\">Encoder</th>"),
            std::string::npos)
      << html;
  EXPECT_NE(html.find("<th colspan=\"5\" style=\"text-align:left\">Experiment 2</th>"),
            std::string::npos)
      << html;
}

TEST(Table, EscapesPerFormat) {
  Table t;
  t.title = "a_b & c";
  t.AddColumn("name", ColumnAlign::kLeft);
  t.AddColumn("v");
  t.AddRow({Cell::Text("x|y, \"q\" <b> 50%"), Cell::Number(1.5, 1)});
  EXPECT_NE(RenderMarkdown(t).find("x\\|y"), std::string::npos);
  EXPECT_NE(RenderCsv(t).find("\"x|y, \"\"q\"\" <b> 50%\",1.5"), std::string::npos) << RenderCsv(t);
  EXPECT_NE(RenderLatex(t).find("a\\_b \\& c"), std::string::npos);
  EXPECT_NE(RenderLatex(t).find("50\\%"), std::string::npos);
  EXPECT_NE(RenderHtml(t).find("&lt;b&gt;"), std::string::npos);
  // No row groups: no group column in CSV.
  EXPECT_NE(RenderCsv(t).find("\nname,v\n"), std::string::npos) << RenderCsv(t);
}

TEST(Table, RowWithWrongCellCountThrows) {
  Table t;
  t.AddColumn("a");
  t.AddColumn("b");
  EXPECT_THROW(t.AddRow({Cell::Number(1, 0)}), Error);
  t.AddRow({Cell::Number(1, 0), Cell::Number(2, 0)});
  EXPECT_EQ(t.RowCount(), 1u);
  EXPECT_FALSE(t.HasRowGroupTitles());
  EXPECT_FALSE(t.HasColumnGroups());
}

}  // namespace
}  // namespace stereobench
