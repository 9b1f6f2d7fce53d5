#include "sqgrasp/geometry/supertoroid.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "sqgrasp/common/angles.h"

namespace sqgrasp {
namespace {

TEST(Supertoroid, ParametricPointsLieOnTheImplicitSurface) {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> axis(0.01, 0.1);
  std::uniform_real_distribution<double> hole(1.0, 4.0);
  std::uniform_real_distribution<double> exponent(0.1, 2.0);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (int trial = 0; trial < 50; ++trial) {
    const Supertoroid toroid(Eigen::Vector3d(axis(rng), axis(rng), axis(rng)), hole(rng),
                             exponent(rng), exponent(rng));
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector3d p = toroid.SurfacePointO(angle(rng), angle(rng));
      EXPECT_NEAR(toroid.InsideOutsideO(p), 1.0, 1e-9);
    }
  }
}

TEST(Supertoroid, HoleCentreIsOutsideAndTubeCentreInside) {
  const Supertoroid toroid(Eigen::Vector3d(0.02, 0.03, 0.01), 2.5, 0.8, 1.2);
  EXPECT_GT(toroid.InsideOutsideO(Eigen::Vector3d::Zero()), 1.0);
  EXPECT_GT(toroid.InsideOutsideO(Eigen::Vector3d(0.0, 0.0, 0.005)), 1.0);
  // The tube's centre-line passes through (a1 a4, 0, 0) and (0, a2 a4, 0).
  EXPECT_LT(toroid.InsideOutsideO(Eigen::Vector3d(0.05, 0.0, 0.0)), 1e-12);
  EXPECT_LT(toroid.InsideOutsideO(Eigen::Vector3d(0.0, 0.075, 0.001)), 1.0);
  // Far points do not overflow into NaN.
  EXPECT_GT(toroid.InsideOutsideO(Eigen::Vector3d(1e3, -2e3, 5e2)), 1.0);
}

TEST(Supertoroid, ExtentsMatchSemiAxesAndHole) {
  const double a4 = 2.0;
  const Supertoroid toroid(Eigen::Vector3d(0.02, 0.03, 0.01), a4, 1.0, 1.0);
  // Outer and inner equator radii a1(a4 ± 1), top of the tube at a3.
  EXPECT_NEAR(toroid.InsideOutsideO(Eigen::Vector3d(0.02 * (a4 + 1), 0, 0)), 1.0, 1e-12);
  EXPECT_NEAR(toroid.InsideOutsideO(Eigen::Vector3d(0.02 * (a4 - 1), 0, 0)), 1.0, 1e-12);
  EXPECT_NEAR(toroid.InsideOutsideO(Eigen::Vector3d(0.02 * a4, 0, 0.01)), 1.0, 1e-12);
  EXPECT_NEAR(toroid.InsideOutsideO(Eigen::Vector3d(0, 0.03 * (a4 + 1), 0)), 1.0, 1e-12);
}

TEST(Supertoroid, ThrowsForInvalidParameters) {
  const Eigen::Vector3d axes(0.02, 0.03, 0.01);
  EXPECT_THAT([&] { Supertoroid(axes, 0.0, 1.0, 1.0); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("a4 = 0")));
  EXPECT_THROW(Supertoroid(Eigen::Vector3d(0.02, -0.03, 0.01), 2.0, 1.0, 1.0),
               std::invalid_argument);
  EXPECT_THROW(Supertoroid(axes, 2.0, 0.05, 1.0), std::invalid_argument);
  EXPECT_THROW(Supertoroid(axes, 2.0, 1.0, 2.5), std::invalid_argument);
  EXPECT_THROW(Supertoroid(axes, std::numeric_limits<double>::quiet_NaN(), 1.0, 1.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace sqgrasp
