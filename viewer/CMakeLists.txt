# Off-screen renders (VTK), interactive view, PLY/PCD export (PCL): the only layer with VTK/PCL.
# The stereobench-viewer program that drives it is built in app/.
# Debian's VTK package config refers to MPI::MPI_C, so MPI's C component is looked up first.
find_package(MPI COMPONENTS C)
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonColor CommonDataModel CommonTransforms
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
  RenderingUI InteractionStyle IOImage)
# PCL's package config runs its own find_package(VTK ...), which overwrites VTK_LIBRARIES.
set(STEREOBENCH_VIEWER_VTK_MODULES ${VTK_LIBRARIES})
find_package(PCL 1.13 REQUIRED COMPONENTS common io)
# Debian's VTK renders through GLX only (no OSMesa, no EGL): an X server is always needed, which
# is why the viewer checks the display with Xlib and starts a private Xvfb when there is none.
find_package(X11 REQUIRED)

file(GLOB STEREOBENCH_VIEWER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(stereobench_viewer SHARED ${STEREOBENCH_VIEWER_SOURCES})
# display.cc includes Xlib, whose macros (Success, None, Status) break Eigen and VTK headers in
# any file compiled after it: it stays out of unity builds (CMAKE_UNITY_BUILD=ON, .ci/sanitize.sh).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/display.cc PROPERTIES
  SKIP_UNITY_BUILD_INCLUSION ON)
add_library(stereobench::viewer ALIAS stereobench_viewer)
stereobench_target_defaults(stereobench_viewer)
target_include_directories(stereobench_viewer
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The public headers expose only stereobench and standard types; VTK, PCL and Xlib stay private
# so that whoever links the viewer does not inherit their include paths or flags.
target_include_directories(stereobench_viewer SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(stereobench_viewer
  PUBLIC stereobench::core
  PRIVATE ${STEREOBENCH_VIEWER_VTK_MODULES} pcl_common pcl_io X11::X11)
set_target_properties(stereobench_viewer PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
# Registers the OpenGL2 render window factory (and FreeType text) in the viewer's translation
# units; without it vtkRenderWindow::New() returns an object that cannot render.
vtk_module_autoinit(TARGETS stereobench_viewer MODULES ${STEREOBENCH_VIEWER_VTK_MODULES})

install(TARGETS stereobench_viewer
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/stereobench DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
