# Tests of the viewer layer: readers, camera fitting, off-screen renders (through a private
# Xvfb, with DISPLAY unset), PLY/PCD export read back with PCL, and the command line.
if(NOT TARGET stereobench_viewer)
  return()
endif()
# PCL's targets are scoped to the viewer folder; look them up again to read exports back (PCL's
# config needs VTK's, which needs MPI::MPI_C).
find_package(MPI COMPONENTS C)
find_package(PCL 1.13 REQUIRED COMPONENTS common io)

stereobench_add_test(viewer_test
  SOURCES run_data_test.cc camera_test.cc display_test.cc render_test.cc export_test.cc
          cli_test.cc framing_test.cc
  LIBS stereobench_viewer stereobench::core opencv_imgcodecs pcl_common pcl_io)
target_include_directories(viewer_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(viewer_test PRIVATE
  STEREOBENCH_BUILD_DIR_FALLBACK="${CMAKE_BINARY_DIR}")
add_dependencies(viewer_test stereobench-viewer)
