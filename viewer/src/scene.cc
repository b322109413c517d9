#include "scene.h"

#include <vtkCellArray.h>
#include <vtkIdTypeArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace stereobench::viewer::internal {
namespace {

vtkSmartPointer<vtkPolyDataMapper> TrajectoryMapper(const std::vector<TumPose>& poses) {
  if (poses.empty()) return nullptr;
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(poses.size()));
  for (size_t i = 0; i < poses.size(); ++i) {
    points->SetPoint(static_cast<vtkIdType>(i), poses[i].world_t_robot.data());
  }
  vtkNew<vtkCellArray> lines;
  lines->InsertNextCell(static_cast<vtkIdType>(poses.size()));
  for (size_t i = 0; i < poses.size(); ++i) lines->InsertCellPoint(static_cast<vtkIdType>(i));
  // A single pose still shows up: as a vertex (drawn with the line width as point size).
  vtkNew<vtkCellArray> verts;
  if (poses.size() == 1) {
    verts->InsertNextCell(1);
    verts->InsertCellPoint(0);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  if (poses.size() > 1) poly->SetLines(lines);
  poly->SetVerts(verts);
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(poly);
  mapper->ScalarVisibilityOff();
  return mapper;
}

// Legend symbols, in the legend's own unit box: a filled square for points, a bar for lines.
vtkSmartPointer<vtkPolyData> SquareSymbol() {
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(0.3, 0.2, 0);
  points->InsertNextPoint(0.7, 0.2, 0);
  points->InsertNextPoint(0.7, 0.8, 0);
  points->InsertNextPoint(0.3, 0.8, 0);
  vtkNew<vtkCellArray> polys;
  const vtkIdType ids[4] = {0, 1, 2, 3};
  polys->InsertNextCell(4, ids);
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetPolys(polys);
  return poly;
}

vtkSmartPointer<vtkPolyData> BarSymbol() {
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(0.0, 0.4, 0);
  points->InsertNextPoint(1.0, 0.4, 0);
  points->InsertNextPoint(1.0, 0.6, 0);
  points->InsertNextPoint(0.0, 0.6, 0);
  vtkNew<vtkCellArray> polys;
  const vtkIdType ids[4] = {0, 1, 2, 3};
  polys->InsertNextCell(4, ids);
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetPolys(polys);
  return poly;
}

// matplotlib's viridis at 0, 0.25, 0.5, 0.75, 1, linearly interpolated.
std::array<uint8_t, 3> Viridis(double t) {
  static const double kStops[5][3] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) * 4.0 : 0.0;
  const int i = std::min(3, static_cast<int>(t));
  const double u = t - i;
  std::array<uint8_t, 3> rgb;
  for (int c = 0; c < 3; ++c) {
    rgb[c] =
        static_cast<uint8_t>(std::lround(kStops[i][c] + u * (kStops[i + 1][c] - kStops[i][c])));
  }
  return rgb;
}

// Grid lines every `step` m over the bounds' x-y extent, at the bounds' lowest z.
vtkSmartPointer<vtkPolyDataMapper> GridMapper(const SceneBounds& b, double step) {
  if (b.empty || !(step > 0)) return nullptr;
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> lines;
  const double z = b.min[2];
  const auto segment = [&](double x0, double y0, double x1, double y1) {
    const vtkIdType a = points->InsertNextPoint(x0, y0, z);
    const vtkIdType c = points->InsertNextPoint(x1, y1, z);
    const vtkIdType ids[2] = {a, c};
    lines->InsertNextCell(2, ids);
  };
  const double x0 = std::ceil(b.min[0] / step) * step, y0 = std::ceil(b.min[1] / step) * step;
  for (double x = x0; x <= b.max[0] + 1e-9 && points->GetNumberOfPoints() < 4000; x += step) {
    segment(x, b.min[1], x, b.max[1]);
  }
  for (double y = y0; y <= b.max[1] + 1e-9 && points->GetNumberOfPoints() < 8000; y += step) {
    segment(b.min[0], y, b.max[0], y);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetLines(lines);
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(poly);
  mapper->ScalarVisibilityOff();
  return mapper;
}

std::array<double, 3> ToUnit(const std::array<uint8_t, 3>& rgb) {
  return {rgb[0] / 255.0, rgb[1] / 255.0, rgb[2] / 255.0};
}

}  // namespace

