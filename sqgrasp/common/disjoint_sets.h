#pragma once

#include <algorithm>
#include <numeric>
#include <vector>

namespace sqgrasp {

/// Union-find over 0 .. n-1 with path halving; the root of a set is its
/// smallest member, so the result does not depend on the order of Join calls.
class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n), dense_(n, -1) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int Find(int i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  void Join(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }
  /// A dense id of i's set: 0, 1, ... in the order the sets are first asked for.
  int DenseId(int i) {
    const int root = Find(i);
    if (dense_[root] < 0) dense_[root] = num_dense_++;
    return dense_[root];
  }
  /// How many dense ids were handed out.
  int num_dense() const { return num_dense_; }

 private:
  std::vector<int> parent_;
  std::vector<int> dense_;
  int num_dense_ = 0;
};

}  // namespace sqgrasp
