#include "sqgrasp/geometry/sampling.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "sqgrasp/common/angles.h"

namespace sqgrasp {
namespace {

/// A random shape at a random pose: semi-axes 2–12 cm, exponents in [0.1, 1.9].
Superquadric RandomShape(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> axis(0.02, 0.12);
  std::uniform_real_distribution<double> exponent(0.1, 1.9);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(unit(rng), unit(rng), unit(rng), unit(rng)).normalized();
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = q.toRotationMatrix();
  X_WO.translation() = Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
  const Eigen::Vector3d axes(axis(rng), axis(rng), axis(rng));
  const double e1 = exponent(rng);
  const double e2 = exponent(rng);
  return Superquadric(axes, e1, e2, X_WO);
}

Eigen::Vector2d SuperellipsePoint(double a, double b, double e, double t) {
  return {a * std::pow(std::cos(t), e), b * std::pow(std::sin(t), e)};
}

TEST(SampleParametric, PointsLieOnTheSurfaceForRandomShapes) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Superquadric sq = RandomShape(rng);
    const std::vector<Eigen::Vector3d> points = SampleParametric(sq, 17, 24);
    ASSERT_EQ(points.size(), 2u + 15u * 24u);
    for (const Eigen::Vector3d& p : points) {
      EXPECT_NEAR(sq.InsideOutside(p), 1.0, 1e-9);
      EXPECT_LT(sq.RadialDistance(p), 1e-9);
    }
  }
}

TEST(SampleParametric, PolesAreSinglePointsOnTheAxis) {
  const Superquadric sq(Eigen::Vector3d(0.03, 0.04, 0.05), 0.1, 0.5);
  const std::vector<Eigen::Vector3d> points = SampleParametric(sq, 2, 8);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_TRUE(points[0].isApprox(Eigen::Vector3d(0, 0, -0.05)));
  EXPECT_TRUE(points[1].isApprox(Eigen::Vector3d(0, 0, 0.05)));
}

TEST(SampleParametric, ThrowsForTooFewSamples) {
  const Superquadric sq(Eigen::Vector3d(0.03, 0.04, 0.05), 1.0, 1.0);
  EXPECT_THAT([&] { SampleParametric(sq, 1, 8); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("n_eta = 1")));
  EXPECT_THROW(SampleParametric(sq, 4, 2), std::invalid_argument);
}

TEST(SuperellipseEqualDistanceAngles, AscendingAndContainsBothEnds) {
  for (double e : {0.1, 0.5, 1.0, 1.5, 1.9, 2.0}) {
    const std::vector<double> t = SuperellipseEqualDistanceAngles(0.05, 0.08, e, 0.002);
    ASSERT_GE(t.size(), 2u);
    EXPECT_EQ(t.front(), 0.0);
    EXPECT_EQ(t.back(), kPi / 2);
    EXPECT_TRUE(std::is_sorted(t.begin(), t.end()));
    EXPECT_EQ(std::adjacent_find(t.begin(), t.end()), t.end()) << "repeated angle, e = " << e;
  }
}

// Neighbouring samples are within [0.5, 1.5] times the requested spacing
// (checked here with a small margin, [0.45, 1.55]): the chord of every step is
// solved to 0.1 %, only the junction near pi/4 stretches or shrinks one step.
TEST(SuperellipseEqualDistanceAngles, NeighbourSpacingWithinHalfOfRequested) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> axis(0.02, 0.12);
  std::uniform_real_distribution<double> exponent(0.1, 1.9);
  for (int trial = 0; trial < 40; ++trial) {
    const double a = axis(rng);
    const double b = axis(rng);
    const double e = trial == 0 ? 0.1 : trial == 1 ? 1.9 : exponent(rng);
    const double spacing = 0.002;
    const std::vector<double> t = SuperellipseEqualDistanceAngles(a, b, e, spacing);
    // Near t = pi/2 the angles cannot resolve every sample for small e (see
    // SampleEqualDistance): check the spacing where the angle is exact.
    int checked = 0;
    for (std::size_t i = 1; i < t.size(); ++i) {
      if (kPi / 2 - t[i] < 1e-12) continue;
      const double d =
          (SuperellipsePoint(a, b, e, t[i]) - SuperellipsePoint(a, b, e, t[i - 1])).norm();
      EXPECT_GT(d, 0.45 * spacing) << "e = " << e << ", i = " << i;
      EXPECT_LT(d, 1.55 * spacing) << "e = " << e << ", i = " << i;
      ++checked;
    }
    EXPECT_GT(checked, 10);
  }
}