void SetVtkCamera(const ViewCamera& camera, vtkCamera* vtk_camera) {
  vtk_camera->SetPosition(camera.position.data());
  vtk_camera->SetFocalPoint(camera.focal_point.data());
  vtk_camera->SetViewUp(camera.view_up.data());
  vtk_camera->SetParallelProjection(camera.parallel ? 1 : 0);
  vtk_camera->SetParallelScale(camera.parallel_scale_m);
  vtk_camera->SetViewAngle(camera.view_angle_deg);
  vtk_camera->OrthogonalizeViewUp();
}

Scene::Scene(const RunData& run, double point_size_px, double line_width_px, PointColoring coloring,
             bool grid)
    : run_(run),
      point_size_px_(point_size_px),
      line_width_px_(line_width_px),
      bounds_(ComputeSceneBounds(run)),
      coloring_(coloring) {
  if (grid) grid_mapper_ = GridMapper(bounds_, GridStepM(bounds_));
  if (coloring_ == PointColoring::kHeight && !run.map_points.empty()) {
    std::vector<double> z;
    for (const MapPoint& p : run.map_points) z.push_back(p.world_p[2]);
    std::sort(z.begin(), z.end());
    z_lo_ = z[static_cast<size_t>(std::lround(0.02 * static_cast<double>(z.size() - 1)))];
    z_hi_ = z[static_cast<size_t>(std::lround(0.98 * static_cast<double>(z.size() - 1)))];
    if (!(z_hi_ > z_lo_)) z_hi_ = z_lo_ + 1.0;
  }
  if (!run.map_points.empty()) {
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(static_cast<vtkIdType>(run.map_points.size()));
    vtkNew<vtkUnsignedCharArray> colors;
    colors->SetName("origin_rgb");
    colors->SetNumberOfComponents(3);
    colors->SetNumberOfTuples(static_cast<vtkIdType>(run.map_points.size()));
    std::array<std::array<uint8_t, 3>, kNumPointOrigins> palette;
    for (int o = 0; o < kNumPointOrigins; ++o) {
      palette[o] = PointOriginColor(static_cast<PointOrigin>(o));
    }
    // One vertex cell per point, written as a flat connectivity array (no per-cell inserts).
    vtkNew<vtkIdTypeArray> offsets;
    vtkNew<vtkIdTypeArray> connectivity;
    offsets->SetNumberOfValues(static_cast<vtkIdType>(run.map_points.size()) + 1);
    connectivity->SetNumberOfValues(static_cast<vtkIdType>(run.map_points.size()));
    for (size_t i = 0; i < run.map_points.size(); ++i) {
      const MapPoint& p = run.map_points[i];
      const auto id = static_cast<vtkIdType>(i);
      points->SetPoint(id, p.world_p.data());
      const int o = static_cast<int>(p.origin);
      ++origin_counts_[o];
      const std::array<uint8_t, 3> rgb = coloring_ == PointColoring::kHeight
                                             ? Viridis((p.world_p[2] - z_lo_) / (z_hi_ - z_lo_))
                                             : palette[o];
      colors->SetTypedTuple(id, rgb.data());
      offsets->SetValue(id, id);
      connectivity->SetValue(id, id);
    }
    offsets->SetValue(static_cast<vtkIdType>(run.map_points.size()),
                      static_cast<vtkIdType>(run.map_points.size()));
    vtkNew<vtkCellArray> verts;
    verts->SetData(offsets, connectivity);
    vtkNew<vtkPolyData> poly;
    poly->SetPoints(points);
    poly->SetVerts(verts);
    poly->GetPointData()->SetScalars(colors);
    points_mapper_ = vtkSmartPointer<vtkPolyDataMapper>::New();
    points_mapper_->SetInputData(poly);
    points_mapper_->SetColorModeToDirectScalars();
    points_mapper_->SetScalarModeToUsePointData();
    points_mapper_->ScalarVisibilityOn();
  }
  estimated_mapper_ = TrajectoryMapper(run.estimated);
  truth_mapper_ = TrajectoryMapper(run.ground_truth);
}

