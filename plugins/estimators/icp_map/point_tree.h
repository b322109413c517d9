// Exact nearest neighbours in a fixed set of 3-D points, within a bound: a k-d tree for the ICP
// loop of the icp_map plugin, and MovingNearest, which answers the same queries for points that
// move a little at a time from short lists of candidates.
//
// Each query carries an upper bound on the squared distance it cares about (the ICP's
// correspondence distance): the search never descends into a cell farther than the bound, or than
// the best point found so far. FLANN's k-d tree (what pcl::KdTreeFLANN wraps) cannot take a bound
// per query in a batch, allocates a vector per query and calls its result set virtually; this does
// neither. The answer is the nearest point, as FLANN's is; of equally near points the lowest
// index (FLANN: whichever its traversal meets first).
//
// Header-only, no PCL: the unit test checks it against brute force.
#ifndef STEREOBENCH_PLUGINS_ESTIMATORS_ICP_MAP_POINT_TREE_H_
#define STEREOBENCH_PLUGINS_ESTIMATORS_ICP_MAP_POINT_TREE_H_

#include "plugins/common/simd.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace stereobench {
namespace icp_detail {

// The squared distance of two packed points, summed x, y, z in that order (as FLANN's L2_Simple).
inline float SquaredDistance(const float* a, const float* b) {
  const float dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

// Whether a point `id` at squared distance d beats the best so far (best_sq, best_index; -1 while
// none, best_sq then the bound): nearer, or as near (within the bound, inclusive) with a lower
// index. Every scan below decides with it.
inline bool Nearer(float d, int id, float best_sq, int best_index) {
  return d < best_sq || (d == best_sq && (best_index < 0 || id < best_index));
}

// The leaf scans of PointTree with AVX-512F, sixteen points a step from coordinates stored per
// axis: their squared distances are computed as SquaredDistance computes them (difference,
// products, then the sum in the same order, each rounded to float: the _round_ forms, which the
// compiler does not fuse into an FMA), so they are the same floats; only the points within the
// bound are then looked at one by one, in order. Compiled for AVX-512F alone (a function
// attribute, no -march): callers check LeafScanAvx512Available() first.
#if STEREOBENCH_X86_SIMD
__attribute__((target("avx512f"))) inline __m512 SquaredDistances16(const float* xs,
                                                                    const float* ys,
                                                                    const float* zs, int i,
                                                                    __mmask16 lanes, __m512 qx,
                                                                    __m512 qy, __m512 qz) {
  // (The maskz forms: GCC 12 warns about the plain ones' undefined placeholder vector.)
  constexpr int kRound = _MM_FROUND_CUR_DIRECTION;
  const __m512 dx =
      _mm512_maskz_sub_round_ps(lanes, qx, _mm512_maskz_loadu_ps(lanes, xs + i), kRound);
  const __m512 dy =
      _mm512_maskz_sub_round_ps(lanes, qy, _mm512_maskz_loadu_ps(lanes, ys + i), kRound);
  const __m512 dz =
      _mm512_maskz_sub_round_ps(lanes, qz, _mm512_maskz_loadu_ps(lanes, zs + i), kRound);
  const __m512 xy =
      _mm512_maskz_add_round_ps(lanes, _mm512_maskz_mul_round_ps(lanes, dx, dx, kRound),
                                _mm512_maskz_mul_round_ps(lanes, dy, dy, kRound), kRound);
  return _mm512_maskz_add_round_ps(lanes, xy, _mm512_maskz_mul_round_ps(lanes, dz, dz, kRound),
                                   kRound);
}

inline __mmask16 LaneMask(int left) {
  return left >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << left) - 1);
}

// PointTree::Search's leaf: points [begin, end) against the best so far (*best_sq, *best_index).
__attribute__((target("avx512f"))) inline void LeafNearestAvx512(const float* xs, const float* ys,
                                                                 const float* zs, const int* ids,
                                                                 int begin, int end, const float* q,
                                                                 float* best_sq, int* best_index) {
  const __m512 qx = _mm512_set1_ps(q[0]), qy = _mm512_set1_ps(q[1]), qz = _mm512_set1_ps(q[2]);
  for (int i = begin; i < end; i += 16) {
    const __mmask16 lanes = LaneMask(end - i);
    const __m512 d = SquaredDistances16(xs, ys, zs, i, lanes, qx, qy, qz);
    unsigned hits = _mm512_mask_cmp_ps_mask(lanes, d, _mm512_set1_ps(*best_sq), _CMP_LE_OQ);
    if (hits == 0) continue;
    alignas(64) float dist[16];
    _mm512_store_ps(dist, d);
    for (; hits != 0; hits &= hits - 1) {
      const int lane = __builtin_ctz(hits);
      const float di = dist[lane];
      const int id = ids[i + lane];
      if (Nearer(di, id, *best_sq, *best_index)) {
        *best_sq = di;
        *best_index = id;
      }
    }
  }
}

