// One row of the row_descriptor plugin's global search: for left feature `i`'s distances to every
// right feature, the best and second-best distance and the index of the best, and each column's
// best distance so far with the left feature that has it. Header-only so that the test can check
// the AVX-512 versions against the plain ones.
#ifndef STEREOBENCH_PLUGINS_STEREO_ROW_DESCRIPTOR_SCAN_ROW_H_
#define STEREOBENCH_PLUGINS_STEREO_ROW_DESCRIPTOR_SCAN_ROW_H_

#include "plugins/common/simd.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace stereobench {
namespace row_descriptor_detail {

// The running state of a row: *best and *second start at `none`, *best_b at -1. Ties: the best
// is the first of equal distances; a distance equal to the best is also the second best.
template <typename T>
void ScanRow(const T* row, size_t begin, size_t n, int i, T* col_best, int* col_arg, T* best,
             T* second, int* best_b) {
  T b1 = *best, b2 = *second;
  int arg = *best_b;
  for (size_t b = begin; b < n; ++b) {
    const T dist = row[b];
    if (dist < b1) {
      b2 = b1;
      b1 = dist;
      arg = static_cast<int>(b);
    } else if (dist < b2) {
      b2 = dist;
    }
    if (dist < col_best[b]) {
      col_best[b] = dist;
      col_arg[b] = i;
    }
  }
  *best = b1;
  *second = b2;
  *best_b = arg;
}

#if STEREOBENCH_X86_SIMD
// The state of a sixteen-lane scan (ScanRowAvx512, ScanHammingRowAvx512): each lane's best,
// second and first index of the best, and the lanes' column indices.
struct Lanes16 {
  __m512i m1, m2, a1, index;
};

__attribute__((target("avx512f"))) inline void StartLanes(int none, Lanes16* s) {
  s->m1 = s->m2 = _mm512_set1_epi32(none);
  s->a1 = _mm512_set1_epi32(-1);
  s->index = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
}

// One step: the distances d of sixteen columns from col_best/col_arg on (the lanes in `valid`;
// the others must hold `none` in d), for left feature iv. Its indices rise, so a strict "less"
// keeps the first of equal bests.
__attribute__((target("avx512f"))) inline void StepLanes(__m512i d, __mmask16 valid, __m512i iv,
                                                         int* col_best, int* col_arg, Lanes16* s) {
  const __mmask16 lt1 = _mm512_cmplt_epi32_mask(d, s->m1);
  // (The masked min with m2 as its source: GCC 12 warns about _mm512_min_epi32's undefined
  // placeholder vector.)
  s->m2 = _mm512_mask_blend_epi32(lt1, _mm512_mask_min_epi32(s->m2, 0xFFFF, s->m2, d), s->m1);
  s->m1 = _mm512_mask_blend_epi32(lt1, s->m1, d);
  s->a1 = _mm512_mask_blend_epi32(lt1, s->a1, s->index);
  s->index = _mm512_add_epi32(s->index, _mm512_set1_epi32(16));
  const __m512i c = _mm512_maskz_loadu_epi32(valid, col_best);
  const __mmask16 lt_col = _mm512_mask_cmplt_epi32_mask(valid, d, c);
  _mm512_mask_storeu_epi32(col_best, lt_col, d);
  _mm512_mask_storeu_epi32(col_arg, lt_col, iv);
}

// The lanes merged into the row's best (of equal bests the lowest index), its second (the
// smallest of every lane's second and the other lanes' bests) and the index of the best; left
// as they are when no lane saw a column.
__attribute__((target("avx512f"))) inline void MergeLanes(const Lanes16& lanes, int none, int* best,
                                                          int* second, int* best_b) {
  alignas(64) int l1[16], l2[16], la[16];
  _mm512_store_si512(l1, lanes.m1);
  _mm512_store_si512(l2, lanes.m2);
  _mm512_store_si512(la, lanes.a1);
  int lane = -1;
  for (int k = 0; k < 16; ++k) {
    if (la[k] >= 0 && (lane < 0 || l1[k] < l1[lane] || (l1[k] == l1[lane] && la[k] < la[lane])))
      lane = k;
  }
  if (lane < 0) return;
  int s = none;
  for (int k = 0; k < 16; ++k) {
    s = std::min(s, l2[k]);
    if (k != lane) s = std::min(s, l1[k]);
  }
  *best = l1[lane];
  *second = s;
  *best_b = la[lane];
}

// The same for int distances, sixteen at a time with AVX-512F: each lane keeps its own best,
// second and first index of the best (its indices rise, so a strict "less" keeps the first),
// the lanes are merged (the best of all, of equal bests the lowest index; the second is the
// smallest of every lane's second and the other lanes' bests), and the rest of the row goes
// through ScanRow. Compiled for AVX-512F alone (a function attribute): callers check
// Avx512Available() first.
__attribute__((target("avx512f"))) inline void ScanRowAvx512(const int* row, size_t n, int i,
                                                             int none, int* col_best, int* col_arg,
                                                             int* best, int* second, int* best_b) {
  *best = *second = none;
  *best_b = -1;
  const size_t vec_n = n - n % 16;
  if (vec_n > 0) {
    Lanes16 lanes;
    StartLanes(none, &lanes);
    const __m512i iv = _mm512_set1_epi32(i);
    for (size_t b = 0; b < vec_n; b += 16) {
      StepLanes(_mm512_loadu_si512(row + b), 0xFFFF, iv, col_best + b, col_arg + b, &lanes);
    }
    MergeLanes(lanes, none, best, second, best_b);
  }
  ScanRow(row, vec_n, n, i, col_best, col_arg, best, second, best_b);
}
#endif  // STEREOBENCH_X86_SIMD

// Binary descriptors of `dwords` 32-bit words for ScanHammingRowAvx512: n descriptors (rows of
// `row_stride` bytes from `rows`) regrouped in blocks of sixteen, word-major: block k holds word
// 0 of descriptors 16k..16k+15 side by side, then word 1, and so on, so that one 512-bit load
// gives one word of sixteen descriptors. The last block's missing descriptors are zeros.
// (`Vector`: a std::vector of uint32_t with any allocator.)
template <typename Vector>
void TransposeDescriptors(const unsigned char* rows, size_t row_stride, size_t n, int dwords,
                          Vector* out) {
  const size_t blocks = (n + 15) / 16;
  out->assign(blocks * static_cast<size_t>(dwords) * 16, 0);
  for (size_t j = 0; j < n; ++j) {
    const unsigned char* r = rows + j * row_stride;
    uint32_t* dst = out->data() + (j / 16) * static_cast<size_t>(dwords) * 16 + j % 16;
    for (int w = 0; w < dwords; ++w) std::memcpy(dst + 16 * w, r + 4 * w, 4);
  }
}

#if STEREOBENCH_X86_SIMD
// ScanIntRow of the Hamming distances of descriptor `a` (kDwords 32-bit words) to the n
// descriptors of `transposed` (TransposeDescriptors), computed sixteen at a time as they are
// scanned (AVX-512 VPOPCNTD: no row of distances is stored): the same best, second, index of the
// best and column updates as HammingRow then ScanIntRow give. Lanes past n take `none` and update
// no column. Compiled for those instructions alone (a function attribute): callers check
// descriptor_detail::Avx512PopcntAvailable() first (descriptor_distance.h).
template <int kDwords>
__attribute__((target("avx512f,avx512vpopcntdq"))) inline void ScanHammingRowAvx512(
    const unsigned char* a, const uint32_t* transposed, size_t n, int i, int none, int* col_best,
    int* col_arg, int* best, int* second, int* best_b) {
  *best = *second = none;
  *best_b = -1;
  __m512i aw[kDwords];
#pragma GCC unroll 16
  for (int w = 0; w < kDwords; ++w) {
    int32_t word;
    std::memcpy(&word, a + 4 * w, 4);
    aw[w] = _mm512_set1_epi32(word);
  }
  const __m512i none_v = _mm512_set1_epi32(none), iv = _mm512_set1_epi32(i);
  Lanes16 lanes;
  StartLanes(none, &lanes);
  for (size_t b = 0; b < n; b += 16, transposed += 16 * kDwords) {
    __m512i d = _mm512_popcnt_epi32(_mm512_xor_si512(aw[0], _mm512_loadu_si512(transposed)));
#pragma GCC unroll 16
    for (int w = 1; w < kDwords; ++w) {
      d = _mm512_add_epi32(
          d, _mm512_popcnt_epi32(_mm512_xor_si512(aw[w], _mm512_loadu_si512(transposed + 16 * w))));
    }
    const __mmask16 valid =
        n - b >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << (n - b)) - 1);
    StepLanes(_mm512_mask_blend_epi32(valid, none_v, d), valid, iv, col_best + b, col_arg + b,
              &lanes);
  }
  MergeLanes(lanes, none, best, second, best_b);
}
#endif  // STEREOBENCH_X86_SIMD

