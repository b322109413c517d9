# Tables (Markdown, CSV, LaTeX, HTML), the HTML page builder, the cairo plots (PNG, SVG, PDF),
# results.csv and the WebGL viewer fragment.
stereobench_add_test(reports_test
  SOURCES table_test.cc html_page_test.cc plot_test.cc metric_tables_test.cc cairo_plot_test.cc
  LIBS stereobench::reports opencv_imgcodecs)
