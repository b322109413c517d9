// Exact nearest neighbours in a fixed set of 3-D points, within a bound: a k-d tree for the ICP
// loop of the icp_map plugin.
//
// Each query carries an upper bound on the squared distance it cares about: the ICP's
// correspondence distance, or tighter, the distance to the point that was nearest in the previous
// iteration (the nearest point now can only be as near or nearer). The search never descends into a
// cell farther than the bound, so a query whose answer barely moved costs a few leaves. FLANN's k-d
// tree (what pcl::KdTreeFLANN wraps) cannot take a bound per query in a batch, allocates a vector
// per query and calls its result set virtually; this does neither. The answer is the same nearest
// point as FLANN's; only exact ties between equidistant points may be broken differently.
//
// Header-only, no PCL: the unit test checks it against brute force.
#ifndef STEREOBENCH_PLUGINS_ESTIMATORS_ICP_MAP_POINT_TREE_H_
#define STEREOBENCH_PLUGINS_ESTIMATORS_ICP_MAP_POINT_TREE_H_

#include <algorithm>
#include <cstddef>
#include <vector>

namespace stereobench {
namespace icp_detail {

// The squared distance of two packed points, summed x, y, z in that order (as FLANN's L2_Simple).
inline float SquaredDistance(const float* a, const float* b) {
  const float dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

class PointTree {
 public:
  static constexpr int kLeafSize = 8;

  // Builds the tree over n packed points (x, y, z each), which it copies. Indices in answers are
  // positions in this array.
  void Build(const float* xyz, size_t n) {
    points_.resize(3 * n);
    ids_.resize(n);
    for (size_t i = 0; i < n; ++i) ids_[i] = static_cast<int>(i);
    nodes_.clear();
    if (n == 0) return;
    nodes_.reserve(2 * (n / kLeafSize + 1));
    BuildNode(xyz, 0, static_cast<int>(n));
    // Leaves read their points in tree order: contiguous.
    for (size_t i = 0; i < n; ++i)
      std::copy(xyz + 3 * ids_[i], xyz + 3 * ids_[i] + 3, &points_[3 * i]);
  }

  size_t size() const { return ids_.size(); }

  // The index of the nearest point to q with a squared distance <= bound_sq (its squared distance
  // in *sq), or -1 when there is none (*sq untouched).
  int Nearest(const float* q, float bound_sq, float* sq) const {
    if (nodes_.empty()) return -1;
    Best best{bound_sq, -1};
    Search(0, q, &best);
    if (best.index >= 0) *sq = best.sq;
    return best.index;
  }

 private:
  struct Node {
    int axis;        // split axis 0..2, or -1 for a leaf
    float split;     // left: coordinate <= split, right: >= split
    int begin, end;  // leaf: its points [begin, end) in tree order
    int right;       // right child (the left child is the next node)
  };
  struct Best {
    float sq;   // the bound, then the best squared distance found
    int index;  // -1 until a point within the bound is found
  };

  int BuildNode(const float* xyz, int begin, int end) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back(Node{-1, 0.0f, begin, end, -1});
    if (end - begin <= kLeafSize) return id;
    float lo[3], hi[3];
    for (int a = 0; a < 3; ++a) lo[a] = hi[a] = xyz[3 * ids_[begin] + a];
    for (int i = begin + 1; i < end; ++i) {
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], xyz[3 * ids_[i] + a]);
        hi[a] = std::max(hi[a], xyz[3 * ids_[i] + a]);
      }
    }
    int axis = 0;
    for (int a = 1; a < 3; ++a) {
      if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
    }
    if (hi[axis] == lo[axis]) return id;  // all points equal: one leaf
    const int mid = begin + (end - begin) / 2;
    std::nth_element(ids_.begin() + begin, ids_.begin() + mid, ids_.begin() + end,
                     [xyz, axis](int a, int b) { return xyz[3 * a + axis] < xyz[3 * b + axis]; });
    const float split = xyz[3 * ids_[mid] + axis];
    BuildNode(xyz, begin, mid);
    const int right = BuildNode(xyz, mid, end);
    nodes_[id].axis = axis;
    nodes_[id].split = split;
    nodes_[id].right = right;
    return id;
  }

  void Search(int node_id, const float* q, Best* best) const {
    const Node& node = nodes_[node_id];
    if (node.axis < 0) {
      for (int i = node.begin; i < node.end; ++i) {
        const float d = SquaredDistance(q, &points_[3 * i]);
        // Within the bound (inclusive); of equally near points the one first in the array.
        if (d < best->sq || (d == best->sq && (best->index < 0 || ids_[i] < best->index))) {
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

  std::vector<float> points_;  // packed x, y, z in tree order
  std::vector<int> ids_;       // tree order -> index in the array given to Build
  std::vector<Node> nodes_;    // depth first, root at 0
};

}  // namespace icp_detail
}  // namespace stereobench

#endif  // STEREOBENCH_PLUGINS_ESTIMATORS_ICP_MAP_POINT_TREE_H_
