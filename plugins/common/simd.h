// Which CPU-specific kernels the plugins compile, and the CPU check that picks one at run time.
//
// The x86 kernels (AVX-512, AVX2, popcnt) are compiled with function attributes, never -march
// (which would change Eigen's layout across the plugin boundary), and chosen at run time from
// what the CPU reports. They exist only where STEREOBENCH_X86_SIMD is 1: on x86-64 with GCC or
// Clang, unless STEREOBENCH_NO_SIMD is defined (CMake: -DSTEREOBENCH_SIMD=OFF). Elsewhere (an ARM
// robot computer) and in such a build, only the portable code is compiled; the latter lets x86
// tests run the code the other CPUs run. Every kernel gives the same results as the portable code
// (integer arithmetic, or float operations in the same order): tests/plugins_simd checks it on
// random inputs.
#ifndef STEREOBENCH_PLUGINS_COMMON_SIMD_H_
#define STEREOBENCH_PLUGINS_COMMON_SIMD_H_

#if defined(__x86_64__) && defined(__GNUC__) && !defined(STEREOBENCH_NO_SIMD)
#define STEREOBENCH_X86_SIMD 1
#include <immintrin.h>
#else
#define STEREOBENCH_X86_SIMD 0
#endif

// Whether this CPU has the x86 feature named by the string literal (`"avx2"`, `"avx512f"`, ...):
// __builtin_cpu_supports where the x86 kernels are compiled (that builtin exists on x86 only),
// false elsewhere.
#if STEREOBENCH_X86_SIMD
#define STEREOBENCH_CPU_SUPPORTS(feature) __builtin_cpu_supports(feature)
#else
#define STEREOBENCH_CPU_SUPPORTS(feature) false
#endif

#endif  // STEREOBENCH_PLUGINS_COMMON_SIMD_H_
