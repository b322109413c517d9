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

Scene::Scene(const RunData& run, double point_size_px, double line_width_px)
    : run_(run),
      point_size_px_(point_size_px),
      line_width_px_(line_width_px),
      bounds_(ComputeSceneBounds(run)) {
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
      colors->SetTypedTuple(id, palette[o].data());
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

vtkSmartPointer<vtkLegendBoxActor> Scene::MakeLegend() const {
  struct Entry {
    vtkSmartPointer<vtkPolyData> symbol;
    std::string text;
    std::array<double, 3> color;
  };
  std::vector<Entry> entries;
  for (int o = 0; o < kNumPointOrigins; ++o) {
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
  // Top-left corner of the panel, about 5% of its height per entry.
  const double height = 0.05 * static_cast<double>(entries.size());
  legend->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  legend->GetPositionCoordinate()->SetValue(0.01, 0.99 - height);
  legend->GetPosition2Coordinate()->SetCoordinateSystemToNormalizedViewport();
  legend->GetPosition2Coordinate()->SetValue(0.36, height);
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

  if (auto points = MakePointsActor()) base->AddActor(points);
  for (bool estimated : {false, true}) {
    // Ground truth first, so the estimate is drawn over it where they coincide.
    if (auto actor = MakeTrajectoryActor(estimated)) base->AddActor(actor);
    if (auto actor = MakeTrajectoryActor(estimated)) overlay->AddActor(actor);
  }
  if (with_legend) overlay->AddViewProp(MakeLegend());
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
