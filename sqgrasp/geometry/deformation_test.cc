#include "sqgrasp/geometry/deformation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "sqgrasp/common/angles.h"

namespace sqgrasp {
namespace {

Eigen::Vector3d RandomPoint(std::mt19937_64& rng, double half_extent) {
  std::uniform_real_distribution<double> unit(-half_extent, half_extent);
  return {unit(rng), unit(rng), unit(rng)};
}

TEST(Tapering, ZeroTaperingIsIdentity) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d p = RandomPoint(rng, 0.1);
    EXPECT_EQ(ApplyTapering(p, Tapering{}, 0.05), p);
    EXPECT_EQ(InvertTapering(p, Tapering{}, 0.05), p);
  }
}

TEST(Tapering, ScalesXAndYLinearlyInZ) {
  const Tapering t{0.5, -0.25};
  const double a3 = 0.1;
  const Eigen::Vector3d p(0.02, 0.03, 0.05);
  const Eigen::Vector3d q = ApplyTapering(p, t, a3);
  EXPECT_DOUBLE_EQ(q.x(), (0.5 * 0.05 / a3 + 1.0) * 0.02);
  EXPECT_DOUBLE_EQ(q.y(), (-0.25 * 0.05 / a3 + 1.0) * 0.03);
  EXPECT_DOUBLE_EQ(q.z(), 0.05);
  // tx = ty = -1 pinches the top end z = a3 onto the axis.
  const Eigen::Vector3d top = ApplyTapering(Eigen::Vector3d(0.02, 0.03, a3), {-1.0, -1.0}, a3);
  EXPECT_NEAR(top.head<2>().norm(), 0.0, 1e-15);
}

TEST(Tapering, InvertUndoesApplyOnRandomPoints) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> factor(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Tapering t{factor(rng), factor(rng)};
    const double a3 = 0.08;
    // |z| < a3 keeps the taper factor positive.
    Eigen::Vector3d p = RandomPoint(rng, 0.07);
    const Eigen::Vector3d back = InvertTapering(ApplyTapering(p, t, a3), t, a3);
    EXPECT_LT((back - p).norm(), 1e-15);
  }
}

TEST(Tapering, ThrowsForOutOfRangeFactorsOrSemiAxis) {
  const Eigen::Vector3d p(0.01, 0.01, 0.01);
  EXPECT_THAT(
      [&] {
        ApplyTapering(p, {1.5, 0.0}, 0.1);
      },
      testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("[-1, 1]")));
  EXPECT_THROW(ApplyTapering(p, {0.0, -1.01}, 0.1), std::invalid_argument);
  EXPECT_THROW(ApplyTapering(p, {0.0, 0.0}, 0.0), std::invalid_argument);
  EXPECT_THROW(InvertTapering(p, {std::numeric_limits<double>::quiet_NaN(), 0.0}, 0.1),
               std::invalid_argument);
}

TEST(Bending, TinyCurvatureIsIdentity) {
  std::mt19937_64 rng(3);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d p = RandomPoint(rng, 0.1);
    const Bending b{1e-9, 0.7};
    EXPECT_LT((ApplyBending(p, b) - p).norm(), 1e-10);
    EXPECT_LT((InvertBending(p, b) - p).norm(), 1e-10);
  }
}

TEST(Bending, AxisPointsMapOntoCircleWithArcLengthZ) {
  for (double alpha : {0.0, 0.8, -2.5}) {
    const Bending b{4.0, alpha};
    const double radius = 1.0 / b.k;
    const Eigen::Vector3d center(radius * std::cos(alpha), radius * std::sin(alpha), 0.0);
    for (double z : {-0.3, -0.1, 0.05, 0.2, 0.5}) {
      const Eigen::Vector3d q = ApplyBending(Eigen::Vector3d(0, 0, z), b);
      EXPECT_NEAR((q - center).norm(), radius, 1e-12);
      // The bending plane contains the axis and u = (cos alpha, sin alpha).
      EXPECT_NEAR(q.x() * std::sin(alpha) - q.y() * std::cos(alpha), 0.0, 1e-12);
      // Arc length from the origin along the circle equals z.
      const Eigen::Vector3d from_center = q - center;
      const double angle = std::atan2(
          q.z(), -(from_center.x() * std::cos(alpha) + from_center.y() * std::sin(alpha)));
      EXPECT_NEAR(angle * radius, z, 1e-12);
    }
  }
}

TEST(Bending, InvertUndoesApplyOnRandomPoints) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> curvature(0.1, 5.0);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (int i = 0; i < 500; ++i) {
    const Bending b{curvature(rng), angle(rng)};
    // |r| < 0.15 < 1/k and |k z| < pi keep the bend invertible.
    const Eigen::Vector3d p = RandomPoint(rng, 0.1);
    const Eigen::Vector3d q = ApplyBending(p, b);
    EXPECT_LT((InvertBending(q, b) - p).norm(), 1e-12) << "k = " << b.k;
    EXPECT_LT((ApplyBending(InvertBending(p, b), b) - p).norm(), 1e-12);
  }
}

TEST(Bending, PreservesDistanceToBendingPlaneNormal) {
  // Motion happens only within planes parallel to the bending plane.
  std::mt19937_64 rng(5);
  const Bending b{3.0, 0.4};
  const Eigen::Vector3d across(-std::sin(b.alpha), std::cos(b.alpha), 0.0);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d p = RandomPoint(rng, 0.1);
    EXPECT_NEAR(ApplyBending(p, b).dot(across), p.dot(across), 1e-15);
  }
}

TEST(Bending, ThrowsForNonPositiveOrNonFiniteParameters) {
  const Eigen::Vector3d p(0.01, 0.01, 0.01);
  EXPECT_THAT(
      [&] {
        ApplyBending(p, {0.0, 0.0});
      },
      testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("k = 0")));
  EXPECT_THROW(ApplyBending(p, {-1.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(InvertBending(p, {1.0, std::numeric_limits<double>::infinity()}),
               std::invalid_argument);
}

}  // namespace
}  // namespace sqgrasp
