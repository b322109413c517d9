// The usage of render, view and export: printed by stereobench-viewer (viewer/main.cc) and by
// `stereobench render|view|export --help` (cmd_viewer.cc), which answers without the viewer.
#ifndef STEREOBENCH_APP_VIEWER_USAGE_H_
#define STEREOBENCH_APP_VIEWER_USAGE_H_

#include <string_view>

namespace stereobench {

inline constexpr const char kRenderUsage[] =
    "usage: stereobench-viewer render RUN_DIR --out FILE.png [--view oblique|top|both]\n"
    "                 [--width W] [--height H] [--point-size N] [--line-width N]\n"
    "                 [--no-legend] [--no-grid] [--color-by source|height]\n"
    "      off-screen render of the map (coloured by source, or by height) and the\n"
    "      trajectories over a ground grid (its cell size in the panel label) into one\n"
    "      PNG; --width/--height are per view (default 960x720); `both` (the default) puts\n"
    "      the oblique view left and the top view right in one (2W)xH image. Starts a\n"
    "      private Xvfb when DISPLAY is unset or cannot be opened.\n";

inline constexpr const char kExportUsage[] =
    "usage: stereobench-viewer export RUN_DIR [--out-dir DIR]\n"
    "      writes map.ply and map.pcd (PCL, XYZRGB coloured by origin) into DIR (default\n"
    "      RUN_DIR)\n";

inline constexpr const char kViewUsage[] =
    "usage: stereobench-viewer view RUN_DIR [--width W] [--height H] [--point-size N]\n"
    "                 [--line-width N] [--close-after S]\n"
    "      interactive window (needs DISPLAY); keys 1: oblique, 2: top, q: quit\n";

inline constexpr const char kRunDirNote[] =
    "RUN_DIR holds trajectory.tum, optionally groundtruth.tum and map_points.csv.\n"
    "`stereobench render|view|export ...` runs the same commands.\n";

// The usage of one of the three commands ("" for another name).
inline const char* ViewerCommandUsage(std::string_view command) {
  if (command == "render") return kRenderUsage;
  if (command == "export") return kExportUsage;
  if (command == "view") return kViewUsage;
  return "";
}

}  // namespace stereobench

#endif  // STEREOBENCH_APP_VIEWER_USAGE_H_
