#include "stereobench/viewer/render.h"

#include "scene.h"
#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"

#include <vtkCamera.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <unistd.h>

namespace stereobench::viewer {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

constexpr double kPi = 3.14159265358979323846;
// Oblique viewpoint: from behind (-x) and to the right (-y) of the scene, 35 degrees up.
constexpr double kObliqueAzimuthDeg = 30.0;
constexpr double kObliqueElevationDeg = 35.0;
constexpr double kObliqueViewAngleDeg = 30.0;
// Fraction of empty border around the fitted scene.
constexpr double kFitMargin = 1.08;
// Half extent given to a degenerate axis, so that a single point or a straight line still has
// a frame (m).
constexpr double kMinHalfExtentM = 0.5;

using Vec3 = std::array<double, 3>;
double Dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 Cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec3 Normalized(const Vec3& a) {
  const double n = std::sqrt(Dot(a, a));
  return {a[0] / n, a[1] / n, a[2] / n};
}

void CheckRange(const char* field, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) {
    char buffer[160];
    std::snprintf(buffer, sizeof(buffer), "%s = %g, must be in [%g, %g]", field, value, lo, hi);
    throw Error(ErrorCode::kConfig, buffer);
  }
}

std::string PanelLabel(ViewKind view, const SceneBounds& bounds, bool grid) {
  char cell[64] = "";
  if (grid) std::snprintf(cell, sizeof(cell), ", grid %g m", GridStepM(bounds));
  if (view == ViewKind::kOblique) return std::string("oblique view") + cell;
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer), "top view (x right, y up): %.2f m x %.2f m%s",
                bounds.max[0] - bounds.min[0], bounds.max[1] - bounds.min[1], cell);
  return buffer;
}

}  // namespace

ViewLayout ParseViewLayout(const std::string& name) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "oblique") return ViewLayout::kOblique;
  if (lower == "top") return ViewLayout::kTop;
  if (lower == "both") return ViewLayout::kBoth;
  throw Error(ErrorCode::kConfig, "--view '" + name + "': expected one of oblique, top, both");
}

std::vector<ViewKind> PanelsOf(ViewLayout layout) {
  switch (layout) {
    case ViewLayout::kOblique:
      return {ViewKind::kOblique};
    case ViewLayout::kTop:
      return {ViewKind::kTop};
    case ViewLayout::kBoth:
      return {ViewKind::kOblique, ViewKind::kTop};
  }
  return {};
}

void ValidateRenderOptions(const RenderOptions& options) {
  CheckRange("width_px", options.width_px, 16, 8192);
  CheckRange("height_px", options.height_px, 16, 8192);
  CheckRange("point_size_px", options.point_size_px, 1, 64);
  CheckRange("line_width_px", options.line_width_px, 1, 32);
}

SceneBounds ComputeSceneBounds(const RunData& run) {
  SceneBounds bounds;
  const auto add = [&](const std::array<double, 3>& p) {
    for (int i = 0; i < 3; ++i) {
      bounds.min[i] = bounds.empty ? p[i] : std::min(bounds.min[i], p[i]);
      bounds.max[i] = bounds.empty ? p[i] : std::max(bounds.max[i], p[i]);
    }
    bounds.empty = false;
  };
  if (run.map_points.size() >= kRobustMinPoints) {
    std::array<std::vector<double>, 3> axis;
    for (const MapPoint& p : run.map_points) {
      for (int i = 0; i < 3; ++i) {
        if (std::isfinite(p.world_p[i])) axis[i].push_back(p.world_p[i]);
      }
    }
    std::array<double, 3> lo{}, hi{};
    bool ok = true;
    for (int i = 0; i < 3; ++i) {
      std::vector<double>& v = axis[i];
      if (v.empty()) {
        ok = false;
        break;
      }
      const auto at = [&v](double q) {
        const size_t k = static_cast<size_t>(std::lround(q * static_cast<double>(v.size() - 1)));
        std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
        return v[k];
      };
      lo[i] = at(0.02);
      hi[i] = at(0.98);
    }
    if (ok) {
      add(lo);
      add(hi);
    }
  } else {
    for (const MapPoint& p : run.map_points) add(p.world_p);
  }
  for (const TumPose& pose : run.estimated) add(pose.world_t_robot);
  for (const TumPose& pose : run.ground_truth) add(pose.world_t_robot);
  return bounds;
}

