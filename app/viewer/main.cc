// The `stereobench-viewer` program: off-screen renders, PLY/PCD export and an interactive view
// of a run directory written by `stereobench run`. A program of its own so that `stereobench`
// never links VTK or PCL, and a crash in them ends this process only.
#include "cli.h"
#include "stereobench/error.h"
#include "stereobench/viewer/export.h"
#include "stereobench/viewer/render.h"
#include "stereobench/viewer/run_data.h"
#include "viewer_usage.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <optional>
#include <string>
#include <vector>

namespace {

using stereobench::Error;
using stereobench::ErrorCode;
namespace viewer = stereobench::viewer;

void PrintUsage(FILE* out) {
  std::fprintf(out, "usage: stereobench-viewer render|export|view RUN_DIR [OPTIONS]\n\n%s%s%s\n%s",
               stereobench::kRenderUsage, stereobench::kExportUsage, stereobench::kViewUsage,
               stereobench::kRunDirNote);
}

// A number option's value: "NAME: expected a number, got 'TEXT'" otherwise.
double Number(const char* name, const std::optional<std::string>& text, double fallback) {
  if (!text) return fallback;
  char* end = nullptr;
  const double number = std::strtod(text->c_str(), &end);
  if (text->empty() || *end != '\0') {
    throw Error(ErrorCode::kConfig, std::string(name) + ": expected a number, got '" + *text + "'");
  }
  return number;
}

int Integer(const char* name, const std::optional<std::string>& text, int fallback) {
  const double number = Number(name, text, fallback);
  if (number != static_cast<int>(number)) {
    throw Error(ErrorCode::kConfig,
                std::string(name) + ": expected an integer, got '" + *text + "'");
  }
  return static_cast<int>(number);
}

// The options of render, export and view (each command declares the ones it takes).
struct Words {
  std::string run_dir;
  std::optional<std::string> out, view, width, height, point_size, line_width, color_by, out_dir,
      close_after;
  bool no_legend = false, no_grid = false;
};

int CmdRender(const Words& w) {
  if (!w.out) throw Error(ErrorCode::kConfig, "render: --out FILE.png is required");
  viewer::RenderOptions render;
  if (w.view) render.layout = viewer::ParseViewLayout(*w.view);
  render.width_px = Integer("--width", w.width, render.width_px);
  render.height_px = Integer("--height", w.height, render.height_px);
  render.point_size_px = Number("--point-size", w.point_size, render.point_size_px);
  render.line_width_px = Number("--line-width", w.line_width, render.line_width_px);
  render.legend = !w.no_legend;
  render.grid = !w.no_grid;
  if (w.color_by) render.coloring = viewer::ParsePointColoring(*w.color_by);
  viewer::ValidateRenderOptions(render);
  const viewer::RunData run = viewer::LoadRunData(w.run_dir);
  const viewer::RenderResult result = viewer::RenderRunToPng(run, render, *w.out);
  if (result.xvfb_pid != 0) {
    std::fprintf(stderr,
                 "stereobench-viewer: no usable DISPLAY; used a private Xvfb on %s (pid %d, "
                 "started in %.0f ms, now stopped)\n",
                 result.display_name.c_str(), result.xvfb_pid, result.display_ms);
  }
  std::printf("wrote %s (%dx%d) in %.0f ms\n", w.out->c_str(), result.image_width_px,
              result.image_height_px, result.render_ms);
  return 0;
}

int CmdExport(const Words& w) {
  const viewer::RunData run = viewer::LoadRunData(w.run_dir);
  const viewer::ExportResult result =
      viewer::ExportMapCloud(run, w.out_dir ? *w.out_dir : w.run_dir);
  std::printf("wrote %s and %s (%zu points)\n", result.ply_path.c_str(), result.pcd_path.c_str(),
              result.num_points);
  return 0;
}

int CmdView(const Words& w) {
  viewer::ViewOptions view;
  view.width_px = Integer("--width", w.width, view.width_px);
  view.height_px = Integer("--height", w.height, view.height_px);
  view.point_size_px = Number("--point-size", w.point_size, view.point_size_px);
  view.line_width_px = Number("--line-width", w.line_width, view.line_width_px);
  view.close_after_s = Number("--close-after", w.close_after, view.close_after_s);
  const viewer::RunData run = viewer::LoadRunData(w.run_dir);
  viewer::ViewRunInteractive(run, view);
  return 0;
}

// Parses the words after the command's name and runs it.
int RunCommand(const std::string& command, const std::vector<std::string>& args) {
  Words w;
  stereobench::CommandLine cli(
      "stereobench-viewer " + command,
      std::string(stereobench::ViewerCommandUsage(command)) + stereobench::kRunDirNote);
  cli.Positional("RUN_DIR", &w.run_dir);
  if (command == "render") {
    cli.Value("--out", &w.out);
    cli.Value("--view", &w.view);
    cli.Value("--color-by", &w.color_by);
    cli.Flag("--no-legend", &w.no_legend);
    cli.Flag("--no-grid", &w.no_grid);
  }
  if (command == "export") cli.Value("--out-dir", &w.out_dir);
  if (command == "render" || command == "view") {
    cli.Value("--width", &w.width);
    cli.Value("--height", &w.height);
    cli.Value("--point-size", &w.point_size);
    cli.Value("--line-width", &w.line_width);
  }
  if (command == "view") cli.Value("--close-after", &w.close_after);
  if (const int rc = cli.Parse(args); rc >= 0) return rc;
  if (w.run_dir.empty()) {
    throw Error(ErrorCode::kConfig, "expected RUN_DIR (a directory written by `stereobench run`)");
  }
  if (command == "render") return CmdRender(w);
  if (command == "export") return CmdExport(w);
  return CmdView(w);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    PrintUsage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  try {
    if (command != "render" && command != "export" && command != "view") {
      std::fprintf(stderr, "stereobench-viewer: unknown command '%s'\n\n", command.c_str());
      PrintUsage(stderr);
      return 2;
    }
    return RunCommand(command, std::vector<std::string>(argv + 2, argv + argc));
  } catch (const Error& e) {
    std::fprintf(stderr, "stereobench-viewer %s: %s\n", command.c_str(), e.what());
    return e.exit_code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stereobench-viewer %s: internal error: %s\n", command.c_str(), e.what());
    return 1;
  }
}
