# EuRoC MAV source: sensor.yaml through core's YamlReader; rectification, frame list and simulated
# encoders from the datasets library.
stereobench_add_plugin(sb_source_euroc SOURCES euroc_source.cc
  LIBS stereobench::datasets opencv_imgcodecs)
