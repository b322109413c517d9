# PCL (and through it possibly VTK/MPI) is linked by this plugin only; it is built with the viewer
# layer, the other PCL user, so that a build without PCL still has every other plugin.
if(NOT STEREOBENCH_BUILD_VIEWER)
  return()
endif()
find_package(MPI COMPONENTS C QUIET)
find_package(PCL 1.13 REQUIRED COMPONENTS common registration filters kdtree search)
stereobench_add_plugin(sb_estimator_icp_map SOURCES icp_map_estimator.cc
  LIBS ${PCL_LIBRARIES})
target_include_directories(sb_estimator_icp_map SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(sb_estimator_icp_map PRIVATE ${PCL_DEFINITIONS})
# GCC 12 reports a false -Warray-bounds inside Eigen::umeyama (instantiated by PCL's SVD
# estimator) on a float 3-vector load; the code is Eigen's, not ours.
target_compile_options(sb_estimator_icp_map PRIVATE -Wno-array-bounds)
