// Internal: the VTK scene shared by off-screen renders and the interactive view.
#ifndef STEREOBENCH_VIEWER_SRC_SCENE_H_
#define STEREOBENCH_VIEWER_SRC_SCENE_H_

#include "stereobench/viewer/render.h"
#include "stereobench/viewer/run_data.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkLegendBoxActor.h>
#include <vtkPolyDataMapper.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include <array>
#include <string>

namespace stereobench::viewer::internal {

// Geometry built once per run; actors are made per panel from it (sharing the mappers).
class Scene {
 public:
  Scene(const RunData& run, double point_size_px, double line_width_px,
        PointColoring coloring = PointColoring::kSource, bool grid = true);

  // Adds one panel to `window` covering viewport [x0, x1] x [0, 1]: a base renderer (layer 0)
  // holding the map and the trajectories, and an overlay (layer 1) drawing the trajectories
  // again on top, so points never hide them. Both share the panel's camera, which is set from
  // `camera`. Returns the base renderer.
  vtkRenderer* AddPanel(vtkRenderWindow* window, double x0, double x1, const ViewCamera& camera,
                        const std::string& label, bool with_legend);

  const SceneBounds& bounds() const { return bounds_; }

  // Sets the renderer's camera from `camera` and its clipping range from the scene bounds.
  void ApplyCamera(const ViewCamera& camera, vtkRenderer* renderer) const;

 private:
  vtkSmartPointer<vtkActor> MakePointsActor() const;
  vtkSmartPointer<vtkActor> MakeTrajectoryActor(bool estimated) const;
  // Sized for a panel of that many pixels (0: a 960 x 720 panel).
  vtkSmartPointer<vtkLegendBoxActor> MakeLegend(int panel_width_px, int panel_height_px) const;
  vtkSmartPointer<vtkActor> MakeGridActor() const;

  const RunData& run_;
  double point_size_px_;
  double line_width_px_;
  SceneBounds bounds_;
  vtkSmartPointer<vtkPolyDataMapper> points_mapper_;
  vtkSmartPointer<vtkPolyDataMapper> estimated_mapper_;
  vtkSmartPointer<vtkPolyDataMapper> truth_mapper_;
  vtkSmartPointer<vtkPolyDataMapper> grid_mapper_;  // null without a grid
  PointColoring coloring_;
  double z_lo_ = 0.0, z_hi_ = 1.0;  // the height colour map's range (2nd..98th percentile)
  std::array<size_t, kNumPointOrigins> origin_counts_{};
};

// Copies `camera` into a vtkCamera (the single place where ViewCamera meets VTK).
void SetVtkCamera(const ViewCamera& camera, vtkCamera* vtk_camera);

}  // namespace stereobench::viewer::internal

#endif  // STEREOBENCH_VIEWER_SRC_SCENE_H_
