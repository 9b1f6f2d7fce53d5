#pragma once

#include <cstdint>
#include <vector>

#include "sqgrasp/perception/point_cloud.h"
#include "sqgrasp/perception/segmentation.h"

namespace sqgrasp::bench {

/// PCL's supervoxels (VCCS, Papon et al. 2013) and LCCP (Stein et al. 2014),
/// the thesis's segmentation (ch. 2.7), as a peer row of
/// sqgrasp-bench-segment (`--mode lccp`). The defaults are those of PCL's
/// LCCP example; colour is not used.
struct LccpOptions {
  double voxel_resolution_m = 0.0075;
  double seed_resolution_m = 0.03;
  double spatial_importance = 1.0;
  double normal_importance = 4.0;
  double concavity_tolerance_deg = 10.0;
  double smoothness_threshold = 0.1;
  /// LCCP merges segments of at most this many supervoxels into a neighbour
  /// (PCL 1.13 tests size <= min_segment_size; the example's default 0:
  /// none).
  int min_segment_supervoxels = 0;
};

/// Labels in the segmentation's convention (0 background, 1 table, 2 + k
/// object k): the table and the points above it are `base`'s (a euclidean
/// segmentation: its objects are the points above the table), and those
/// points are split into the LCCP segments of at least `min_object_points`
/// points, largest first; the rest become background.
std::vector<std::uint32_t> LccpLabels(const CloudView& cloud, const Segmentation& base,
                                      const LccpOptions& options, int min_object_points);

}  // namespace sqgrasp::bench
