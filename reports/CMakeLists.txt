# Tables (one table model rendered as Markdown, CSV, LaTeX and HTML) and plots.
file(GLOB STEREOBENCH_REPORTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(stereobench_reports SHARED ${STEREOBENCH_REPORTS_SOURCES})
add_library(stereobench::reports ALIAS stereobench_reports)
stereobench_target_defaults(stereobench_reports)
target_include_directories(stereobench_reports PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stereobench_reports PUBLIC stereobench::core)
install(TARGETS stereobench_reports LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
