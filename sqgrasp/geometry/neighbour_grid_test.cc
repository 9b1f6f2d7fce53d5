#include "sqgrasp/geometry/neighbour_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace sqgrasp {
namespace {

using Eigen::Vector3d;

// The grid's answers against brute force on random points, including
// negative coordinates (cells below zero) and radii below the grid's.
TEST(NeighbourGrid, FindsExactlyThePointsWithinTheRadius) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> coordinate(-0.1, 0.1);
  std::vector<Vector3d> points(2000);
  for (Vector3d& p : points) p = Vector3d(coordinate(rng), coordinate(rng), coordinate(rng));
  const double grid_radius = 0.02;
  const NeighbourGrid grid(points, grid_radius);
  for (const double radius : {0.02, 0.011}) {
    for (int q = 0; q < 50; ++q) {
      const Vector3d query(coordinate(rng), coordinate(rng), coordinate(rng));
      std::vector<int> found, expected;
      grid.ForEachWithin(query, radius, [&](int j) { found.push_back(j); });
      for (size_t j = 0; j < points.size(); ++j) {
        if ((points[j] - query).norm() <= radius) expected.push_back(static_cast<int>(j));
      }
      std::sort(found.begin(), found.end());
      EXPECT_EQ(found, expected);
      EXPECT_EQ(grid.AnyWithin(query, radius), !expected.empty());
    }
  }
  EXPECT_FALSE(grid.AnyWithin(Vector3d(0.5, 0.5, 0.5), grid_radius));
}

TEST(CellMap, KeepsIdsAcrossGrowth) {
  CellMap map(1);  // grows many times
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(map.FindOrInsert(PackCell(i, -i, 7), i), i);
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(map.FindOrInsert(PackCell(i, -i, 7), -5), i);
  EXPECT_EQ(map.Find(PackCell(0, 0, 8)), -1);
  EXPECT_NE(PackCell(1, 0, 0), PackCell(0, 1, 0));
}

}  // namespace
}  // namespace sqgrasp
