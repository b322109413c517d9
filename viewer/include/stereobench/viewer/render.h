// Off-screen renders of a run: the 3D feature map coloured by point origin, the estimated
// trajectory and the true one, from an oblique and/or a top-down viewpoint, written as PNG.
#ifndef STEREOBENCH_VIEWER_RENDER_H_
#define STEREOBENCH_VIEWER_RENDER_H_

#include "stereobench/viewer/display.h"
#include "stereobench/viewer/run_data.h"

#include <array>
#include <string>
#include <vector>

namespace stereobench::viewer {

enum class ViewKind {
  kOblique,  // perspective, from behind-right of the start, looking down ~35 degrees
  kTop,      // orthographic, looking down -z: world x to the right, world y up
};

// Which panels an image holds. kBoth puts oblique (left) and top (right) side by side in one
// image of (2 * width) x height.
enum class ViewLayout { kOblique, kTop, kBoth };

// Parses "oblique", "top" or "both" (case-insensitive); throws Error(kConfig) listing them.
ViewLayout ParseViewLayout(const std::string& name);
// The panels of a layout, left to right.
std::vector<ViewKind> PanelsOf(ViewLayout layout);

// Map points coloured by where they come from (PointOriginColor: descriptor-matched,
// block-matched, tracked, detected) or by their height z (viridis from the 2nd to the 98th
// percentile of the map's z).
enum class PointColoring { kSource, kHeight };
// "source" or "height"; throws Error(kConfig) otherwise.
PointColoring ParsePointColoring(const std::string& name);

struct RenderOptions {
  ViewLayout layout = ViewLayout::kBoth;  // which panels the image holds
  int width_px = 960;                     // width of one panel (px, 16..8192)
  int height_px = 720;                    // height of one panel (px, 16..8192)
  double point_size_px = 3.0;             // map point size (px, 1..64)
  double line_width_px = 3.0;             // trajectory line width (px, 1..32)
  bool legend = true;                     // legend box in the first panel
  bool grid = true;                       // a ground grid (its cell size in the panel label)
  PointColoring coloring = PointColoring::kSource;  // map points by source or by height
  XvfbOptions xvfb;                                 // used only when there is no usable display
};

// Throws Error(kConfig) naming the field, its value and the allowed range.
void ValidateRenderOptions(const RenderOptions& options);

// Axis-aligned bounds a render frames: both trajectories whole, and the bulk of the map: with
// kRobustMinPoints points or more, the 2nd to 98th percentile of the points on each axis (a few
// far outliers, e.g. points triangulated at the horizon, would otherwise shrink the trajectory to
// a few pixels), else every point (m).
struct SceneBounds {
  std::array<double, 3> min{0, 0, 0};
  std::array<double, 3> max{0, 0, 0};
  bool empty = true;
};
inline constexpr size_t kRobustMinPoints = 50;
SceneBounds ComputeSceneBounds(const RunData& run);

// The ground grid's cell size for `bounds`: 1, 2 or 5 times a power of ten, about an eighth of
// the larger horizontal extent (m).
double GridStepM(const SceneBounds& bounds);

// A camera in VTK's terms, fitted to the scene. It is the exact camera a render uses, so a test
// (or a caller placing annotations) can project world points into the image with ProjectToPixel.
struct ViewCamera {
  std::array<double, 3> position{0, 0, 1};     // eye (world, m)
  std::array<double, 3> focal_point{0, 0, 0};  // look-at point (world, m)
  std::array<double, 3> view_up{0, 1, 0};      // up direction (world)
  bool parallel = false;                       // orthographic projection
  double parallel_scale_m = 1.0;               // half the visible height (m), when parallel
  double view_angle_deg = 30.0;                // vertical field of view (deg), when perspective
};

// The camera of `view` framing `bounds` (with a margin) in a panel of the given aspect
// (width / height > 0). Degenerate bounds (a single point) are framed as a 1 m cube.
ViewCamera FitViewCamera(ViewKind view, const SceneBounds& bounds, double aspect);

// Where world point `world_p` lands in a panel of width_px x height_px seen by `camera`:
// (column, row) in pixels, row 0 at the top, pixel centres at integer + 0.5. Uses VTK's own
// view-projection matrix, so it matches the render exactly. For a multi-panel image add the
// panel's left offset (panel index * width_px) to the column.
std::array<double, 2> ProjectToPixel(const ViewCamera& camera, int width_px, int height_px,
                                     const std::array<double, 3>& world_p);

struct RenderResult {
  int image_width_px = 0;
  int image_height_px = 0;
  std::vector<ViewCamera> cameras;  // one per panel, left to right
  double render_ms = 0.0;           // scene build + render + PNG write, without X server start
  double display_ms = 0.0;          // time to get a display (starting Xvfb when needed)
  std::string display_name;         // the X display used
  int xvfb_pid = 0;                 // the private Xvfb's pid (0 when none was needed); it has
                                    // been stopped and reaped when RenderRunToPng returns
};

// Renders `run` off-screen into `out_png` (written to "<out_png>.tmp.<pid>" then renamed; the
// parent directory is created). Starts a private Xvfb when there is no usable display (see
// ScopedDisplay) and stops it before returning or throwing. Throws Error(kConfig) on bad
// options, Error(kInput) when there is nothing to draw, Error(kIo) when the file cannot be
// written or no X server can be had.
RenderResult RenderRunToPng(const RunData& run, const RenderOptions& options,
                            const std::string& out_png);

struct ViewOptions {
  int width_px = 1280;         // window width (px)
  int height_px = 900;         // window height (px)
  double point_size_px = 3.0;  // map point size (px, 1..64)
  double line_width_px = 3.0;  // trajectory line width (px, 1..32)
  // Closes the window after this many seconds (> 0), for scripted smoke tests; 0: stays open
  // until the user closes it.
  double close_after_s = 0.0;
};

// Opens an interactive window (trackball camera; keys '1' oblique view, '2' top view, 'q'
// quit) and returns when it is closed. Needs a usable X display: throws Error(kConfig) "view
// needs an X display: DISPLAY is not set ..." (or "... cannot be opened") otherwise; it never
// starts Xvfb, since nobody could see the window.
void ViewRunInteractive(const RunData& run, const ViewOptions& options);

}  // namespace stereobench::viewer

#endif  // STEREOBENCH_VIEWER_RENDER_H_
