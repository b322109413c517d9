// Descriptor distances shared by the descriptor-matching plugins (row_descriptor, the descriptor
// tracker). Header-only, compiled into each plugin: plugins never link one another.
#ifndef STEREOBENCH_PLUGINS_DESCRIPTOR_DISTANCE_H_
#define STEREOBENCH_PLUGINS_DESCRIPTOR_DISTANCE_H_

#include "plugins/common/simd.h"
#include "stereobench/error.h"
#include "stereobench/types.h"

#include <opencv2/core.hpp>
#include <opencv2/core/hal/hal.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

namespace stereobench {

namespace descriptor_detail {

// Hamming distances of one binary descriptor `a` to `n` descriptors stored back to back from `b`,
// `words` 64-bit words each (at most 8). __builtin_popcountll becomes the CPU's popcount
// instruction where the target has one (aarch64's cnt; on x86 only in HammingWordsPopcnt below),
// otherwise a library call.
__attribute__((always_inline)) inline void HammingWordsBody(const uchar* a, const uchar* b, int n,
                                                            int words, int* out) {
  uint64_t aw[8];
  std::memcpy(aw, a, 8 * static_cast<size_t>(words));
  for (int j = 0; j < n; ++j, b += 8 * words) {
    int count = 0;
    for (int w = 0; w < words; ++w) {
      uint64_t bw;
      std::memcpy(&bw, b + 8 * w, 8);
      count += __builtin_popcountll(aw[w] ^ bw);
    }
    out[j] = count;
  }
}

// The portable version: what every CPU but x86 runs (and x86 in a STEREOBENCH_NO_SIMD build).
inline void HammingWordsPortable(const uchar* a, const uchar* b, int n, int words, int* out) {
  HammingWordsBody(a, b, n, words, out);
}

#if STEREOBENCH_X86_SIMD
// The same with the x86 popcnt instruction. Compiled for popcnt alone (a function attribute, no
// -march): callers check PopcntAvailable() first.
__attribute__((target("popcnt"))) inline void HammingWordsPopcnt(const uchar* a, const uchar* b,
                                                                 int n, int words, int* out) {
  HammingWordsBody(a, b, n, words, out);
}
#endif

// Whether this CPU runs HammingWordsPopcnt (false where it is not compiled).
inline bool PopcntAvailable() {
  static const bool available = STEREOBENCH_CPU_SUPPORTS("popcnt");
  return available;
}

// The same with AVX-512's vector popcount (VPOPCNTQ), eight descriptors a step, for 1, 2, 4 or 8
// words (ORB's 32 bytes are 4, BRISK's 64 bytes 8): the eight descriptors fill `words` 512-bit
// registers, whole descriptors to a register; their word counts are summed by rounds of adding
// even to odd lanes across register pairs, which keeps the descriptors in order and halves the
// registers, until one holds the eight totals. The remainder goes word by word. Compiled for
// those instructions alone (a function attribute, no -march): callers check
// Avx512PopcntAvailable() first. (No _mm512_broadcast or _mm512_reduce: GCC 12 warns about
// their undefined-vector placeholders.)
#if STEREOBENCH_X86_SIMD
__attribute__((target("popcnt,avx512f,avx512vpopcntdq"))) inline void HammingWordsAvx512(
    const uchar* a, const uchar* b, int n, int words, int* out) {
  int j = 0;
  if (words == 1 || words == 2 || words == 4 || words == 8) {
    uint64_t repeated[8];
    for (int k = 0; k < 8; k += words) std::memcpy(repeated + k, a, 8 * static_cast<size_t>(words));
    const __m512i av = _mm512_loadu_si512(repeated);
    const __m512i even = _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14);
    const __m512i odd = _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15);
    const int step_bytes = 64 * words;  // eight descriptors
    for (; j + 8 <= n; j += 8, b += step_bytes) {
      __m512i v[8];
      for (int k = 0; k < words; ++k) {
        v[k] = _mm512_popcnt_epi64(_mm512_xor_si512(av, _mm512_loadu_si512(b + 64 * k)));
      }
      for (int m = words; m > 1; m /= 2) {
        for (int k = 0; k < m / 2; ++k) {
          v[k] = _mm512_add_epi64(_mm512_permutex2var_epi64(v[2 * k], even, v[2 * k + 1]),
                                  _mm512_permutex2var_epi64(v[2 * k], odd, v[2 * k + 1]));
        }
      }
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + j),
                          _mm512_maskz_cvtepi64_epi32(0xFF, v[0]));
    }
  }
  if (j < n) HammingWordsPopcnt(a, b, n - j, words, out + j);
}
#endif

// Whether this CPU runs HammingWordsAvx512 (false where it is not compiled).
inline bool Avx512PopcntAvailable() {
  static const bool available = STEREOBENCH_CPU_SUPPORTS("avx512f") &&
                                STEREOBENCH_CPU_SUPPORTS("avx512vpopcntdq") &&
                                STEREOBENCH_CPU_SUPPORTS("popcnt");
  return available;
}

}  // namespace descriptor_detail

