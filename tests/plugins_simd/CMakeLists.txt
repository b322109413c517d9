# The plugins' SIMD kernels against their portable code, built twice: as the plugins are
# (plugins_simd), and with STEREOBENCH_NO_SIMD (plugins_simd_portable), where only the portable
# code exists, as on a non-x86 CPU, so that an x86 machine runs that code too.
foreach(variant plugins_simd plugins_simd_portable)
  stereobench_add_test(${variant} SOURCES simd_parity_test.cc LIBS stereobench::core opencv_core)
endforeach()
target_compile_definitions(plugins_simd_portable PRIVATE STEREOBENCH_NO_SIMD=1)