// PointTree::Collect's leaf: appends the points of [begin, end) within radius_sq, in order.
__attribute__((target("avx512f"))) inline void LeafWithinAvx512(const float* xs, const float* ys,
                                                                const float* zs, const int* ids,
                                                                int begin, int end, const float* q,
                                                                float radius_sq,
                                                                std::vector<int>* out) {
  const __m512 qx = _mm512_set1_ps(q[0]), qy = _mm512_set1_ps(q[1]), qz = _mm512_set1_ps(q[2]);
  const __m512 r = _mm512_set1_ps(radius_sq);
  for (int i = begin; i < end; i += 16) {
    const __mmask16 lanes = LaneMask(end - i);
    const __m512 d = SquaredDistances16(xs, ys, zs, i, lanes, qx, qy, qz);
    for (unsigned hits = _mm512_mask_cmp_ps_mask(lanes, d, r, _CMP_LE_OQ); hits != 0;
         hits &= hits - 1) {
      out->push_back(ids[i + __builtin_ctz(hits)]);
    }
  }
}

inline bool LeafScanAvx512Available() {
  static const bool available = __builtin_cpu_supports("avx512f");
  return available;
}
#else
inline bool LeafScanAvx512Available() { return false; }
#endif

class PointTree {
 public:
  // Points per leaf. The ICP's queries are short (the bound is a correspondence distance) and a
  // leaf scan is cheap next to a descent: KITTI 06, kim-proposed, the estimate took 6.5 ms a frame
  // (mean) with 8, 5.9 with 16, 5.7 with 32 and 5.8 with 64.
  static constexpr int kLeafSize = 32;

