stereobench_add_plugin(sb_fusion_ekf SOURCES ekf.cc)
