# Tables (one table model rendered as Markdown, CSV, LaTeX and HTML), a self-contained HTML page
# builder with an inlined WebGL point-cloud viewer, results.csv, and plots drawn with cairo (PNG,
# SVG, PDF). Depends on core only (no VTK, no Python); cairo stays private to this library.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
file(GLOB STEREOBENCH_REPORTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(stereobench_reports SHARED ${STEREOBENCH_REPORTS_SOURCES})
add_library(stereobench::reports ALIAS stereobench_reports)
stereobench_target_defaults(stereobench_reports)
target_include_directories(stereobench_reports PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# cv::Mat appears in the plot API (core's PUBLIC opencv_core); PNG encoding stays private.
target_link_libraries(stereobench_reports PUBLIC stereobench::core opencv_imgproc
  PRIVATE opencv_imgcodecs PkgConfig::CAIRO nlohmann_json::nlohmann_json)
install(TARGETS stereobench_reports LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
