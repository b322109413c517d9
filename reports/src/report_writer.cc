#include "stereobench/host/atomic_file.h"
#include "stereobench/reports/experiment_report.h"
#include "stereobench/reports/html_page.h"
#include "stereobench/reports/webgl_viewer.h"

#include <ctime>
#include <filesystem>
#include <fstream>

namespace stereobench {
namespace {

namespace fs = std::filesystem;

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&t));
  return buf;
}

std::vector<uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

void WriteExperimentReport(const ExperimentReport& report, const std::string& out_dir,
                           const std::string& command_line) {
  EnsureWritableDir(out_dir);
  if (!report.plots.empty()) EnsureWritableDir(out_dir + "/plots");
  for (const ReportPlot& p : report.plots) {
    WriteFileAtomic(out_dir + "/" + p.file, p.bytes);
    // The same plot in another format, from an earlier compare with another --plot-format.
    const fs::path file(out_dir + "/" + p.file);
    for (const char* ext : {".png", ".svg", ".pdf"}) {
      if (file.extension() == ext) continue;
      std::error_code ec;
      fs::remove(fs::path(file).replace_extension(ext), ec);
    }
  }
  const std::string generated = "Generated " + UtcNow() + " by stereobench compare.";

  std::string md = "# " + report.title + "\n\n" + generated + "\n\n";
  if (!command_line.empty()) md += "```\n" + command_line + "\n```\n\n";
  HtmlPage html(report.title);
  html.AddRawHtml(ReportErrorHookHtml());
  html.AddParagraph(generated);
  if (!command_line.empty()) html.AddPreformatted(command_line);
  if (!report.notes.empty()) {
    md += "## Notes\n\n";
    std::string list = "<ul>";
    for (const std::string& n : report.notes) {
      md += "- " + n + "\n";
      list += "<li>" + EscapeHtml(n) + "</li>";
    }
    md += "\n";
    html.AddSection("Notes");
    html.AddRawHtml(list + "</ul>");
  }
  std::string csv, tex = "% stereobench compare tables; needs \\usepackage{booktabs}\n\n";
  for (const Table& t : report.tables) {
    // The section heading carries the title; the table's own bold title would repeat it.
    Table untitled = t;
    untitled.title.clear();
    md += "## " + t.title + "\n\n" + RenderMarkdown(untitled) + "\n";
    html.AddSection(t.title);
    html.AddTable(t);
    csv += RenderCsv(t) + "\n";
    tex += RenderLatex(t) + "\n";
  }
  if (!report.plots.empty()) {
    md += "## Plots\n\n";
    html.AddSection("Plots");
    for (size_t i = 0; i < report.plots.size(); ++i) {
      md += "![" + report.plots[i].title + "](" + report.plots[i].file + ")\n\n";
      const std::string& png = report.plots[i].png;
      html.AddPng(std::vector<uint8_t>(png.begin(), png.end()), report.plots[i].title);
    }
  }
  if (!report.point_cloud_html.empty()) {
    md += "## Maps\n\nInteractive in report.html (drag to orbit, wheel to zoom).\n\n";
    html.AddSection("Maps (interactive)");
    for (const std::string& view : report.point_cloud_html) html.AddRawHtml(view);
  }
  if (!report.renders.empty()) {
    md += "## Renders\n\n";
    html.AddSection("Renders");
    for (const auto& [caption, file] : report.renders) {
      md += "[![" + caption + "](" + file + ")](" + file + ")\n\n";
      const std::vector<uint8_t> png = ReadBytes(out_dir + "/" + file);
      if (png.empty()) {
        html.AddParagraph(caption + ": " + file + " could not be read");
      } else {
        html.AddPng(png, caption);
      }
    }
  }
  if (!report.plots.empty() && report.plots.front().file.find(".svg") == std::string::npos) {
    // The figures for a paper, beside tables.tex (pdflatex takes PDF and PNG, not SVG).
    std::string fig = "% stereobench compare figures; needs \\usepackage{graphicx}\n\n";
    for (const ReportPlot& p : report.plots) {
      fig += "\\begin{figure}[tbp]\n  \\centering\n  \\includegraphics[width=\\linewidth]{" +
             p.file + "}\n  \\caption{" + LatexText(p.title) + "}\n\\end{figure}\n\n";
    }
    WriteFileAtomic(out_dir + "/figures.tex", fig);
  }
  WriteFileAtomic(out_dir + "/tables.csv", csv);
  WriteFileAtomic(out_dir + "/results.csv", FormatResultsCsv(report.results));
  WriteFileAtomic(out_dir + "/tables.tex", tex);
  WriteFileAtomic(out_dir + "/report.md", md);
  html.AddRawHtml(ReportStatusHtml());
  html.Write(out_dir + "/report.html");
}

}  // namespace stereobench