double GridStepM(const SceneBounds& bounds) {
  const double extent =
      std::max({bounds.max[0] - bounds.min[0], bounds.max[1] - bounds.min[1], 1e-3});
  const double raw = extent / 8.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / p;
  return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * p;
}

PointColoring ParsePointColoring(const std::string& name) {
  if (name == "source") return PointColoring::kSource;
  if (name == "height") return PointColoring::kHeight;
  throw Error(ErrorCode::kConfig, "--color-by '" + name + "': expected source or height");
}

ViewCamera FitViewCamera(ViewKind view, const SceneBounds& bounds, double aspect) {
  SB_CHECK(aspect > 0.0);
  std::array<double, 3> center{0, 0, 0};
  std::array<double, 3> half{kMinHalfExtentM, kMinHalfExtentM, kMinHalfExtentM};
  if (!bounds.empty) {
    for (int i = 0; i < 3; ++i) {
      center[i] = 0.5 * (bounds.min[i] + bounds.max[i]);
      half[i] = std::max(0.5 * (bounds.max[i] - bounds.min[i]), kMinHalfExtentM);
    }
  }
  const double radius = std::sqrt(half[0] * half[0] + half[1] * half[1] + half[2] * half[2]);
  ViewCamera camera;
  camera.focal_point = center;
  if (view == ViewKind::kTop) {
    // Looking down -z with +y up puts +x to the right: the usual x-y plot of a trajectory.
    camera.parallel = true;
    camera.position = {center[0], center[1], center[2] + half[2] + 2.0 * radius + 1.0};
    camera.view_up = {0, 1, 0};
    camera.parallel_scale_m = kFitMargin * std::max(half[1], half[0] / aspect);
    return camera;
  }
  camera.parallel = false;
  camera.view_angle_deg = kObliqueViewAngleDeg;
  const double azimuth = kObliqueAzimuthDeg * kPi / 180.0;
  const double elevation = kObliqueElevationDeg * kPi / 180.0;
  const std::array<double, 3> eye_dir = {-std::cos(elevation) * std::cos(azimuth),
                                         -std::cos(elevation) * std::sin(azimuth),
                                         std::sin(elevation)};
  // The smallest distance at which all eight bound corners fit in the frustum (looking at the
  // centre): for a corner at `along` towards the eye and (x, y) across the view, the depth
  // d - along must reach |x| / tan(half_h) and |y| / tan(half_v). Tighter than a bounding
  // sphere for the long, flat scenes of ground robots.
  const double half_v = 0.5 * kObliqueViewAngleDeg * kPi / 180.0;
  const double tan_v = std::tan(half_v) / kFitMargin;
  const double tan_h = aspect * std::tan(half_v) / kFitMargin;
  const std::array<double, 3> up = {0, 0, 1};
  // right = forward x up with forward = -eye_dir; true_up = right x forward.
  const std::array<double, 3> right =
      Normalized(Cross({-eye_dir[0], -eye_dir[1], -eye_dir[2]}, up));
  const std::array<double, 3> true_up = Cross(right, {-eye_dir[0], -eye_dir[1], -eye_dir[2]});
  double distance = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    const std::array<double, 3> offset = {(corner & 1) ? half[0] : -half[0],
                                          (corner & 2) ? half[1] : -half[1],
                                          (corner & 4) ? half[2] : -half[2]};
    const double along = Dot(offset, eye_dir);
    distance = std::max(distance, along + std::abs(Dot(offset, right)) / tan_h);
    distance = std::max(distance, along + std::abs(Dot(offset, true_up)) / tan_v);
  }
  distance = std::max(distance, radius * 1e-3 + 1e-3);
  for (int i = 0; i < 3; ++i) camera.position[i] = center[i] + distance * eye_dir[i];
  camera.view_up = {0, 0, 1};
  return camera;
}

