// The plugins' SIMD kernels (plugins/common/simd.h) against their portable code on random inputs:
// every version this build compiles and this CPU runs, and the function a plugin calls (which
// picks one at run time), give the same answers as the portable code, and that code the plain
// arithmetic's. Built twice (CMakeLists.txt): as the plugins are, and with STEREOBENCH_NO_SIMD,
// where only the portable code exists (what a non-x86 CPU runs) and the plugins' functions must
// take it.
#include "plugins/common/descriptor_distance.h"
#include "plugins/common/simd.h"
#include "plugins/estimators/icp_map/point_tree.h"
#include "plugins/stereo/block_matching/sad_costs.h"
#include "plugins/stereo/row_descriptor/scan_row.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace stereobench {
namespace {

// The versions a test compared, printed so that the log says what ran on this CPU.
void PrintVersions(const std::string& what, const std::vector<std::string>& versions) {
  std::string list;
  for (const std::string& v : versions) list += (list.empty() ? "" : ", ") + v;
  std::cout << what << ": compared " << list << "\n";
}

// The build compiles the x86 kernels exactly where simd.h says: on x86-64 unless
// STEREOBENCH_NO_SIMD; without them, no CPU check claims a kernel and every dispatch takes the
// portable code.
TEST(Simd, KernelsCompiledWhereTheBuildSays) {
#if defined(STEREOBENCH_NO_SIMD) || !defined(__x86_64__)
  EXPECT_EQ(STEREOBENCH_X86_SIMD, 0);
  EXPECT_FALSE(descriptor_detail::PopcntAvailable());
  EXPECT_FALSE(descriptor_detail::Avx512PopcntAvailable());
  EXPECT_FALSE(row_descriptor_detail::Avx512Available());
  EXPECT_FALSE(icp_detail::LeafScanAvx512Available());
  EXPECT_EQ(block_matching_detail::SadLevel(), 0);
#else
  EXPECT_EQ(STEREOBENCH_X86_SIMD, 1);
  // What this CPU runs, for the log (the tests below compare each of them).
  std::cout << "popcnt " << descriptor_detail::PopcntAvailable() << ", AVX-512 VPOPCNTDQ "
            << descriptor_detail::Avx512PopcntAvailable() << ", AVX-512F "
            << row_descriptor_detail::Avx512Available() << ", SAD level "
            << block_matching_detail::SadLevel() << "\n";
#endif
}

TEST(DescriptorDistance, HammingRowEqualsOpenCvsHammingNorm) {
  // 32 bytes (ORB), 64 (BRISK) and 16 take the vector kernel where the CPU has AVX-512 VPOPCNTQ,
  // 24 the popcnt one (the portable word loop without the x86 kernels), 61 bytes (AKAZE's M-LDB)
  // and a non-continuous block of rows the per-pair fallback.
  cv::RNG rng(3);
  for (int bytes : {32, 64, 16, 24, 61}) {
    cv::Mat a(5, bytes, CV_8U), b(300, bytes, CV_8U);
    rng.fill(a, cv::RNG::UNIFORM, 0, 256);
    rng.fill(b, cv::RNG::UNIFORM, 0, 256);
    b.row(7).copyTo(a.row(2));  // distance 0
    cv::Mat wide(300, bytes + 8, CV_8U, cv::Scalar(0));
    b.copyTo(wide.colRange(0, bytes));
    for (const cv::Mat& rows : {b, wide.colRange(0, bytes)}) {
      std::vector<int> out(rows.rows, -1);
      for (int i = 0; i < a.rows; ++i) {
        DescriptorDistance::HammingRow(a, i, rows, out.data());
        for (int j = 0; j < rows.rows; ++j) {
          ASSERT_EQ(out[j], static_cast<int>(cv::norm(a.row(i), b.row(j), cv::NORM_HAMMING)))
              << bytes << " bytes, row " << i << " vs " << j;
        }
      }
      DescriptorDistance::HammingRow(a, 2, rows, out.data());
      EXPECT_EQ(out[7], 0);
    }
  }
}

using HammingKernel = std::function<void(const uchar*, const uchar*, int, int, int*)>;

// Each kernel behind HammingRow on its own (the portable one, and those this CPU runs), for
// every width it takes and row counts around its step of eight, so that a CPU without AVX-512
// does not leave that path untested where it runs, and the remainder handling is covered.
TEST(DescriptorDistance, EveryHammingKernelEqualsOpenCvsHammingNorm) {
  std::vector<std::pair<std::string, HammingKernel>> kernels = {
      {"portable", descriptor_detail::HammingWordsPortable}};
#if STEREOBENCH_X86_SIMD
  if (descriptor_detail::PopcntAvailable()) {
    kernels.emplace_back("popcnt", descriptor_detail::HammingWordsPopcnt);
  }
  if (descriptor_detail::Avx512PopcntAvailable()) {
    kernels.emplace_back("avx512", descriptor_detail::HammingWordsAvx512);
  }
#endif
  cv::RNG rng(5);
  for (int words = 1; words <= 8; ++words) {
    const int bytes = 8 * words;
    cv::Mat a(1, bytes, CV_8U), b(27, bytes, CV_8U);
    rng.fill(a, cv::RNG::UNIFORM, 0, 256);
    rng.fill(b, cv::RNG::UNIFORM, 0, 256);
    b.row(9).setTo(cv::Scalar(255));
    a.copyTo(b.row(20));
    for (int n : {0, 1, 7, 8, 9, 16, 17, 27}) {
      for (const auto& [name, kernel] : kernels) {
        std::vector<int> out(n + 1, -1);
        kernel(a.data, b.data, n, words, out.data());
        for (int j = 0; j < n; ++j) {
          const int expected = static_cast<int>(cv::norm(a, b.row(j), cv::NORM_HAMMING));
          ASSERT_EQ(out[j], expected)
              << name << ", " << words << " words, n " << n << ", row " << j;
        }
        EXPECT_EQ(out[n], -1) << name << " wrote past n";
      }
    }
  }
  std::vector<std::string> names;
  for (const auto& k : kernels) names.push_back(k.first);
  PrintVersions("Hamming kernels", names);
}

using IntRowScan = std::function<void(const int*, size_t, int, int, int*, int*, int*, int*, int*)>;

// The scans of a row of the global search (the plain ScanRow; AVX-512 where this CPU runs it;
// ScanIntRow, which picks one) against the plain one: rows of every length around the vector
// step of sixteen, few distinct distances (many ties: the best must be the first of equal ones,
// the second equal to the best), columns updated over several rows.
TEST(RowDescriptor, VectorRowScanEqualsThePlainOne) {
  using row_descriptor_detail::ScanRow;
  std::vector<std::pair<std::string, IntRowScan>> scans = {
      {"ScanIntRow", row_descriptor_detail::ScanIntRow}};
#if STEREOBENCH_X86_SIMD
  if (row_descriptor_detail::Avx512Available()) {
    scans.emplace_back("avx512", row_descriptor_detail::ScanRowAvx512);
  }
#endif
  constexpr int kNone = std::numeric_limits<int>::max();
  std::mt19937 gen(6);
  for (int spread : {3, 256}) {
    std::uniform_int_distribution<int> dist(0, spread);
    for (size_t n : {0, 1, 15, 16, 17, 31, 32, 33, 100, 1500}) {
      for (const auto& [name, scan] : scans) {
        std::vector<int> col_best_a(n, kNone), col_best_b(n, kNone), col_arg_a(n, -1),
            col_arg_b(n, -1);
        for (int i = 0; i < 6; ++i) {
          std::vector<int> row(n);
          for (int& d : row) d = dist(gen);
          int best_a = kNone, second_a = kNone, arg_a = -1, best_b = 0, second_b = 0, arg_b = 0;
          ScanRow(row.data(), 0, n, i, col_best_a.data(), col_arg_a.data(), &best_a, &second_a,
                  &arg_a);
          scan(row.data(), n, i, kNone, col_best_b.data(), col_arg_b.data(), &best_b, &second_b,
               &arg_b);
          const std::string where = name + ", n " + std::to_string(n) + " row " + std::to_string(i);
          ASSERT_EQ(best_b, best_a) << where;
          ASSERT_EQ(second_b, second_a) << where;
          ASSERT_EQ(arg_b, arg_a) << where;
          ASSERT_EQ(col_best_b, col_best_a) << where;
          ASSERT_EQ(col_arg_b, col_arg_a) << where;
        }
      }
    }
  }
  std::vector<std::string> names;
  for (const auto& s : scans) names.push_back(s.first);
  PrintVersions("int row scans", names);
}

using FusedScan = std::function<void(const unsigned char*, const uint32_t*, size_t, int, int, int*,
                                     int*, int*, int*, int*)>;

// The fused Hamming scans (distances computed from the word-major copy of the right descriptors
// while they are scanned: the portable one, AVX-512 where this CPU runs it, and ScanHammingRow,
// which picks one) against OpenCV's Hamming norm and the plain scan, for ORB's 32 and BRISK's 64
// bytes: right sets of every size around the step of sixteen, descriptors that differ in a few
// bits only (many equal distances: the best must be the first of them, the second equal to it),
// columns updated over several left rows.
TEST(RowDescriptor, FusedHammingScanEqualsDistancesThenScan) {
  using row_descriptor_detail::ScanRow;
  std::vector<std::pair<std::string, std::pair<FusedScan, FusedScan>>> scans = {
      {"portable",
       {row_descriptor_detail::ScanHammingRowPortable<8>,
        row_descriptor_detail::ScanHammingRowPortable<16>}},
      {"ScanHammingRow",
       {row_descriptor_detail::ScanHammingRow<8>, row_descriptor_detail::ScanHammingRow<16>}}};
#if STEREOBENCH_X86_SIMD
  if (descriptor_detail::Avx512PopcntAvailable()) {
    scans.push_back({"avx512",
                     {row_descriptor_detail::ScanHammingRowAvx512<8>,
                      row_descriptor_detail::ScanHammingRowAvx512<16>}});
  }
#endif
  constexpr int kNone = std::numeric_limits<int>::max();
  std::mt19937 gen(11);
  for (int bytes : {32, 64}) {
    for (int varying_bytes : {1, bytes}) {  // ties, then the full range of distances
      for (size_t n : {0, 1, 15, 16, 17, 31, 32, 33, 100, 1500}) {
        cv::Mat left(7, bytes, CV_8U, cv::Scalar(0)),
            right(static_cast<int>(n), bytes, CV_8U, cv::Scalar(0));
        std::uniform_int_distribution<int> byte(0, 255);
        for (cv::Mat* m : {&left, &right}) {
          for (int r = 0; r < m->rows; ++r) {
            for (int c = 0; c < varying_bytes; ++c) m->at<uchar>(r, c) = byte(gen);
          }
        }
        std::vector<uint32_t> words;
        row_descriptor_detail::TransposeDescriptors(right.data, right.step[0], n, bytes / 4,
                                                    &words);
        for (const auto& [name, scan_pair] : scans) {
          const FusedScan& scan = bytes == 32 ? scan_pair.first : scan_pair.second;
          std::vector<int> col_best_a(n, kNone), col_best_b(n, kNone), col_arg_a(n, -1),
              col_arg_b(n, -1), row(n);
          for (int i = 0; i < left.rows; ++i) {
            for (size_t j = 0; j < n; ++j) {
              row[j] = static_cast<int>(
                  cv::norm(left.row(i), right.row(static_cast<int>(j)), cv::NORM_HAMMING));
            }
            int best_a = kNone, second_a = kNone, arg_a = -1, best_b = 0, second_b = 0, arg_b = 0;
            ScanRow(row.data(), 0, n, i, col_best_a.data(), col_arg_a.data(), &best_a, &second_a,
                    &arg_a);
            scan(left.ptr<uchar>(i), words.data(), n, i, kNone, col_best_b.data(), col_arg_b.data(),
                 &best_b, &second_b, &arg_b);
            const std::string where = name + ", " + std::to_string(bytes) + " bytes, " +
                                      std::to_string(varying_bytes) + " varying, n " +
                                      std::to_string(n) + ", row " + std::to_string(i);
            ASSERT_EQ(best_b, best_a) << where;
            ASSERT_EQ(second_b, second_a) << where;
            ASSERT_EQ(arg_b, arg_a) << where;
            ASSERT_EQ(col_best_b, col_best_a) << where;
            ASSERT_EQ(col_arg_b, col_arg_a) << where;
          }
        }
      }
    }
  }
  std::vector<std::string> names;
  for (const auto& s : scans) names.push_back(s.first);
  PrintVersions("fused Hamming scans", names);
}

using SadKernel =
    std::function<void(const uint8_t*, size_t, const uint8_t*, size_t, int, int, uint16_t*)>;

// The SAD kernel's versions (the portable loop; AVX2 and AVX-512BW where this CPU runs them;
// SadCosts16, which picks one) against plain arithmetic: every window size it takes, candidate
// counts around the vector widths, rows of other strides, saturated grey values.
TEST(BlockMatching, EverySadKernelVersionGivesTheSameCosts) {
  namespace bm = block_matching_detail;
  std::vector<std::pair<std::string, SadKernel>> kernels = {{"portable", bm::SadCosts16Body},
                                                            {"SadCosts16", bm::SadCosts16}};
#if STEREOBENCH_X86_SIMD
  if (bm::SadLevel() >= 1) kernels.emplace_back("avx2", bm::SadCosts16Avx2);
  if (bm::SadLevel() >= 2) kernels.emplace_back("avx512", bm::SadCosts16Avx512);
#endif
  std::mt19937 gen(10);
  std::uniform_int_distribution<int> grey(0, 255);
  const int cols = 300, rows = 20;
  std::vector<uint8_t> tmpl(cols * rows), search((cols + 7) * rows);
  for (auto& v : tmpl) v = static_cast<uint8_t>(grey(gen));
  for (auto& v : search) v = static_cast<uint8_t>(grey(gen) < 20 ? 255 : grey(gen));
  for (int window = 1; window <= 15; window += 2) {
    for (int n : {1, 7, 8, 15, 16, 17, 31, 32, 33, 63, 64, 65, 129, 200}) {
      std::vector<uint16_t> expected(n);
      for (int k = 0; k < n; ++k) {
        int sum = 0;
        for (int dy = 0; dy < window; ++dy) {
          for (int dx = 0; dx < window; ++dx) {
            sum += std::abs(tmpl[dy * cols + 40 + dx] - search[dy * (cols + 7) + k + dx]);
          }
        }
        expected[k] = static_cast<uint16_t>(sum);
      }
      for (const auto& [name, kernel] : kernels) {
        std::vector<uint16_t> out(n + 1, 7);
        kernel(&tmpl[40], cols, search.data(), cols + 7, window, n, out.data());
        for (int k = 0; k < n; ++k) {
          ASSERT_EQ(out[k], expected[k])
              << name << ", window " << window << " n " << n << " k " << k;
        }
        EXPECT_EQ(out[n], 7) << name << " wrote past n";
      }
    }
  }
  std::vector<std::string> names;
  for (const auto& k : kernels) names.push_back(k.first);
  PrintVersions("SAD kernels", names);
}

// The ICP's k-d tree with its leaves scanned sixteen points at a time (where this CPU has
// AVX-512F) and one at a time: the same nearest point and the same float squared distance, the
// same points within a radius, for random clouds around the leaf size and vector step, repeated
// points and bounds down to a point's own distance (inclusive). (icp_map_test.cc checks both
// against brute force too.)
TEST(PointTree, VectorLeafScanEqualsThePlainOne) {
  using icp_detail::PointTree;
  using icp_detail::SquaredDistance;
  std::mt19937 gen(12);
  std::uniform_real_distribution<float> u(-3, 3);
  for (int n : {1, 15, 16, 17, 32, 33, 500, 3000}) {
    std::vector<float> xyz(3 * n);
    for (float& v : xyz) v = u(gen);
    for (int i = 5; i < n; i += 9) std::copy(&xyz[3 * (i / 3)], &xyz[3 * (i / 3)] + 3, &xyz[3 * i]);
    PointTree plain, wide;
    plain.UseVectorLeafScan(false);
    wide.UseVectorLeafScan(true);
    plain.Build(xyz.data(), n);
    wide.Build(xyz.data(), n);
    for (int k = 0; k < 200; ++k) {
      float q[3] = {u(gen), u(gen), u(gen)};
      if (k % 4 == 0) std::copy(&xyz[3 * (k % n)], &xyz[3 * (k % n)] + 3, q);
      for (float bound : {std::numeric_limits<float>::infinity(), 0.3f, 0.01f,
                          SquaredDistance(q, &xyz[3 * ((k + 1) % n)])}) {
        float sq_plain = -1, sq_vector = -2;
        const int a = plain.Nearest(q, bound, &sq_plain);
        const int b = wide.Nearest(q, bound, &sq_vector);
        ASSERT_EQ(b, a) << "n " << n << " query " << k << " bound " << bound;
        if (a >= 0) {
          ASSERT_EQ(sq_vector, sq_plain) << "n " << n << " query " << k;
        }
        std::vector<int> within_plain, within_vector;
        plain.Within(q, bound, &within_plain);
        wide.Within(q, bound, &within_vector);
        std::sort(within_plain.begin(), within_plain.end());
        std::sort(within_vector.begin(), within_vector.end());
        ASSERT_EQ(within_vector, within_plain) << "n " << n << " query " << k << " bound " << bound;
      }
    }
  }
  PrintVersions("point tree leaf scans",
                icp_detail::LeafScanAvx512Available()
                    ? std::vector<std::string>{"plain", "avx512"}
                    : std::vector<std::string>{"plain (no vector scan in this build or CPU)"});
}

}  // namespace
}  // namespace stereobench
