// The `stereobench-viewer` command: off-screen renders, PLY/PCD export and an interactive view
// of a run directory written by `stereobench run`.
#include "stereobench/error.h"
#include "stereobench/viewer/export.h"
#include "stereobench/viewer/render.h"
#include "stereobench/viewer/run_data.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

namespace {

using stereobench::Error;
using stereobench::ErrorCode;
namespace viewer = stereobench::viewer;

void PrintUsage(FILE* out) {
  std::fprintf(
      out,
      "usage: stereobench-viewer COMMAND RUN_DIR [OPTIONS]\n"
      "\n"
      "commands:\n"
      "  render RUN_DIR --out FILE.png [--view oblique|top|both] [--width W] [--height H]\n"
      "                 [--point-size N] [--line-width N] [--no-legend] [--no-grid]\n"
      "                 [--color-by source|height]\n"
      "      off-screen render of the map (coloured by source, or by height) and the\n"
      "      trajectories over a ground grid (its cell size in the panel label) into one\n"
      "      PNG; --width/--height are per view (default 960x720); `both` (the default) puts\n"
      "      the oblique view left and the top view right in one (2W)xH image. Starts a\n"
      "      private Xvfb when DISPLAY is unset or cannot be opened.\n"
      "  export RUN_DIR [--out-dir DIR]\n"
      "      writes map.ply and map.pcd (PCL, XYZRGB coloured by origin) into DIR (default\n"
      "      RUN_DIR)\n"
      "  view RUN_DIR [--width W] [--height H] [--point-size N] [--close-after S]\n"
      "      interactive window (needs DISPLAY); keys 1: oblique, 2: top, q: quit\n"
      "\n"
      "RUN_DIR holds trajectory.tum, optionally groundtruth.tum and map_points.csv.\n");
}

// Minimal "--name value" parsing with errors naming the option.
class Options {
 public:
  Options(const std::vector<std::string>& args, size_t first) {
    for (size_t i = first; i < args.size(); ++i) {
      const std::string& arg = args[i];
      if (arg.rfind("--", 0) != 0) {
        throw Error(ErrorCode::kConfig, "unexpected argument '" + arg + "'");
      }
      if (arg == "--no-legend" || arg == "--no-grid") {
        flags_.push_back(arg);
        continue;
      }
      if (i + 1 >= args.size()) throw Error(ErrorCode::kConfig, arg + ": expected a value");
      values_.emplace_back(arg, args[++i]);
    }
  }
  // Every option given must be among `known`.
  void Expect(const std::vector<std::string>& known) const {
    const auto check = [&](const std::string& name) {
      for (const std::string& k : known) {
        if (k == name) return;
      }
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw Error(ErrorCode::kConfig, "unknown option " + name + " (expected: " + list + ")");
    };
    for (const auto& [name, value] : values_) check(name);
    for (const std::string& flag : flags_) check(flag);
  }
  const std::string* Find(const std::string& name) const {
    for (const auto& [n, value] : values_) {
      if (n == name) return &value;
    }
    return nullptr;
  }
  bool Flag(const std::string& name) const {
    for (const std::string& flag : flags_) {
      if (flag == name) return true;
    }
    return false;
  }
  double Number(const std::string& name, double fallback) const {
    const std::string* value = Find(name);
    if (value == nullptr) return fallback;
    char* end = nullptr;
    const double number = std::strtod(value->c_str(), &end);
    if (value->empty() || *end != '\0') {
      throw Error(ErrorCode::kConfig, name + ": expected a number, got '" + *value + "'");
    }
    return number;
  }
  int Integer(const std::string& name, int fallback) const {
    const double number = Number(name, fallback);
    if (number != static_cast<int>(number)) {
      throw Error(ErrorCode::kConfig, name + ": expected an integer, got '" + *Find(name) + "'");
    }
    return static_cast<int>(number);
  }

 private:
  std::vector<std::pair<std::string, std::string>> values_;
  std::vector<std::string> flags_;
};

int CmdRender(const std::string& run_dir, const Options& options) {
  options.Expect({"--out", "--view", "--width", "--height", "--point-size", "--line-width",
                  "--no-legend", "--no-grid", "--color-by"});
  const std::string* out = options.Find("--out");
  if (out == nullptr) throw Error(ErrorCode::kConfig, "render: --out FILE.png is required");
  viewer::RenderOptions render;
  if (const std::string* view = options.Find("--view")) {
    render.layout = viewer::ParseViewLayout(*view);
  }
  render.width_px = options.Integer("--width", render.width_px);
  render.height_px = options.Integer("--height", render.height_px);
  render.point_size_px = options.Number("--point-size", render.point_size_px);
  render.line_width_px = options.Number("--line-width", render.line_width_px);
  render.legend = !options.Flag("--no-legend");
  render.grid = !options.Flag("--no-grid");
  if (const std::string* by = options.Find("--color-by")) {
    render.coloring = viewer::ParsePointColoring(*by);
  }
  viewer::ValidateRenderOptions(render);
  const viewer::RunData run = viewer::LoadRunData(run_dir);
  const viewer::RenderResult result = viewer::RenderRunToPng(run, render, *out);
  if (result.xvfb_pid != 0) {
    std::fprintf(stderr,
                 "stereobench-viewer: no usable DISPLAY; used a private Xvfb on %s (pid %d, "
                 "started in %.0f ms, now stopped)\n",
                 result.display_name.c_str(), result.xvfb_pid, result.display_ms);
  }
  std::printf("wrote %s (%dx%d) in %.0f ms\n", out->c_str(), result.image_width_px,
              result.image_height_px, result.render_ms);
  return 0;
}

int CmdExport(const std::string& run_dir, const Options& options) {
  options.Expect({"--out-dir"});
  const std::string* out_dir = options.Find("--out-dir");
  const viewer::RunData run = viewer::LoadRunData(run_dir);
  const viewer::ExportResult result = viewer::ExportMapCloud(run, out_dir ? *out_dir : run_dir);
  std::printf("wrote %s and %s (%zu points)\n", result.ply_path.c_str(), result.pcd_path.c_str(),
              result.num_points);
  return 0;
}

int CmdView(const std::string& run_dir, const Options& options) {
  options.Expect({"--width", "--height", "--point-size", "--line-width", "--close-after"});
  viewer::ViewOptions view;
  view.width_px = options.Integer("--width", view.width_px);
  view.height_px = options.Integer("--height", view.height_px);
  view.point_size_px = options.Number("--point-size", view.point_size_px);
  view.line_width_px = options.Number("--line-width", view.line_width_px);
  view.close_after_s = options.Number("--close-after", view.close_after_s);
  const viewer::RunData run = viewer::LoadRunData(run_dir);
  viewer::ViewRunInteractive(run, view);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    PrintUsage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  const std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (command != "render" && command != "export" && command != "view") {
      std::fprintf(stderr, "stereobench-viewer: unknown command '%s'\n\n", command.c_str());
      PrintUsage(stderr);
      return 2;
    }
    if (args.size() < 2 || args[1].rfind("--", 0) == 0) {
      throw Error(ErrorCode::kConfig,
                  "expected RUN_DIR (a directory written by `stereobench run`)");
    }
    const Options options(args, 2);
    if (command == "render") return CmdRender(args[1], options);
    if (command == "export") return CmdExport(args[1], options);
    return CmdView(args[1], options);
  } catch (const Error& e) {
    std::fprintf(stderr, "stereobench-viewer %s: %s\n", command.c_str(), e.what());
    return e.exit_code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stereobench-viewer %s: internal error: %s\n", command.c_str(), e.what());
    return 1;
  }
}
