// The block_matching plugin's SAD kernel, header-only so that the test can run each compiled
// version against the others.
#ifndef STEREOBENCH_PLUGINS_STEREO_BLOCK_MATCHING_SAD_COSTS_H_
#define STEREOBENCH_PLUGINS_STEREO_BLOCK_MATCHING_SAD_COSTS_H_

#include "plugins/common/simd.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace stereobench {
namespace block_matching_detail {

// SAD of the window x window block at `tmpl` (its top-left pixel; rows `tmpl_step` bytes apart)
// against the blocks at search + k, k in [0, n) (top-left pixels; rows `search_step` apart), into
// acc[k], 16-bit: window^2 * 255 fits up to window = 15. The ternary |t - v| on uint8 compiles to
// saturating subtractions (psubusb/por); __restrict drops the per-loop aliasing checks. Together
// 3.5x faster than std::max/std::min, which GCC widens to 32 bits.
__attribute__((always_inline)) inline void SadCosts16Body(const uint8_t* tmpl, size_t tmpl_step,
                                                          const uint8_t* search, size_t search_step,
                                                          int window, int n,
                                                          uint16_t* __restrict acc) {
  std::fill(acc, acc + n, 0);
  for (int dy = 0; dy < window; ++dy) {
    const uint8_t* trow = tmpl + dy * tmpl_step;
    const uint8_t* srow = search + dy * search_step;
    for (int dx = 0; dx < window; ++dx) {
      const uint8_t t = trow[dx];
      const uint8_t* __restrict s = srow + dx;
      for (int k = 0; k < n; ++k) {
        const uint8_t v = s[k];
        const uint8_t d = t > v ? t - v : v - t;
        acc[k] = static_cast<uint16_t>(acc[k] + d);
      }
    }
  }
}

// Versions for AVX-512BW (with VL), AVX2 and the x86-64 baseline (function attributes, the CPU
// picked at run time; no -march; compiled where STEREOBENCH_X86_SIMD, plugins/common/simd.h):
// integer arithmetic, so every version gives the same costs. AVX2 and the baseline compile the loop
// above (16 or 8 candidates a step). The AVX-512 version keeps the sums in registers: 128
// candidates a pass, four registers of 32 16-bit sums, over the whole window (the loop above reads
// and writes every sum once per window pixel); masked loads and stores at the end of the range, so
// nothing is read or written past it.
#if STEREOBENCH_X86_SIMD
__attribute__((target("avx512bw,avx512vl"))) inline __m512i AbsDiff16(const uint8_t* s, __mmask32 m,
                                                                      __m512i t) {
  const __m512i v = _mm512_cvtepu8_epi16(_mm256_maskz_loadu_epi8(m, s));
  return _mm512_abs_epi16(_mm512_sub_epi16(v, t));
}

__attribute__((target("avx512bw,avx512vl"))) inline void SadCosts16Avx512(
    const uint8_t* tmpl, size_t tmpl_step, const uint8_t* search, size_t search_step, int window,
    int n, uint16_t* acc) {
  auto lanes = [](int left) {
    return left >= 32 ? ~__mmask32{0} : left <= 0 ? __mmask32{0} : (__mmask32{1} << left) - 1;
  };
  for (int k0 = 0; k0 < n; k0 += 128) {
    const __mmask32 m0 = lanes(n - k0), m1 = lanes(n - k0 - 32), m2 = lanes(n - k0 - 64),
                    m3 = lanes(n - k0 - 96);
    __m512i a0 = _mm512_setzero_si512(), a1 = a0, a2 = a0, a3 = a0;
    for (int dy = 0; dy < window; ++dy) {
      const uint8_t* trow = tmpl + dy * tmpl_step;
      const uint8_t* srow = search + dy * search_step + k0;
      for (int dx = 0; dx < window; ++dx) {
        const __m512i t = _mm512_set1_epi16(trow[dx]);
        const uint8_t* s = srow + dx;
        a0 = _mm512_add_epi16(a0, AbsDiff16(s, m0, t));
        if (m1) a1 = _mm512_add_epi16(a1, AbsDiff16(s + 32, m1, t));
        if (m2) a2 = _mm512_add_epi16(a2, AbsDiff16(s + 64, m2, t));
        if (m3) a3 = _mm512_add_epi16(a3, AbsDiff16(s + 96, m3, t));
      }
    }
    _mm512_mask_storeu_epi16(acc + k0, m0, a0);
    _mm512_mask_storeu_epi16(acc + k0 + 32, m1, a1);
    _mm512_mask_storeu_epi16(acc + k0 + 64, m2, a2);
    _mm512_mask_storeu_epi16(acc + k0 + 96, m3, a3);
  }
}
__attribute__((target("avx2"))) inline void SadCosts16Avx2(const uint8_t* tmpl, size_t tmpl_step,
                                                           const uint8_t* search,
                                                           size_t search_step, int window, int n,
                                                           uint16_t* acc) {
  SadCosts16Body(tmpl, tmpl_step, search, search_step, window, n, acc);
}
#endif

// The widest of the versions above this CPU runs: 2 AVX-512BW and VL, 1 AVX2, 0 the baseline.
inline int SadLevel() {
#if STEREOBENCH_X86_SIMD
  if (__builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl")) return 2;
  if (__builtin_cpu_supports("avx2")) return 1;
#endif
  return 0;
}

inline void SadCosts16(const uint8_t* tmpl, size_t tmpl_step, const uint8_t* search,
                       size_t search_step, int window, int n, uint16_t* acc) {
#if STEREOBENCH_X86_SIMD
  static const int level = SadLevel();
  if (level == 2) return SadCosts16Avx512(tmpl, tmpl_step, search, search_step, window, n, acc);
  if (level == 1) return SadCosts16Avx2(tmpl, tmpl_step, search, search_step, window, n, acc);
#endif
  SadCosts16Body(tmpl, tmpl_step, search, search_step, window, n, acc);
}

}  // namespace block_matching_detail
}  // namespace stereobench

#endif  // STEREOBENCH_PLUGINS_STEREO_BLOCK_MATCHING_SAD_COSTS_H_