// Distance between rows of two descriptor matrices of one type: Hamming (bits) for binary
// descriptors (CV_8U: ORB, BRISK, AKAZE M-LDB), L2 for float ones (CV_32F: SIFT, KAZE).
class DescriptorDistance {
 public:
  // Checks that `a` and `b` can be compared; `what` names the caller for the message.
  DescriptorDistance(const cv::Mat& a, const cv::Mat& b, const std::string& what) : a_(a), b_(b) {
    if (a.empty() || b.empty()) {
      throw Error(ErrorCode::kInput,
                  what +
                      ": features carry no descriptors; use a detector that declares "
                      "descriptors (orb, akaze, sift, brisk), not fast or shi_tomasi");
    }
    if (a.type() != b.type() || a.cols != b.cols) {
      throw Error(ErrorCode::kInput, what + ": descriptors differ in type or width (" +
                                         std::to_string(a.type()) + "/" + std::to_string(a.cols) +
                                         " vs " + std::to_string(b.type()) + "/" +
                                         std::to_string(b.cols) + "): use one detector");
    }
    if (a.depth() == CV_8U) {
      binary_ = true;
    } else if (a.depth() == CV_32F) {
      binary_ = false;
    } else {
      throw Error(ErrorCode::kInput, what + ": descriptor type " + std::to_string(a.type()) +
                                         " is neither CV_8U (binary) nor CV_32F (float)");
    }
    length_ = a.cols * a.channels();
  }

  bool binary() const { return binary_; }
  // Descriptor length in bits (binary) or floats.
  int length() const { return binary_ ? length_ * 8 : length_; }

  // The largest distance a match may have: `max_hamming_fraction` of the bits for binary
  // descriptors, `max_l2_distance` for float ones; a bound <= 0 means none (infinity).
  float Gate(double max_hamming_fraction, double max_l2_distance) const {
    const double bound = binary_ ? max_hamming_fraction * length() : max_l2_distance;
    return bound > 0 ? static_cast<float>(bound) : std::numeric_limits<float>::infinity();
  }

  // Distance between row `i` of a and row `j` of b; infinity when either row is missing.
  float operator()(int i, int j) const {
    if (i < 0 || j < 0 || i >= a_.rows || j >= b_.rows)
      return std::numeric_limits<float>::infinity();
    if (binary_) {
      return static_cast<float>(cv::hal::normHamming(a_.ptr<uchar>(i), b_.ptr<uchar>(j), length_));
    }
    return std::sqrt(cv::hal::normL2Sqr_(a_.ptr<float>(i), b_.ptr<float>(j), length_));
  }

  // Binary descriptors: the Hamming distances of row `i` of `a_rows` to every row of `b_rows`
  // (both continuous CV_8U matrices of this type, e.g. compacted copies of a and b) into `out`
  // (b_rows.rows ints). For the all-pairs searches: about 4 times faster than one
  // cv::hal::normHamming call per pair (or cv::batchDistance, which makes those calls) for ORB's
  // 32 bytes where the CPU has popcnt (1500 x 1500 distances: 2.9 against 11-13 ms). Without the
  // x86 kernels, the portable word loop; on an x86 CPU without popcnt, OpenCV's norm. All give
  // the same counts.
  static void HammingRow(const cv::Mat& a_rows, int i, const cv::Mat& b_rows, int* out) {
    const int bytes = a_rows.cols * static_cast<int>(a_rows.elemSize());
    const uchar* a = a_rows.ptr<uchar>(i);
    if (bytes % 8 == 0 && bytes <= 64 && b_rows.isContinuous()) {
#if STEREOBENCH_X86_SIMD
      if ((bytes == 8 || bytes == 16 || bytes == 32 || bytes == 64) &&
          descriptor_detail::Avx512PopcntAvailable()) {
        descriptor_detail::HammingWordsAvx512(a, b_rows.ptr<uchar>(0), b_rows.rows, bytes / 8, out);
        return;
      }
      if (descriptor_detail::PopcntAvailable()) {
        descriptor_detail::HammingWordsPopcnt(a, b_rows.ptr<uchar>(0), b_rows.rows, bytes / 8, out);
        return;
      }
#else
      descriptor_detail::HammingWordsPortable(a, b_rows.ptr<uchar>(0), b_rows.rows, bytes / 8, out);
      return;
#endif
    }
    for (int j = 0; j < b_rows.rows; ++j)
      out[j] = cv::hal::normHamming(a, b_rows.ptr<uchar>(j), bytes);
  }

 private:
  const cv::Mat& a_;
  const cv::Mat& b_;
  bool binary_ = true;
  int length_ = 0;
};

}  // namespace stereobench

#endif  // STEREOBENCH_PLUGINS_DESCRIPTOR_DISTANCE_H_
