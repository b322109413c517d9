#include "scene.h"
#include "stereobench/error.h"
#include "stereobench/viewer/display.h"
#include "stereobench/viewer/render.h"

#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>

#include <cmath>
#include <cstdlib>
#include <cstring>

namespace stereobench::viewer {
namespace {

struct KeyContext {
  const internal::Scene* scene;
  vtkRenderer* renderer;
  vtkRenderWindow* window;
  double aspect;
};

void OnKeyPress(vtkObject* caller, unsigned long /*event*/, void* client_data, void*) {
  auto* interactor = static_cast<vtkRenderWindowInteractor*>(caller);
  const auto* context = static_cast<KeyContext*>(client_data);
  const char* key = interactor->GetKeySym();
  if (key == nullptr) return;
  ViewKind view;
  if (std::strcmp(key, "1") == 0) {
    view = ViewKind::kOblique;
  } else if (std::strcmp(key, "2") == 0) {
    view = ViewKind::kTop;
  } else {
    return;
  }
  context->scene->ApplyCamera(FitViewCamera(view, context->scene->bounds(), context->aspect),
                              context->renderer);
  context->window->Render();
}

void OnTimer(vtkObject* caller, unsigned long /*event*/, void*, void*) {
  static_cast<vtkRenderWindowInteractor*>(caller)->TerminateApp();
}

}  // namespace

void ViewRunInteractive(const RunData& run, const ViewOptions& options) {
  // Checked before any VTK object exists: VTK aborts the process when it cannot open $DISPLAY.
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || display[0] == '\0') {
    throw Error(ErrorCode::kConfig,
                "view needs an X display: DISPLAY is not set (run it in a desktop session or "
                "over `ssh -X`; for images without a display use `stereobench-viewer render`)");
  }
  if (!DisplayIsUsable(display)) {
    throw Error(ErrorCode::kConfig,
                std::string("view needs an X display: DISPLAY='") + display +
                    "' cannot be opened (is the X server running and are you allowed to "
                    "connect? for images without a display use `stereobench-viewer render`)");
  }
  if (!(options.width_px >= 16 && options.height_px >= 16)) {
    throw Error(ErrorCode::kConfig, "view window size " + std::to_string(options.width_px) + "x" +
                                        std::to_string(options.height_px) +
                                        ": must be at least 16x16");
  }
  if (!(options.close_after_s >= 0.0)) {
    throw Error(ErrorCode::kConfig,
                "close_after_s = " + std::to_string(options.close_after_s) + ", must be >= 0");
  }
  const SceneBounds bounds = ComputeSceneBounds(run);
  if (bounds.empty) {
    throw Error(ErrorCode::kInput,
                run.run_dir + ": nothing to draw: the trajectory and the map are empty");
  }

  internal::Scene scene(run, options.point_size_px, options.line_width_px);
  vtkNew<vtkRenderWindow> window;
  window->SetNumberOfLayers(2);
  window->SetSize(options.width_px, options.height_px);
  window->SetWindowName(("stereobench-viewer: " + run.run_dir).c_str());
  const double aspect = static_cast<double>(options.width_px) / options.height_px;
  vtkRenderer* renderer =
      scene.AddPanel(window, 0.0, 1.0, FitViewCamera(ViewKind::kOblique, bounds, aspect),
                     "1: oblique  2: top  mouse: rotate/pan/zoom  q: quit", true);

  vtkNew<vtkRenderWindowInteractor> interactor;
  interactor->SetRenderWindow(window);
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  style->SetDefaultRenderer(renderer);
  interactor->SetInteractorStyle(style);

  KeyContext context{&scene, renderer, window, aspect};
  vtkNew<vtkCallbackCommand> key_callback;
  key_callback->SetCallback(OnKeyPress);
  key_callback->SetClientData(&context);
  interactor->AddObserver(vtkCommand::KeyPressEvent, key_callback);

  interactor->Initialize();
  vtkNew<vtkCallbackCommand> timer_callback;
  if (options.close_after_s > 0.0) {
    timer_callback->SetCallback(OnTimer);
    interactor->AddObserver(vtkCommand::TimerEvent, timer_callback);
    interactor->CreateOneShotTimer(
        static_cast<unsigned long>(std::lround(options.close_after_s * 1000.0)));
  }
  window->Render();
  interactor->Start();
  // Release the X resources while the display is surely still there.
  window->Finalize();
}

}  // namespace stereobench::viewer
