#pragma once

// Test support, not installed: the soundness check of a reachability map.

#include <Eigen/Core>
#include <algorithm>

#include "sqgrasp/robot/reach_map.h"

namespace sqgrasp::test {

/// The largest RI of the voxel holding p and its 26 neighbours.
inline double MaxReachabilityAround(const ReachabilityMap& map, const Eigen::Vector3d& p) {
  double best = 0.0;
  const double step = map.options().resolution_m;
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        best = std::max(best, map.Reachability(p + step * Eigen::Vector3d(dx, dy, dz)));
      }
    }
  }
  return best;
}

}  // namespace sqgrasp::test