vtkSmartPointer<vtkActor> Scene::MakePointsActor() const {
  if (points_mapper_ == nullptr) return nullptr;
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(points_mapper_);
  // Unlit: a point's pixels carry exactly its origin colour, whatever the viewpoint.
  actor->GetProperty()->SetLighting(false);
  actor->GetProperty()->SetPointSize(static_cast<float>(point_size_px_));
  return actor;
}

vtkSmartPointer<vtkActor> Scene::MakeTrajectoryActor(bool estimated) const {
  vtkPolyDataMapper* mapper = estimated ? estimated_mapper_.Get() : truth_mapper_.Get();
  if (mapper == nullptr) return nullptr;
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  const auto color = ToUnit(estimated ? EstimatedTrajectoryColor() : TrueTrajectoryColor());
  actor->GetProperty()->SetColor(color[0], color[1], color[2]);
  actor->GetProperty()->SetLighting(false);
  actor->GetProperty()->SetLineWidth(static_cast<float>(line_width_px_));
  actor->GetProperty()->SetPointSize(static_cast<float>(line_width_px_ * 2));
  return actor;
}

vtkSmartPointer<vtkActor> Scene::MakeGridActor() const {
  if (grid_mapper_ == nullptr) return nullptr;
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(grid_mapper_);
  actor->GetProperty()->SetColor(0.86, 0.86, 0.86);
  actor->GetProperty()->SetLighting(false);
  actor->GetProperty()->SetLineWidth(1.0f);
  return actor;
}

vtkSmartPointer<vtkLegendBoxActor> Scene::MakeLegend(int panel_width_px,
                                                     int panel_height_px) const {
  struct Entry {
    vtkSmartPointer<vtkPolyData> symbol;
    std::string text;
    std::array<double, 3> color;
  };
  std::vector<Entry> entries;
  if (coloring_ == PointColoring::kHeight && !run_.map_points.empty()) {
    char low[64], high[64];
    std::snprintf(low, sizeof(low), "points at z = %.2f m", z_lo_);
    std::snprintf(high, sizeof(high), "points at z = %.2f m", z_hi_);
    entries.push_back({SquareSymbol(), low, ToUnit(Viridis(0.0))});
    entries.push_back({SquareSymbol(), high, ToUnit(Viridis(1.0))});
  }
  for (int o = 0; o < kNumPointOrigins && coloring_ == PointColoring::kSource; ++o) {
    const auto origin = static_cast<PointOrigin>(o);
    if (origin_counts_[o] == 0 && run_.has_map_points) continue;
    entries.push_back(
        {SquareSymbol(),
         std::string(PointOriginLabel(origin)) + " (" + std::to_string(origin_counts_[o]) + ")",
         ToUnit(PointOriginColor(origin))});
  }
  entries.push_back({BarSymbol(), "estimated trajectory", ToUnit(EstimatedTrajectoryColor())});
  if (run_.has_ground_truth) {
    entries.push_back({BarSymbol(), "ground truth", ToUnit(TrueTrajectoryColor())});
  }
  auto legend = vtkSmartPointer<vtkLegendBoxActor>::New();
  legend->SetNumberOfEntries(static_cast<int>(entries.size()));
  for (size_t i = 0; i < entries.size(); ++i) {
    legend->SetEntry(static_cast<int>(i), entries[i].symbol, entries[i].text.c_str(),
                     entries[i].color.data());
  }
  legend->BorderOff();
  legend->BoxOff();
  legend->GetEntryTextProperty()->SetColor(0.1, 0.1, 0.1);
  legend->GetEntryTextProperty()->ShadowOff();
  legend->GetEntryTextProperty()->BoldOff();
  legend->GetEntryTextProperty()->ItalicOff();
  legend->GetEntryTextProperty()->SetVerticalJustificationToCentered();
  // Top-left corner of the panel, 22 px per entry and as wide as its longest text (about 8 px
  // per character at that size, plus the symbol), so that no entry is cut or shrunk.
  size_t longest = 0;
  for (const Entry& e : entries) longest = std::max(longest, e.text.size());
  const double w_px = panel_width_px > 0 ? panel_width_px : 960.0;
  const double h_px = panel_height_px > 0 ? panel_height_px : 720.0;
  const double height = std::min(0.9, 22.0 * static_cast<double>(entries.size()) / h_px);
  const double width = std::min(0.95, (40.0 + 8.0 * static_cast<double>(longest)) / w_px);
  legend->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  legend->GetPositionCoordinate()->SetValue(0.01, 0.99 - height);
  legend->GetPosition2Coordinate()->SetCoordinateSystemToNormalizedViewport();
  legend->GetPosition2Coordinate()->SetValue(width, height);
  return legend;
}

