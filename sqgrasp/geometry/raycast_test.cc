#include "sqgrasp/geometry/raycast.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace sqgrasp {
namespace {

Eigen::Isometry3d RandomPose(std::mt19937_64& rng, double spread) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(unit(rng), unit(rng), unit(rng), unit(rng))
                   .normalized()
                   .toRotationMatrix();
  X.translation() = spread * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
  return X;
}

Eigen::Vector3d RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
}

TEST(IntersectRay, SphereHitMatchesAnalyticDistance) {
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.translation() = Eigen::Vector3d(0.1, -0.2, 0.5);
  const double r = 0.05;
  const Superquadric sphere(Eigen::Vector3d::Constant(r), 1.0, 1.0, X_WO);
  const Eigen::Vector3d origin(0.0, 0.0, 0.0);
  // A ray offset by h from the centre line enters at distance L − sqrt(r² − h²).
  const Eigen::Vector3d to_center = X_WO.translation() - origin;
  const double length = to_center.norm();
  const Eigen::Vector3d side = to_center.unitOrthogonal();
  for (double h : {0.0, 0.02, 0.049}) {
    const Eigen::Vector3d target = X_WO.translation() + h * side;
    const Eigen::Vector3d dir = (target - origin).normalized();
    const std::optional<double> t = IntersectRay(sphere, origin, dir);
    ASSERT_TRUE(t.has_value()) << "h = " << h;
    // Distance from the centre to the ray, then the chord half-length.
    const double along = to_center.dot(dir);
    const double miss = (to_center - along * dir).norm();
    EXPECT_NEAR(*t, along - std::sqrt(r * r - miss * miss), 1e-9) << "h = " << h;
  }
  // Scaling the direction scales t inversely.
  const Eigen::Vector3d dir = to_center.normalized();
  EXPECT_NEAR(*IntersectRay(sphere, origin, 2.0 * dir), (length - r) / 2.0, 1e-9);
}

TEST(IntersectRay, HitPointsLieOnTheSurfaceForRandomShapes) {
  std::mt19937_64 rng(51);
  std::uniform_real_distribution<double> axis(0.02, 0.12);
  std::uniform_real_distribution<double> exponent(0.1, 2.0);
  int hits = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Superquadric sq(Eigen::Vector3d(axis(rng), axis(rng), axis(rng)), exponent(rng),
                          exponent(rng), RandomPose(rng, 0.2));
    // Aim at a random point near the shape from 1 m away.
    const Eigen::Vector3d target = sq.center_W() + 0.05 * RandomUnit(rng);
    const Eigen::Vector3d origin = target + 1.0 * RandomUnit(rng);
    const Eigen::Vector3d dir = target - origin;
    const std::optional<double> t = IntersectRay(sq, origin, dir);
    // Brute force: no sample along the ray before the hit (or at all, on a
    // miss) is inside.
    const double end = t ? *t - 1e-9 : 2.0;
    for (int i = 0; i <= 2000; ++i) {
      ASSERT_GE(sq.InsideOutside(origin + end * i / 2000.0 * dir), 1.0) << "trial " << trial;
    }
    if (!t) continue;
    ++hits;
    const Eigen::Vector3d p = origin + *t * dir;
    EXPECT_NEAR(sq.InsideOutside(p), 1.0, 1e-7);
    EXPECT_LT(sq.RadialDistance(p), 1e-9);
    // The hit faces the ray origin, and just before it the ray is outside.
    EXPECT_LT(sq.Normal(p).dot(dir), 0.0);
    EXPECT_GT(sq.InsideOutside(origin + (*t - 1e-6) * dir), 1.0);
  }
  EXPECT_GT(hits, 100);
}

TEST(IntersectRay, RaysThatMissReturnNothing) {
  const Superquadric box(Eigen::Vector3d(0.05, 0.04, 0.03), 0.1, 0.1);
  // Parallel to a face just outside it.
  EXPECT_FALSE(IntersectRay(box, Eigen::Vector3d(-1, 0, 0.031), Eigen::Vector3d(1, 0, 0)));
  // Pointing away.
  EXPECT_FALSE(IntersectRay(box, Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(-1, 0, 0)));
  // Through the box's corner region but outside the rounded solid: for a
  // sphere the box corner is empty.
  const Superquadric sphere(Eigen::Vector3d::Constant(0.05), 1.0, 1.0);
  EXPECT_FALSE(IntersectRay(sphere, Eigen::Vector3d(-1, 0.045, 0.045), Eigen::Vector3d(1, 0, 0)));
  // Degenerate direction.
  EXPECT_FALSE(IntersectRay(sphere, Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d::Zero()));
}

TEST(IntersectRay, RayStartingInsideHitsTheExit) {
  const Superquadric sq(Eigen::Vector3d(0.05, 0.04, 0.03), 0.5, 1.5);
  const std::optional<double> t =
      IntersectRay(sq, Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d(1, 0, 0));
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(*t, 0.04, 1e-9);
  // Starting on the surface and leaving: nothing further.
  EXPECT_FALSE(IntersectRay(sq, Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(1, 0, 0)));
}

TEST(IntersectRay, TMinSkipsTheEntry) {
  const Superquadric sphere(Eigen::Vector3d::Constant(0.05), 1.0, 1.0);
  const Eigen::Vector3d origin(-1, 0, 0);
  const Eigen::Vector3d dir(1, 0, 0);
  EXPECT_NEAR(*IntersectRay(sphere, origin, dir), 0.95, 1e-9);
  // With t_min past the entry the ray starts inside: the exit is next.
  EXPECT_NEAR(*IntersectRay(sphere, origin, dir, 1.0), 1.05, 1e-9);
  EXPECT_FALSE(IntersectRay(sphere, origin, dir, 1.1));
}

TEST(IntersectRay, BoxLikeShapesHitTheirFlatFaces) {
  const Superquadric box(Eigen::Vector3d(0.05, 0.04, 0.03), 0.1, 0.1);
  const std::optional<double> t =
      IntersectRay(box, Eigen::Vector3d(0.01, 0.01, 1.0), Eigen::Vector3d(0, 0, -1));
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(*t, 1.0 - 0.03, 1e-4);
  EXPECT_NEAR(box.InsideOutside(Eigen::Vector3d(0.01, 0.01, 1.0 - *t)), 1.0, 1e-7);
}

TEST(IntersectRayPlane, HitsInFrontAndMissesParallelOrBehind) {
  const Plane table(Eigen::Vector3d(0, 0, 1), -0.1);  // z = 0.1
  const std::optional<double> t =
      IntersectRay(table, Eigen::Vector3d(0.3, 0.2, 1.1), Eigen::Vector3d(0, 0, -2));
  ASSERT_TRUE(t.has_value());
  EXPECT_DOUBLE_EQ(*t, 0.5);
  EXPECT_FALSE(IntersectRay(table, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 0)));
  EXPECT_FALSE(IntersectRay(table, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, 1)));
  EXPECT_FALSE(IntersectRay(table, Eigen::Vector3d(0, 0, 1.1), Eigen::Vector3d(0, 0, -1), 1.0));
  // From below the hit is found as well.
  EXPECT_NEAR(*IntersectRay(table, Eigen::Vector3d(0, 0, -0.9), Eigen::Vector3d(0, 1, 1)), 1.0,
              1e-12);
}

}  // namespace
}  // namespace sqgrasp
