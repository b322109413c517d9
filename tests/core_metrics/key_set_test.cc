// KeySet (the run's feature map keeps one point per voxel key) against std::unordered_set: keys
// with many repeats, across several growths of the table, and keys that collide in its slots.
#include "stereobench/host/key_set.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>
#include <unordered_set>

namespace stereobench {
namespace {

TEST(KeySet, InsertsAndFindsAsAStandardSet) {
  std::mt19937_64 gen(3);
  for (int64_t range : {int64_t{50}, int64_t{5000}, std::numeric_limits<int64_t>::max()}) {
    std::uniform_int_distribution<int64_t> key(-range, range);
    KeySet set;
    std::unordered_set<int64_t> reference;
    for (int i = 0; i < 20000; ++i) {
      const int64_t k = key(gen);
      ASSERT_EQ(set.Insert(k), reference.insert(k).second) << "key " << k << ", insert " << i;
      ASSERT_EQ(set.size(), reference.size());
    }
    for (int i = 0; i < 2000; ++i) {
      const int64_t k = key(gen);
      EXPECT_EQ(set.Contains(k), reference.count(k) == 1) << "key " << k;
    }
    for (int64_t k : reference) EXPECT_TRUE(set.Contains(k)) << "key " << k;
  }
}

TEST(KeySet, KeysOfOneSlotStayApart) {
  // Multiples of a large power of two: the low bits are equal, the hash must tell them apart;
  // zero, the extremes and their repeats are ordinary keys.
  KeySet set;
  for (int64_t i = -300; i <= 300; ++i) EXPECT_TRUE(set.Insert(i * (int64_t{1} << 40)));
  EXPECT_TRUE(set.Insert(std::numeric_limits<int64_t>::min() + 1));
  EXPECT_TRUE(set.Insert(std::numeric_limits<int64_t>::max()));
  for (int64_t i = -300; i <= 300; ++i) EXPECT_FALSE(set.Insert(i * (int64_t{1} << 40)));
  EXPECT_FALSE(set.Insert(0));
  EXPECT_FALSE(set.Insert(std::numeric_limits<int64_t>::max()));
  EXPECT_EQ(set.size(), 603u);
  EXPECT_FALSE(set.Contains(1));
  EXPECT_FALSE(KeySet().Contains(0));
}

}  // namespace
}  // namespace stereobench
