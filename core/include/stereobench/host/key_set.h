// KeySet: a set of 64-bit keys for the host's per-frame bookkeeping (the run's feature map keeps
// one point per voxel key), open addressing with linear probing in one array: no allocation per
// key (std::unordered_map allocates a node per insert: a third of a millisecond a frame for the
// 1,500 points of a KITTI frame).
#ifndef STEREOBENCH_HOST_KEY_SET_H_
#define STEREOBENCH_HOST_KEY_SET_H_

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace stereobench {

class KeySet {
 public:
  // True when `key` was not in the set (it is now); false when it was.
  bool Insert(int64_t key) {
    if (2 * (size_ + 1) > keys_.size()) Grow();
    const size_t mask = keys_.size() - 1;
    for (size_t i = Hash(key) & mask;; i = (i + 1) & mask) {
      if (!used_[i]) {
        used_[i] = 1;
        keys_[i] = key;
        ++size_;
        return true;
      }
      if (keys_[i] == key) return false;
    }
  }

  bool Contains(int64_t key) const {
    if (keys_.empty()) return false;
    const size_t mask = keys_.size() - 1;
    for (size_t i = Hash(key) & mask; used_[i]; i = (i + 1) & mask) {
      if (keys_[i] == key) return true;
    }
    return false;
  }

  size_t size() const { return size_; }

 private:
  static size_t Hash(int64_t key) {  // splitmix64's finaliser: neighbouring keys spread out
    uint64_t z = static_cast<uint64_t>(key) + 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return static_cast<size_t>(z ^ (z >> 31));
  }

  // Doubles the table (a power of two, at most half full) and re-inserts every key.
  void Grow() {
    std::vector<int64_t> old_keys = std::move(keys_);
    std::vector<uint8_t> old_used = std::move(used_);
    const size_t capacity = std::max<size_t>(1024, 2 * old_keys.size());
    keys_.assign(capacity, 0);
    used_.assign(capacity, 0);
    size_ = 0;
    for (size_t i = 0; i < old_keys.size(); ++i) {
      if (old_used[i]) Insert(old_keys[i]);
    }
  }

  std::vector<int64_t> keys_;
  std::vector<uint8_t> used_;  // slot i holds keys_[i]
  size_t size_ = 0;
};

}  // namespace stereobench

#endif  // STEREOBENCH_HOST_KEY_SET_H_
