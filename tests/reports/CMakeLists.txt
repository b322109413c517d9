# Tables (Markdown, CSV, LaTeX, HTML), the HTML page builder, the cairo plots (PNG, SVG, PDF),
# results.csv, the WebGL viewer fragment, the report's table registry and the run-record CSV files.
stereobench_add_test(reports_test
  SOURCES table_test.cc html_page_test.cc plot_test.cc metric_tables_test.cc cairo_plot_test.cc
          run_record_test.cc report_tables_test.cc
  LIBS stereobench::reports opencv_imgcodecs)