// The same computed one descriptor at a time, in plain code: the distance of each, then
// ScanRow's update.
template <int kDwords>
void ScanHammingRowPortable(const unsigned char* a, const uint32_t* transposed, size_t n, int i,
                            int none, int* col_best, int* col_arg, int* best, int* second,
                            int* best_b) {
  uint32_t aw[kDwords];
  std::memcpy(aw, a, 4 * kDwords);
  int b1 = none, b2 = none, arg = -1;
  for (size_t b = 0; b < n; ++b) {
    const uint32_t* words = transposed + (b / 16) * 16 * kDwords + b % 16;
    int dist = 0;
    for (int w = 0; w < kDwords; ++w) dist += __builtin_popcount(aw[w] ^ words[16 * w]);
    if (dist < b1) {
      b2 = b1;
      b1 = dist;
      arg = static_cast<int>(b);
    } else if (dist < b2) {
      b2 = dist;
    }
    if (dist < col_best[b]) {
      col_best[b] = dist;
      col_arg[b] = i;
    }
  }
  *best = b1;
  *second = b2;
  *best_b = arg;
}

// Whether this CPU runs ScanRowAvx512 (false where it is not compiled).
inline bool Avx512Available() {
  static const bool available = STEREOBENCH_CPU_SUPPORTS("avx512f");
  return available;
}

