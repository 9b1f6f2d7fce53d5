#include "sqgrasp/geometry/metrics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "sqgrasp/common/angles.h"

namespace sqgrasp {
namespace {

Eigen::Isometry3d Translation(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

Superquadric Sphere(double radius, const Eigen::Vector3d& center) {
  return Superquadric(Eigen::Vector3d::Constant(radius), 1.0, 1.0,
                      Translation(center.x(), center.y(), center.z()));
}

Superquadric RandomShape(std::mt19937_64& rng, double position_spread) {
  std::uniform_real_distribution<double> axis(0.02, 0.12);
  std::uniform_real_distribution<double> exponent(0.1, 1.9);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::Quaterniond(unit(rng), unit(rng), unit(rng), unit(rng))
                      .normalized()
                      .toRotationMatrix();
  X_WO.translation() = position_spread * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
  const Eigen::Vector3d axes(axis(rng), axis(rng), axis(rng));
  const double e1 = exponent(rng);
  const double e2 = exponent(rng);
  return Superquadric(axes, e1, e2, X_WO);
}

/// Volume of the intersection of two balls of radii r1, r2 at centre distance d.
double LensVolume(double r1, double r2, double d) {
  return kPi * std::pow(r1 + r2 - d, 2) *
         (d * d + 2 * d * r2 - 3 * r2 * r2 + 2 * d * r1 + 6 * r1 * r2 - 3 * r1 * r1) / (12 * d);
}

TEST(VolumetricIoU, NearOneForAShapeWithItself) {
  std::mt19937_64 rng(31);
  for (int trial = 0; trial < 10; ++trial) {
    const Superquadric sq = RandomShape(rng, 0.5);
    EXPECT_GT(VolumetricIoU(sq, sq), 0.98) << "trial " << trial;
    EXPECT_LE(VolumetricIoU(sq, sq), 1.0);
  }
}

TEST(VolumetricIoU, MatchesLensVolumeOfTwoSpheres) {
  const double r1 = 0.05;
  const double r2 = 0.04;
  for (double d : {0.01, 0.03, 0.05, 0.08}) {
    const double lens = LensVolume(r1, r2, d);
    const double v1 = 4.0 / 3.0 * kPi * r1 * r1 * r1;
    const double v2 = 4.0 / 3.0 * kPi * r2 * r2 * r2;
    const double expected = lens / (v1 + v2 - lens);
    const double iou = VolumetricIoU(Sphere(r1, Eigen::Vector3d::Zero()),
                                     Sphere(r2, Eigen::Vector3d(d, 0.0, 0.0)));
    EXPECT_NEAR(iou, expected, 0.01) << "d = " << d;
  }
}

TEST(VolumetricIoU, NestedSpheresGiveVolumeRatio) {
  const double iou = VolumetricIoU(Sphere(0.05, Eigen::Vector3d::Zero()),
                                   Sphere(0.025, Eigen::Vector3d(0.01, 0.0, 0.0)));
  EXPECT_NEAR(iou, 0.125, 0.01);
}

TEST(VolumetricIoU, ZeroForDisjointShapes) {
  const Superquadric a(Eigen::Vector3d(0.05, 0.05, 0.05), 0.2, 0.2);
  const Superquadric near_miss(Eigen::Vector3d(0.05, 0.05, 0.05), 0.2, 0.2,
                               Translation(0.1001, 0.0, 0.0));
  const Superquadric far(Eigen::Vector3d(0.05, 0.05, 0.05), 1.0, 1.0, Translation(5.0, 0.0, 0.0));
  EXPECT_EQ(VolumetricIoU(a, near_miss), 0.0);
  EXPECT_EQ(VolumetricIoU(a, far), 0.0);
}

TEST(VolumetricIoU, SymmetricForRandomPairs) {
  std::mt19937_64 rng(13);
  for (int trial = 0; trial < 10; ++trial) {
    const Superquadric a = RandomShape(rng, 0.04);
    const Superquadric b = RandomShape(rng, 0.04);
    const double ab = VolumetricIoU(a, b, 24);
    EXPECT_EQ(ab, VolumetricIoU(b, a, 24));
    EXPECT_GE(ab, 0.0);
    EXPECT_LE(ab, 1.0);
  }
  // Equal volumes: the tie is broken by the parameters, still symmetric.
  const Superquadric c(Eigen::Vector3d(0.03, 0.04, 0.05), 1.0, 1.0);
  const Superquadric d(Eigen::Vector3d(0.03, 0.04, 0.05), 1.0, 1.0, Translation(0.01, 0.0, 0.0));
  EXPECT_EQ(VolumetricIoU(c, d), VolumetricIoU(d, c));
}

TEST(VolumetricIoU, ThrowsForTooFewSamples) {
  const Superquadric sq(Eigen::Vector3d(0.03, 0.04, 0.05), 1.0, 1.0);
  EXPECT_THAT([&] { VolumetricIoU(sq, sq, 3); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("at least 4")));
}

TEST(ChamferDistance, ZeroForIdenticalShapes) {
  std::mt19937_64 rng(17);
  const Superquadric sq = RandomShape(rng, 0.3);
  EXPECT_EQ(ChamferDistance(sq, sq, 0.002), 0.0);
}

// The same surface written with swapped semi-axes and a quarter turn is
// sampled at other points: the distance stays below the spacing.
TEST(ChamferDistance, SmallForTheSameSurfaceSampledDifferently) {
  const double spacing = 0.002;
  const Superquadric a(Eigen::Vector3d(0.04, 0.06, 0.05), 0.6, 1.4);
  Eigen::Isometry3d quarter_turn = Eigen::Isometry3d::Identity();
  quarter_turn.linear() = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Superquadric b(Eigen::Vector3d(0.06, 0.04, 0.05), 0.6, 1.4, quarter_turn);
  const double chamfer = ChamferDistance(a, b, spacing);
  EXPECT_GT(chamfer, 0.0);
  EXPECT_LT(chamfer, spacing / 2);
}

TEST(ChamferDistance, ConcentricSpheresGiveRadiusDifference) {
  const double r = 0.05;
  for (double delta : {0.005, 0.01}) {
    const double chamfer = ChamferDistance(Sphere(r, Eigen::Vector3d::Zero()),
                                           Sphere(r + delta, Eigen::Vector3d::Zero()), 0.002);
    EXPECT_NEAR(chamfer, delta, 0.0005) << "delta = " << delta;
  }
}

TEST(ChamferDistance, SymmetricAndGrowsWithTranslation) {
  const Superquadric a(Eigen::Vector3d(0.04, 0.03, 0.05), 0.5, 1.0);
  const Superquadric b(Eigen::Vector3d(0.04, 0.03, 0.05), 0.5, 1.0, Translation(0.3, 0.0, 0.0));
  const double ab = ChamferDistance(a, b, 0.003);
  EXPECT_DOUBLE_EQ(ab, ChamferDistance(b, a, 0.003));
  // Far apart, every nearest neighbour is at least the gap between the shapes.
  EXPECT_GT(ab, 0.3 - 2 * 0.04);
}

TEST(ChamferDistance, ThrowsForNonPositiveSpacing) {
  const Superquadric sq(Eigen::Vector3d(0.03, 0.04, 0.05), 1.0, 1.0);
  EXPECT_THAT([&] { ChamferDistance(sq, sq, 0.0); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("ChamferDistance")));
}

}  // namespace
}  // namespace sqgrasp