void Scene::ApplyCamera(const ViewCamera& camera, vtkRenderer* renderer) const {
  SetVtkCamera(camera, renderer->GetActiveCamera());
  // The renderer does not reset the clipping range by itself; fit it to the scene (grown a
  // little, so that wide lines and big points at the edge are not clipped).
  double bounds[6];
  for (int i = 0; i < 3; ++i) {
    const double pad = 0.05 * (bounds_.max[i] - bounds_.min[i]) + 0.1;
    bounds[2 * i] = bounds_.min[i] - pad;
    bounds[2 * i + 1] = bounds_.max[i] + pad;
  }
  renderer->ResetCameraClippingRange(bounds);
}

vtkRenderer* Scene::AddPanel(vtkRenderWindow* window, double x0, double x1,
                             const ViewCamera& camera, const std::string& label, bool with_legend) {
  vtkNew<vtkRenderer> base;
  base->SetViewport(x0, 0.0, x1, 1.0);
  base->SetBackground(1.0, 1.0, 1.0);
  base->SetLayer(0);
  vtkNew<vtkRenderer> overlay;
  overlay->SetViewport(x0, 0.0, x1, 1.0);
  overlay->SetLayer(1);
  overlay->InteractiveOff();
  overlay->SetActiveCamera(base->GetActiveCamera());

  if (auto grid = MakeGridActor()) base->AddActor(grid);
  if (auto points = MakePointsActor()) base->AddActor(points);
  for (bool estimated : {false, true}) {
    // Ground truth first, so the estimate is drawn over it where they coincide.
    if (auto actor = MakeTrajectoryActor(estimated)) base->AddActor(actor);
    if (auto actor = MakeTrajectoryActor(estimated)) overlay->AddActor(actor);
  }
  if (with_legend) {
    const int* size = window->GetSize();
    overlay->AddViewProp(MakeLegend(static_cast<int>((x1 - x0) * size[0]), size[1]));
  }
  if (!label.empty()) {
    vtkNew<vtkTextActor> text;
    text->SetInput(label.c_str());
    text->GetTextProperty()->SetColor(0.25, 0.25, 0.25);
    text->GetTextProperty()->SetFontSize(16);
    text->GetTextProperty()->ShadowOff();
    text->GetPositionCoordinate()->SetCoordinateSystemToViewport();  // px within the panel
    text->GetPositionCoordinate()->SetValue(8, 8);
    overlay->AddViewProp(text);
  }
  window->AddRenderer(base);
  window->AddRenderer(overlay);
  ApplyCamera(camera, base);
  return base;
}

}  // namespace stereobench::viewer::internal
