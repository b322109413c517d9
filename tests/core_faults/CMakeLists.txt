stereobench_add_test(core_faults_test SOURCES fault_injection_test.cc LIBS stereobench::core)