TEST(SuperellipseEqualDistanceAngles, SampleCountMatchesArcLength) {
  // The quarter circle of radius 0.1 m is 0.157 m long: about 79 steps of 2 mm.
  const std::vector<double> t = SuperellipseEqualDistanceAngles(0.1, 0.1, 1.0, 0.002);
  EXPECT_NEAR(static_cast<double>(t.size() - 1), 0.1 * kPi / 2 / 0.002, 2.0);
}

TEST(SuperellipseEqualDistanceAngles, LargeSpacingKeepsTheEnds) {
  const std::vector<double> t = SuperellipseEqualDistanceAngles(0.01, 0.01, 1.0, 1.0);
  EXPECT_THAT(t, testing::ElementsAre(0.0, kPi / 2));
}

TEST(SuperellipseEqualDistanceAngles, ThrowsForNonPositiveInput) {
  EXPECT_THAT([] { SuperellipseEqualDistanceAngles(0.1, 0.1, 1.0, 0.0); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("spacing 0")));
  EXPECT_THROW(SuperellipseEqualDistanceAngles(-0.1, 0.1, 1.0, 0.01), std::invalid_argument);
  EXPECT_THROW(SuperellipseEqualDistanceAngles(0.1, 0.0, 1.0, 0.01), std::invalid_argument);
}

TEST(SampleEqualDistance, PointsLieOnTheSurfaceForRandomShapes) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 12; ++trial) {
    const Superquadric sq = RandomShape(rng);
    const std::vector<Eigen::Vector3d> points = SampleEqualDistance(sq, 0.004);
    ASSERT_GT(points.size(), 100u);
    for (const Eigen::Vector3d& p : points) {
      ASSERT_NEAR(sq.InsideOutside(p), 1.0, 1e-9);
      ASSERT_LT(sq.RadialDistance(p), 1e-9);
    }
  }
}

TEST(SampleEqualDistance, PointsCoverAllOctantsWithoutDuplicates) {
  const Superquadric sq(Eigen::Vector3d(0.05, 0.04, 0.06), 0.7, 1.3);
  const std::vector<Eigen::Vector3d> points = SampleEqualDistance(sq, 0.005);
  int octant_count[8] = {};
  for (const Eigen::Vector3d& p : points) {
    if (p.x() == 0 || p.y() == 0 || p.z() == 0) continue;
    ++octant_count[(p.x() > 0) + 2 * (p.y() > 0) + 4 * (p.z() > 0)];
  }
  for (int count : octant_count) EXPECT_EQ(count, octant_count[0]);
  EXPECT_GT(octant_count[0], 20);
  // No two samples closer than a small share of the spacing.
  double min_gap = 1.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = i + 1; j < points.size(); ++j) {
      min_gap = std::min(min_gap, (points[i] - points[j]).norm());
    }
  }
  EXPECT_GT(min_gap, 0.1 * 0.005);
}

// Every sample has a neighbour within about the spacing: the surface has no
// holes, also for box-like and pinched exponents.
TEST(SampleEqualDistance, NearestNeighbourWithinSpacingForExtremeExponents) {
  for (double e1 : {0.1, 1.0, 1.9}) {
    for (double e2 : {0.1, 1.0, 1.9}) {
      const Superquadric sq(Eigen::Vector3d(0.03, 0.05, 0.04), e1, e2);
      const double spacing = 0.004;
      const std::vector<Eigen::Vector3d> points = SampleEqualDistance(sq, spacing);
      double worst = 0.0;
      for (std::size_t i = 0; i < points.size(); ++i) {
        double nearest = 1.0;
        for (std::size_t j = 0; j < points.size(); ++j) {
          if (j != i) nearest = std::min(nearest, (points[i] - points[j]).norm());
        }
        worst = std::max(worst, nearest);
      }
      EXPECT_LT(worst, 1.6 * spacing) << "e1 = " << e1 << ", e2 = " << e2;
    }
  }
}

TEST(SampleEqualDistance, CountGrowsWithInverseSquareOfSpacing) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 5; ++trial) {
    const Superquadric sq = RandomShape(rng);
    const double coarse = static_cast<double>(SampleEqualDistance(sq, 0.004).size());
    const double fine = static_cast<double>(SampleEqualDistance(sq, 0.002).size());
    EXPECT_GT(fine / coarse, 3.0);
    EXPECT_LT(fine / coarse, 5.0);
  }
}

TEST(SampleEqualDistance, ThrowsForBadSpacingOrTooManyPoints) {
  const Superquadric sq(Eigen::Vector3d(0.05, 0.05, 0.05), 1.0, 1.0);
  EXPECT_THAT([&] { SampleEqualDistance(sq, -0.001); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("positive")));
  EXPECT_THAT([&] { SampleEqualDistance(sq, 1e-9); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("max_points")));
  EXPECT_THROW(SampleEqualDistance(sq, 0.001, 1000), std::invalid_argument);
}

}  // namespace
}  // namespace sqgrasp