  // Builds the tree over n points, which it copies: x, y, z of point i at xyz + i * stride (3 for
  // packed floats, 4 for pcl::PointXYZ). Indices in answers are the points' positions i.
  void Build(const float* xyz, size_t n, size_t stride = 3) {
    entries_.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const float* p = xyz + i * stride;
      entries_[i] = Entry{{p[0], p[1], p[2]}, static_cast<int>(i)};
    }
    nodes_.clear();
    if (n > 0) {
      nodes_.reserve(2 * (n / kLeafSize + 1));
      BuildNode(0, static_cast<int>(n));
    }
    // Leaves read their points in tree order: contiguous.
    points_.resize(3 * n);
    xs_.resize(n);
    ys_.resize(n);
    zs_.resize(n);
    ids_.resize(n);
    position_.resize(n);
    for (size_t i = 0; i < n; ++i) {
      std::copy(entries_[i].p, entries_[i].p + 3, &points_[3 * i]);
      xs_[i] = entries_[i].p[0];
      ys_[i] = entries_[i].p[1];
      zs_[i] = entries_[i].p[2];
      ids_[i] = entries_[i].id;
      position_[entries_[i].id] = static_cast<int>(i);
    }
  }

  size_t size() const { return ids_.size(); }

  // Whether leaves are scanned with AVX-512 (the default where the CPU has it) or one point at a
  // time; the answers are the same (the test runs both).
  void UseVectorLeafScan(bool on) { avx512_ = on && LeafScanAvx512Available(); }

  // The coordinates (x, y, z) of point `index`.
  const float* point(int index) const { return &points_[3 * position_[index]]; }

  // The index of the nearest point to q with a squared distance <= bound_sq (its squared distance
  // in *sq), or -1 when there is none (*sq untouched). Equally near points: the lowest index.
  int Nearest(const float* q, float bound_sq, float* sq) const {
    if (nodes_.empty()) return -1;
    Best best{bound_sq, -1};
    Search(0, q, &best);
    if (best.index >= 0) *sq = best.sq;
    return best.index;
  }

  // Appends the index of every point with a squared distance to q <= radius_sq to *out (in no
  // particular order).
  void Within(const float* q, float radius_sq, std::vector<int>* out) const {
    if (!nodes_.empty()) Collect(0, q, radius_sq, out);
  }

 private:
  struct Node {
    int axis;        // split axis 0..2, or -1 for a leaf
    float split;     // left: coordinate <= split, right: >= split
    int begin, end;  // leaf: its points [begin, end) in tree order
    int right;       // right child (the left child is the next node)
  };
  struct Entry {
    float p[3];
    int id;
  };
  struct Best {
    float sq;   // the bound, then the best squared distance found
    int index;  // -1 until a point within the bound is found
  };

  int BuildNode(int begin, int end) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back(Node{-1, 0.0f, begin, end, -1});
    if (end - begin <= kLeafSize) return id;
    float lo[3], hi[3];
    for (int a = 0; a < 3; ++a) lo[a] = hi[a] = entries_[begin].p[a];
    for (int i = begin + 1; i < end; ++i) {
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], entries_[i].p[a]);
        hi[a] = std::max(hi[a], entries_[i].p[a]);
      }
    }
    int axis = 0;
    for (int a = 1; a < 3; ++a) {
      if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
    }
    if (hi[axis] == lo[axis]) return id;  // all points equal: one leaf
    // Split at the middle of the points' extent (one partition pass, as FLANN's tree does); when
    // that leaves fewer than an eighth of them on one side, at the median instead, so the depth
    // stays logarithmic.
    const int count = end - begin;
    float split = 0.5f * (lo[axis] + hi[axis]);
    int mid = static_cast<int>(
        std::partition(entries_.begin() + begin, entries_.begin() + end,
                       [axis, split](const Entry& e) { return e.p[axis] < split; }) -
        entries_.begin());
    if (mid - begin < count / 8 || end - mid < count / 8) {
      mid = begin + count / 2;
      std::nth_element(entries_.begin() + begin, entries_.begin() + mid, entries_.begin() + end,
                       [axis](const Entry& a, const Entry& b) { return a.p[axis] < b.p[axis]; });
      split = entries_[mid].p[axis];
    }
    BuildNode(begin, mid);
    const int right = BuildNode(mid, end);
    nodes_[id].axis = axis;
    nodes_[id].split = split;
    nodes_[id].right = right;
    return id;
  }

  void Search(int node_id, const float* q, Best* best) const {
    const Node& node = nodes_[node_id];
    if (node.axis < 0) {
#if STEREOBENCH_X86_SIMD
      if (avx512_) {
        LeafNearestAvx512(xs_.data(), ys_.data(), zs_.data(), ids_.data(), node.begin, node.end, q,
                          &best->sq, &best->index);
        return;
      }
#endif
      for (int i = node.begin; i < node.end; ++i) {
        const float d = SquaredDistance(q, &points_[3 * i]);
        // Within the bound (inclusive); of equally near points the one first in the array.
        if (Nearer(d, ids_[i], best->sq, best->index)) {
          best->sq = d;
          best->index = ids_[i];
        }
      }
      return;
    }
    const float diff = q[node.axis] - node.split;
    const int near_child = diff < 0 ? node_id + 1 : node.right;
    const int far_child = diff < 0 ? node.right : node_id + 1;
    Search(near_child, q, best);
    // Every point of the far side is at least |diff| away along the axis.
    if (diff * diff <= best->sq) Search(far_child, q, best);
  }

  void Collect(int node_id, const float* q, float radius_sq, std::vector<int>* out) const {
    const Node& node = nodes_[node_id];
    if (node.axis < 0) {
#if STEREOBENCH_X86_SIMD
      if (avx512_) {
        LeafWithinAvx512(xs_.data(), ys_.data(), zs_.data(), ids_.data(), node.begin, node.end, q,
                         radius_sq, out);
        return;
      }
#endif
      for (int i = node.begin; i < node.end; ++i) {
        if (SquaredDistance(q, &points_[3 * i]) <= radius_sq) out->push_back(ids_[i]);
      }
      return;
    }
    const float diff = q[node.axis] - node.split;
    if (diff <= 0 || diff * diff <= radius_sq) Collect(node_id + 1, q, radius_sq, out);
    if (diff >= 0 || diff * diff <= radius_sq) Collect(node.right, q, radius_sq, out);
  }

  std::vector<float> points_;        // packed x, y, z in tree order
  std::vector<float> xs_, ys_, zs_;  // the same per axis, for the vector leaf scans
  bool avx512_ = LeafScanAvx512Available();
  std::vector<Entry> entries_;  // Build's scratch: the points with their indices
  std::vector<int> ids_;        // tree order -> index in the array given to Build
  std::vector<int> position_;   // index in the array given to Build -> tree order
  std::vector<Node> nodes_;     // depth first, root at 0
};

