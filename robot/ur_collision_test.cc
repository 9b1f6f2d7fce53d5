#include "sqgrasp/robot/ur_collision.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sqgrasp/robot/internal/reach_checks_test.h"
#include "sqgrasp/robot/reach_map.h"

namespace sqgrasp {
namespace {

constexpr double kPi = 3.14159265358979323846;

UrCollisionModel PrunedUr5Model() { return PrunedUrCollisionModel(Ur5Parameters()); }

TEST(UrSelfCollision, StretchedAndUprightArmsAreFreeFoldedOnesCollide) {
  const UrParameters ur = Ur5Parameters();
  const UrCollisionModel model = PrunedUr5Model();
  JointVector6 zero = JointVector6::Zero(), upright, folded, wrist_on_base;
  upright << 0, -kPi / 2, 0, -kPi / 2, 0, 0;
  folded << 0, 0, 0.97 * kPi, 0, 0, 0;               // forearm back onto the upper arm
  wrist_on_base << 0, -kPi / 2, 0.9 * kPi, 0, 0, 0;  // forearm down along the base
  EXPECT_FALSE(InSelfCollision(ur, model, zero));
  EXPECT_FALSE(InSelfCollision(ur, model, upright));
  EXPECT_TRUE(InSelfCollision(ur, model, folded));
  EXPECT_TRUE(InSelfCollision(ur, model, wrist_on_base));
}

TEST(UrSelfCollision, AllowedPairsAreAdjacentOrNeverApart) {
  const UrCollisionModel before = Ur5CollisionModel();
  const UrCollisionModel after = PrunedUr5Model();
  for (const auto& [i, j] : after.checked_pairs) {
    EXPECT_GT(std::abs(after.links[i].frame - after.links[j].frame), 1)
        << after.links[i].name << " / " << after.links[j].name;
  }
  EXPECT_LE(after.checked_pairs.size(), before.checked_pairs.size());
  EXPECT_GE(after.checked_pairs.size(), 10u);
  // The base and the upper arm meet at the shoulder in every configuration:
  // that pair is allowed.
  for (const auto& [i, j] : after.checked_pairs) {
    EXPECT_FALSE(after.links[i].name == "base" && after.links[j].name == "upper_arm");
  }
}

TEST(UrSelfCollision, MapStoresOnlyCollisionFreeSolutions) {
  const UrParameters ur = Ur5Parameters();
  const UrCollisionModel model = PrunedUr5Model();
  ReachMapOptions options;
  options.resolution_m = 0.2;
  const ReachabilityMap free = ReachabilityMap::BuildUr(ur, options, {}, &model);
  const ReachabilityMap any = ReachabilityMap::BuildUr(ur, options);
  EXPECT_TRUE(free.self_collision_checked());
  EXPECT_LT(free.num_reachable_poses(), any.num_reachable_poses());
  const int n = free.cells_per_axis();
  int seeds = 0;
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d c = free.VoxelCenter(i, j, k);
        EXPECT_LE(free.Reachability(c), any.Reachability(c));
        for (const SpherePose& pose : SpherePoses(options)) {
          const Eigen::Isometry3d X = SpherePoseTransform(options, pose, c);
          const std::optional<ReachabilityMap::Seed> seed = free.NearestSeed(X);
          if (!seed) continue;
          // Stored as floats: a configuration within 1e-6 rad of a free one.
          EXPECT_FALSE(InSelfCollision(ur, model, seed->q));
          ++seeds;
        }
      }
    }
  }
  EXPECT_GT(seeds, 1000);
}

// Soundness (issue 5): the flange pose of a seeded random in-limit,
// self-collision-free configuration points at a sphere with RI > 0 — or, on
// the boundary of the (collision-free) workspace, a sphere next to one: the
// configuration reaches its own pose while every sampled pose of that sphere
// is out of reach or in collision (see reach_map_test.cc).
TEST(UrSelfCollision, CollisionFreeConfigurationsLandInReachableVoxels) {
  const UrParameters ur = Ur5Parameters();
  const UrCollisionModel model = PrunedUr5Model();
  const ReachMapOptions options;
  const ReachabilityMap map = ReachabilityMap::BuildUr(ur, options, {}, &model);
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> angle(-2.0 * kPi, 2.0 * kPi);
  int landed = 0, total = 0;
  while (total < 3000) {
    JointVector6 q;
    for (int j = 0; j < 6; ++j) q[j] = angle(rng);
    if (InSelfCollision(ur, model, q)) continue;
    const Eigen::Isometry3d X = UrForwardKinematics(ur, q);
    const Eigen::Vector3d target = X.translation() + 0.5 * options.resolution_m * X.linear().col(2);
    if (target.cwiseAbs().maxCoeff() >= options.radius_m) continue;
    ++total;
    if (map.Reachability(target) > 0.0) {
      ++landed;
      continue;
    }
    EXPECT_GT(internal::MaxReachabilityAround(map, target), 0.0) << target.transpose();
  }
  // Measured: 98.3 % (2,950 of 3,000); the misses are on the boundary of the
  // collision-free workspace.
  EXPECT_GE(landed, 0.98 * total) << landed << " of " << total;
}

}  // namespace
}  // namespace sqgrasp
