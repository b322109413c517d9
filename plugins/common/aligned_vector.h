// AlignedVector<T>: a std::vector whose storage starts on a 64-byte boundary (a cache line, and
// the width of an AVX-512 register), for the plugins' scratch arrays that vector loops read and
// write whole registers at a time. With malloc's 16-byte alignment, three of four 64-byte
// accesses straddle two cache lines; which ones depended on where the heap happened to put the
// array (block_matching's SAD accumulators: 1.5 against 0.9 ms a KITTI frame, changed by
// loading another plugin).
//
// Header-only, compiled into each plugin separately: plugins never link one another.
#ifndef STEREOBENCH_PLUGINS_COMMON_ALIGNED_VECTOR_H_
#define STEREOBENCH_PLUGINS_COMMON_ALIGNED_VECTOR_H_

#include <cstddef>
#include <new>
#include <vector>

namespace stereobench {

template <typename T>
struct CacheLineAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlignment{64};

  CacheLineAllocator() = default;
  template <typename U>
  CacheLineAllocator(const CacheLineAllocator<U>& /*other*/) {}

  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlignment)); }
  void deallocate(T* p, std::size_t /*n*/) { ::operator delete(p, kAlignment); }

  template <typename U>
  bool operator==(const CacheLineAllocator<U>& /*other*/) const {
    return true;
  }
  template <typename U>
  bool operator!=(const CacheLineAllocator<U>& /*other*/) const {
    return false;
  }
};

template <typename T>
using AlignedVector = std::vector<T, CacheLineAllocator<T>>;

}  // namespace stereobench

#endif  // STEREOBENCH_PLUGINS_COMMON_ALIGNED_VECTOR_H_