// A whole row of int distances, with the scan this CPU runs fastest (the same results).
inline void ScanIntRow(const int* row, size_t n, int i, int none, int* col_best, int* col_arg,
                       int* best, int* second, int* best_b) {
#if STEREOBENCH_X86_SIMD
  if (Avx512Available()) {
    ScanRowAvx512(row, n, i, none, col_best, col_arg, best, second, best_b);
    return;
  }
#endif
  *best = *second = none;
  *best_b = -1;
  ScanRow(row, 0, n, i, col_best, col_arg, best, second, best_b);
}

// The fused Hamming scan with the fastest version this CPU runs (the same results): the
// row_descriptor plugin takes it where the CPU has AVX-512 VPOPCNTD
// (descriptor_detail::Avx512PopcntAvailable()), otherwise HammingRow then ScanIntRow.
template <int kDwords>
void ScanHammingRow(const unsigned char* a, const uint32_t* transposed, size_t n, int i, int none,
                    int* col_best, int* col_arg, int* best, int* second, int* best_b) {
#if STEREOBENCH_X86_SIMD
  static const bool avx512 =
      STEREOBENCH_CPU_SUPPORTS("avx512f") && STEREOBENCH_CPU_SUPPORTS("avx512vpopcntdq");
  if (avx512) {
    ScanHammingRowAvx512<kDwords>(a, transposed, n, i, none, col_best, col_arg, best, second,
                                  best_b);
    return;
  }
#endif
  ScanHammingRowPortable<kDwords>(a, transposed, n, i, none, col_best, col_arg, best, second,
                                  best_b);
}

}  // namespace row_descriptor_detail
}  // namespace stereobench

#endif  // STEREOBENCH_PLUGINS_STEREO_ROW_DESCRIPTOR_SCAN_ROW_H_