std::array<double, 2> ProjectToPixel(const ViewCamera& camera, int width_px, int height_px,
                                     const std::array<double, 3>& world_p) {
  SB_CHECK(width_px > 0 && height_px > 0);
  vtkNew<vtkCamera> vtk_camera;
  internal::SetVtkCamera(camera, vtk_camera);
  // The clipping range changes only depth, not where a point lands in x and y.
  vtk_camera->SetClippingRange(0.01, 1e6);
  const double aspect = static_cast<double>(width_px) / height_px;
  vtkMatrix4x4* clip_from_world = vtk_camera->GetCompositeProjectionTransformMatrix(aspect, -1, 1);
  const double in[4] = {world_p[0], world_p[1], world_p[2], 1.0};
  double clip[4];
  clip_from_world->MultiplyPoint(in, clip);
  const double ndc_x = clip[0] / clip[3];
  const double ndc_y = clip[1] / clip[3];
  // NDC [-1, 1] spans the viewport's pixel edges; image rows count from the top.
  return {0.5 * (ndc_x + 1.0) * width_px, 0.5 * (1.0 - ndc_y) * height_px};
}

RenderResult RenderRunToPng(const RunData& run, const RenderOptions& options,
                            const std::string& out_png) {
  ValidateRenderOptions(options);
  const SceneBounds bounds = ComputeSceneBounds(run);
  if (bounds.empty) {
    throw Error(ErrorCode::kInput,
                run.run_dir + ": nothing to draw: the trajectory and the map are empty");
  }
  const std::filesystem::path out_path(out_png);
  if (out_path.has_parent_path()) EnsureWritableDir(out_path.parent_path().string());

  RenderResult result;
  const std::vector<ViewKind> panels = PanelsOf(options.layout);
  result.image_width_px = options.width_px * static_cast<int>(panels.size());
  result.image_height_px = options.height_px;

  const Clock::time_point display_start = Clock::now();
  // Declared before every VTK object, so the X server outlives the window's connection.
  ScopedDisplay display(options.xvfb);
  result.display_ms = MsSince(display_start);
  result.display_name = display.display_name();
  if (display.private_server() != nullptr) result.xvfb_pid = display.private_server()->pid();

  const Clock::time_point render_start = Clock::now();
  const std::string tmp = AtomicTempPath(out_png);
  {
    internal::Scene scene(run, options.point_size_px, options.line_width_px, options.coloring,
                          options.grid);
    vtkNew<vtkRenderWindow> window;
    window->SetOffScreenRendering(1);
    // No multisampling: pixels keep their exact colours (tests and colour keys rely on it).
    window->SetMultiSamples(0);
    window->SetNumberOfLayers(2);
    window->SetSize(result.image_width_px, result.image_height_px);
    const double aspect = static_cast<double>(options.width_px) / options.height_px;
    for (size_t i = 0; i < panels.size(); ++i) {
      const ViewCamera camera = FitViewCamera(panels[i], bounds, aspect);
      result.cameras.push_back(camera);
      scene.AddPanel(window, static_cast<double>(i) / panels.size(),
                     static_cast<double>(i + 1) / panels.size(), camera,
                     PanelLabel(panels[i], bounds, options.grid), options.legend && i == 0);
    }
    window->Render();

    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(window);
    grab->SetInputBufferTypeToRGB();
    grab->ReadFrontBufferOff();
    grab->Update();
    vtkNew<vtkPNGWriter> writer;
    writer->SetFileName(tmp.c_str());
    writer->SetInputConnection(grab->GetOutputPort());
    writer->Write();
    if (writer->GetErrorCode() != 0 || !std::filesystem::exists(tmp)) {
      ::unlink(tmp.c_str());
      throw Error(ErrorCode::kIo, out_png + ": cannot write the PNG (VTK error code " +
                                      std::to_string(writer->GetErrorCode()) + ")");
    }
  }
  RenameIntoPlace(tmp, out_png, FileSync::kNone);
  result.render_ms = MsSince(render_start);
  return result;
}

}  // namespace stereobench::viewer
