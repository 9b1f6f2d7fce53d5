#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sqgrasp {

/// Cell coordinates packed into 63 bits, 21 per axis (±2^20 cells: ±5 km at 5 mm).
inline std::uint64_t PackCell(std::int64_t ix, std::int64_t iy, std::int64_t iz) {
  constexpr std::int64_t kOffset = std::int64_t{1} << 20;
  constexpr std::uint64_t kMask = (std::uint64_t{1} << 21) - 1;
  return ((static_cast<std::uint64_t>(ix + kOffset) & kMask) << 42) |
         ((static_cast<std::uint64_t>(iy + kOffset) & kMask) << 21) |
         (static_cast<std::uint64_t>(iz + kOffset) & kMask);
}

/// The integer cell of p in a grid of cell size 1 / inverse_cell.
inline Eigen::Array3i CellOf(const Eigen::Vector3d& p, double inverse_cell) {
  return (p.array() * inverse_cell).floor().cast<int>();
}

/// Open-addressing map from packed cell keys to dense ids. Hand-written rather
/// than std::unordered_map: the voxel grid inserts every input point (300k for
/// a 640×480 frame), and a flat table with linear probing is several times
/// faster there than node-based buckets.
class CellMap {
 public:
  /// `expected`: a guess of the number of keys; the table grows as needed.
  explicit CellMap(size_t expected) {
    size_t capacity = 16;
    while (capacity < 2 * expected) capacity *= 2;
    keys_.assign(capacity, kEmpty);
    ids_.resize(capacity);
    mask_ = capacity - 1;
  }

  /// The id of `key`, inserting `next_id` when it is new.
  int FindOrInsert(std::uint64_t key, int next_id) {
    for (size_t slot = Hash(key) & mask_;; slot = (slot + 1) & mask_) {
      if (keys_[slot] == key) return ids_[slot];
      if (keys_[slot] == kEmpty) {
        keys_[slot] = key;
        ids_[slot] = next_id;
        if (2 * ++size_ > keys_.size()) Grow();
        return next_id;
      }
    }
  }

  /// The id of `key`, or -1.
  int Find(std::uint64_t key) const {
    for (size_t slot = Hash(key) & mask_;; slot = (slot + 1) & mask_) {
      if (keys_[slot] == key) return ids_[slot];
      if (keys_[slot] == kEmpty) return -1;
    }
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  static size_t Hash(std::uint64_t key) {  // splitmix64 finaliser
    key ^= key >> 30;
    key *= 0xbf58476d1ce4e5b9ULL;
    key ^= key >> 27;
    key *= 0x94d049bb133111ebULL;
    key ^= key >> 31;
    return static_cast<size_t>(key);
  }

  // Doubles the table, keeping the load factor at most 1/2.
  void Grow() {
    std::vector<std::uint64_t> keys(2 * keys_.size(), kEmpty);
    std::vector<int> ids(keys.size());
    const size_t mask = keys.size() - 1;
    for (size_t i = 0; i < keys_.size(); ++i) {
      if (keys_[i] == kEmpty) continue;
      size_t slot = Hash(keys_[i]) & mask;
      while (keys[slot] != kEmpty) slot = (slot + 1) & mask;
      keys[slot] = keys_[i];
      ids[slot] = ids_[i];
    }
    keys_.swap(keys);
    ids_.swap(ids);
    mask_ = mask;
  }

  std::vector<std::uint64_t> keys_;
  std::vector<int> ids_;
  size_t mask_ = 0;
  size_t size_ = 0;
};

/// Fixed-radius neighbour queries over a point set: points bucketed in cubic
/// cells of the query radius, so a query visits 27 cells. The grid keeps a
/// reference to `points`, which must outlive it unchanged.
class NeighbourGrid {
 public:
  NeighbourGrid(const std::vector<Eigen::Vector3d>& points, double radius)
      : points_(points), inverse_cell_(1.0 / radius), cells_(points.size()) {
    std::vector<int> cell_of_point(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Array3i c = CellOf(points[i], inverse_cell_);
      const int next = static_cast<int>(starts_.size());
      const int id = cells_.FindOrInsert(PackCell(c.x(), c.y(), c.z()), next);
      if (id == next) starts_.push_back(0);
      cell_of_point[i] = id;
      ++starts_[id];
    }
    // Counting sort of the points by cell.
    int offset = 0;
    for (int& start : starts_) {
      const int count = start;
      start = offset;
      offset += count;
    }
    starts_.push_back(offset);
    order_.resize(points.size());
    std::vector<int> fill(starts_.begin(), starts_.end() - 1);
    for (size_t i = 0; i < points.size(); ++i)
      order_[fill[cell_of_point[i]]++] = static_cast<int>(i);
  }

  /// Whether some point lies within `radius` (≤ the grid's radius) of p.
  bool AnyWithin(const Eigen::Vector3d& p, double radius) const {
    return VisitUntil(p, radius, [](int) { return true; });
  }

  /// Calls visit(j) for every point j within `radius` (≤ the grid's radius) of p.
  template <typename Visit>
  void ForEachWithin(const Eigen::Vector3d& p, double radius, Visit&& visit) const {
    VisitUntil(p, radius, [&](int j) {
      visit(j);
      return false;
    });
  }

 private:
  // Calls stop(j) for the points within `radius` of p until it returns true;
  // returns whether it did.
  template <typename Stop>
  bool VisitUntil(const Eigen::Vector3d& p, double radius, Stop&& stop) const {
    const Eigen::Array3i c = CellOf(p, inverse_cell_);
    const double radius2 = radius * radius;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const int id = cells_.Find(PackCell(c.x() + dx, c.y() + dy, c.z() + dz));
          if (id < 0) continue;
          for (int k = starts_[id]; k < starts_[id + 1]; ++k) {
            const int j = order_[k];
            if ((points_[j] - p).squaredNorm() <= radius2 && stop(j)) return true;
          }
        }
      }
    }
    return false;
  }

  const std::vector<Eigen::Vector3d>& points_;
  double inverse_cell_;
  CellMap cells_;
  std::vector<int> starts_;
  std::vector<int> order_;
};

}  // namespace sqgrasp
