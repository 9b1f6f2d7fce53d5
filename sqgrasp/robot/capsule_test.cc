#include "sqgrasp/robot/capsule.h"

#include <gtest/gtest.h>

#include <random>

namespace sqgrasp {
namespace {

using Eigen::Vector3d;

// Brute force over a fine grid of both parameters, refined around the best.
double BruteForceDistance(const Vector3d& p0, const Vector3d& p1, const Vector3d& q0,
                          const Vector3d& q1) {
  double best = 1e9, best_s = 0, best_t = 0;
  const int n = 200;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      const double s = double(i) / n, t = double(j) / n;
      const double d = ((p0 + s * (p1 - p0)) - (q0 + t * (q1 - q0))).norm();
      if (d < best) {
        best = d;
        best_s = s;
        best_t = t;
      }
    }
  }
  for (double step = 1.0 / n; step > 1e-9; step *= 0.5) {
    for (const double ds : {-step, 0.0, step}) {
      for (const double dt : {-step, 0.0, step}) {
        const double s = std::clamp(best_s + ds, 0.0, 1.0), t = std::clamp(best_t + dt, 0.0, 1.0);
        const double d = ((p0 + s * (p1 - p0)) - (q0 + t * (q1 - q0))).norm();
        if (d < best) {
          best = d;
          best_s = s;
          best_t = t;
        }
      }
    }
  }
  return best;
}

TEST(ClosestPointsOfSegments, MatchesBruteForceOnRandomSegments) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> coordinate(-0.5, 0.5);
  auto random_point = [&] { return Vector3d(coordinate(rng), coordinate(rng), coordinate(rng)); };
  for (int trial = 0; trial < 300; ++trial) {
    const Vector3d p0 = random_point(), p1 = random_point(), q0 = random_point();
    // Every fifth pair is parallel, every seventh has a point segment.
    Vector3d q1 = random_point();
    if (trial % 5 == 0) q1 = q0 + 0.7 * (p1 - p0);
    const Vector3d p1_used = trial % 7 == 0 ? p0 : p1;
    const SegmentPair pair = ClosestPointsOfSegments(p0, p1_used, q0, q1);
    EXPECT_GE(pair.s, 0.0);
    EXPECT_LE(pair.s, 1.0);
    EXPECT_GE(pair.t, 0.0);
    EXPECT_LE(pair.t, 1.0);
    // Never worse than the search, and as good to its resolution.
    const double brute = BruteForceDistance(p0, p1_used, q0, q1);
    EXPECT_LE(pair.distance, brute + 1e-12) << trial;
    EXPECT_NEAR(pair.distance, brute, 1e-6) << trial;
  }
}

TEST(ClosestPointsOfSegments, KnownCases) {
  // Crossing at right angles, 0.1 apart.
  EXPECT_NEAR(ClosestPointsOfSegments({-1, 0, 0}, {1, 0, 0}, {0, -1, 0.1}, {0, 1, 0.1}).distance,
              0.1, 1e-15);
  // Collinear, disjoint: end to end.
  EXPECT_NEAR(ClosestPointsOfSegments({0, 0, 0}, {1, 0, 0}, {1.5, 0, 0}, {3, 0, 0}).distance, 0.5,
              1e-15);
  // Two points.
  EXPECT_NEAR(ClosestPointsOfSegments({0, 0, 0}, {0, 0, 0}, {0, 3, 4}, {0, 3, 4}).distance, 5.0,
              1e-15);
}

TEST(CapsuleDistance, SubtractsBothRadiiAndGoesNegativeWhenTheyOverlap) {
  const Capsule c1{{0, 0, 0}, {1, 0, 0}, 0.05};
  Capsule c2{{0.5, -1, 0.2}, {0.5, 1, 0.2}, 0.1};
  EXPECT_NEAR(CapsuleDistance(c1, c2), 0.05, 1e-15);
  c2.a.z() = c2.b.z() = 0.1;
  EXPECT_NEAR(CapsuleDistance(c1, c2), -0.05, 1e-15);
}

}  // namespace
}  // namespace sqgrasp
