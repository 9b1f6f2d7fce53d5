#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace sqgrasp {

/// A deterministic slice of a job's items (rounds of a simulated run, voxels
/// of a reachability map), so that the job can be spread over the machines
/// of a cluster and the slices merged afterwards. Shard `index` of `count`
/// holds the items i with i % count == index: round-robin, so that every
/// shard gets a like share of cheap and costly items. {0, 1} is the whole
/// job.
struct Shard {
  int index = 0;
  int count = 1;

  /// Whether this is the whole job (count 1).
  bool whole() const { return count == 1; }
  /// Whether item `item` of the job is in this shard.
  bool Holds(std::size_t item) const {
    return item % static_cast<std::size_t>(count) == static_cast<std::size_t>(index);
  }
  /// How many of a job's `total` items are in this shard.
  std::size_t Size(std::size_t total) const {
    const std::size_t n = static_cast<std::size_t>(count), i = static_cast<std::size_t>(index);
    return total / n + (i < total % n ? 1 : 0);
  }
  /// "I/N", as the command line writes it.
  std::string Name() const { return std::to_string(index) + "/" + std::to_string(count); }
  /// @throws std::invalid_argument, prefixed by `where`, unless 1 <= count
  /// <= 100000 and 0 <= index < count.
  void Validate(const std::string& where) const {
    if (count < 1 || count > 100000 || index < 0 || index >= count) {
      throw std::invalid_argument(where + ": shard " + std::to_string(index) + " of " +
                                  std::to_string(count) +
                                  " does not exist; use index 0 to count-1 of 1 to 100000 "
                                  "shards (0 of 1: the whole job).");
    }
  }
};

}  // namespace sqgrasp
