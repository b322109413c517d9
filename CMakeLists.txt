cmake_minimum_required(VERSION 3.22)
# C is enabled because Debian's VTK package config needs MPI::MPI_C (found with MPI's C component).
project(stereobench VERSION 0.1.0 DESCRIPTION "Stereo-vision robot localization workbench"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STEREOBENCH_BUILD_TESTS "Build the GoogleTest suites" ON)
option(STEREOBENCH_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(STEREOBENCH_BUILD_VIEWER "Build the VTK/PCL viewer and the PCL-based plugins" ON)
option(STEREOBENCH_SANITIZE "Build everything with AddressSanitizer and UBSan" OFF)
# OFF: only the portable code of the plugins' SIMD kernels (what a non-x86 CPU runs), on x86 too.
option(STEREOBENCH_SIMD "Compile the x86 SIMD kernels (AVX-512, AVX2, popcnt; picked at run time)"
  ON)

include(GNUInstallDirs)
include(cmake/StereobenchHelpers.cmake)

# Where everything lands in the build tree: the host finds its plugins relative to itself, so
# the layout of the build tree mirrors the installed one.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(STEREOBENCH_PLUGIN_BUILD_DIR ${CMAKE_BINARY_DIR}/lib/stereobench/plugins)
set(STEREOBENCH_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_FULL_LIBDIR}/stereobench/plugins)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs features2d video calib3d videoio)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
# JSON (metrics.json, the report's results): header-only, Debian nlohmann-json3-dev.
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(core)
add_subdirectory(datasets)
add_subdirectory(reports)
add_subdirectory(plugins)
if(STEREOBENCH_BUILD_VIEWER)
  add_subdirectory(viewer)
endif()
add_subdirectory(app)

if(STEREOBENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# find_package(stereobench) for plugins built outside the tree.
include(cmake/StereobenchPackage.cmake)