// Nearest points within max_dist for queries that move a little at a time (the ICP's source
// points over its iterations), with the same answers as PointTree::Nearest(q, max_dist^2).
//
// The first query of a point looks up its nearest point (at distance d0, or none within max_dist)
// and collects every point within r = d0 + 2 * slack (max_dist + slack without one) of where it
// is: its candidates. While the point stays within `slack` of that spot, the answer is among them,
// by the triangle inequality: the nearest point is at most d0 + slack away (the old one is), so
// within d0 + 2 * slack of the spot; and a point within max_dist of it lies within max_dist +
// slack of the spot. A query then scans its few candidates instead of descending the tree; a
// point that moved farther collects them again. r is padded by 0.1 mm against rounding in
// float distances.
//
// When an upper bound u on d0 is known (the nearest of a moved point's old candidates, or the
// caller's hint), one tree traversal collects every point within u + 2 * slack (>= r), and the
// nearest of those and the points within r follow from their distances: the same candidates,
// without a separate nearest-point search.
class MovingNearest {
 public:
  void Reset(const PointTree* tree, size_t n_queries, float max_dist, float slack) {
    tree_ = tree;
    max_dist_ = max_dist;
    max_sq_ = max_dist * max_dist;
    slack_ = slack;
    slack_sq_ = slack * slack;
    caches_.assign(n_queries, Cache{});
    ids_.clear();
    coords_.clear();
  }

  // The nearest point to q, the current position of query `i`, with a squared distance <=
  // max_dist^2 (its squared distance in *sq), or -1. Equally near points: the lowest index.
  // `hint_sq`, when below max_dist^2: the caller knows a point within that squared distance of q.
  int Nearest(size_t i, const float* q, float* sq,
              float hint_sq = std::numeric_limits<float>::infinity()) {
    Cache& c = caches_[i];
    if (c.begin < 0) {
      Collect(q, std::min(hint_sq, max_sq_), &c);
    } else if (SquaredDistance(q, c.anchor) > slack_sq_) {
      // Moved too far: the old candidates may miss the nearest point, but the nearest of them
      // bounds its distance.
      float bound_sq = std::min(hint_sq, max_sq_);
      Scan(c, q, &bound_sq);
      Collect(q, bound_sq, &c);
    }
    float best_sq = max_sq_;
    const int best = Scan(c, q, &best_sq);
    if (best >= 0) *sq = best_sq;
    return best;
  }

 private:
  struct Cache {
    float anchor[3] = {0, 0, 0};
    int begin = -1, end = -1;  // its candidates in ids_ / coords_
  };

  // The candidate of c nearest to q within *best_sq (which it lowers to that point's squared
  // distance), or -1. Equally near points: the lowest index.
  int Scan(const Cache& c, const float* q, float* best_sq) const {
    int best = -1;
    for (int k = c.begin; k < c.end; ++k) {
      const float d = SquaredDistance(q, &coords_[3 * k]);
      if (Nearer(d, ids_[k], *best_sq, best)) {
        *best_sq = d;
        best = ids_[k];
      }
    }
    return best;
  }

  // Collects c's candidates around q. bound_sq <= max_dist^2: the nearest point is within it
  // when there is one within max_dist; below max_dist^2, there is one within it.
  void Collect(const float* q, float bound_sq, Cache* c) {
    std::copy(q, q + 3, c->anchor);
    c->begin = static_cast<int>(ids_.size());
    if (bound_sq < max_sq_) {
      // Everything within sqrt(bound) + 2 slack (r's formula at d0 = sqrt(bound), >= r), then
      // d0 and the points within r from their distances.
      const float outer = std::sqrt(bound_sq) + 2 * slack_ + 1e-4f;
      tree_->Within(q, outer * outer, &ids_);
      float d0_sq = max_sq_;
      for (size_t k = c->begin; k < ids_.size(); ++k) {
        d0_sq = std::min(d0_sq, SquaredDistance(q, tree_->point(ids_[k])));
      }
      const float r = std::sqrt(d0_sq) + 2 * slack_ + 1e-4f;
      size_t w = c->begin;
      for (size_t k = c->begin; k < ids_.size(); ++k) {
        if (SquaredDistance(q, tree_->point(ids_[k])) <= r * r) ids_[w++] = ids_[k];
      }
      ids_.resize(w);
    } else {
      float sq = 0;
      const int nearest = tree_->Nearest(q, bound_sq, &sq);
      const float r = (nearest >= 0 ? std::sqrt(sq) + 2 * slack_ : max_dist_ + slack_) + 1e-4f;
      tree_->Within(q, r * r, &ids_);
    }
    c->end = static_cast<int>(ids_.size());
    coords_.resize(3 * ids_.size());
    for (int k = c->begin; k < c->end; ++k) {
      const float* p = tree_->point(ids_[k]);
      std::copy(p, p + 3, &coords_[3 * k]);
    }
  }

  const PointTree* tree_ = nullptr;
  float max_dist_ = 0, max_sq_ = 0, slack_ = 0, slack_sq_ = 0;
  std::vector<Cache> caches_;
  std::vector<int> ids_;       // every query's candidates, back to back
  std::vector<float> coords_;  // their packed coordinates
};

}  // namespace icp_detail
}  // namespace stereobench

#endif  // STEREOBENCH_PLUGINS_ESTIMATORS_ICP_MAP_POINT_TREE_H_
