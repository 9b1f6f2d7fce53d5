#include "sqgrasp/geometry/plane.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

namespace sqgrasp {
namespace {

TEST(Plane, NormalisesNormalAndOffset) {
  const Plane plane(Eigen::Vector3d(0, 0, 2), -1.0);
  EXPECT_DOUBLE_EQ(plane.normal().z(), 1.0);
  EXPECT_DOUBLE_EQ(plane.offset(), -0.5);
  EXPECT_DOUBLE_EQ(plane.SignedDistance(Eigen::Vector3d(3, 4, 1.5)), 1.0);
  EXPECT_TRUE(plane.Project(Eigen::Vector3d(3, 4, 1.5)).isApprox(Eigen::Vector3d(3, 4, 0.5)));
}

TEST(Plane, ThrowsOnZeroOrNonFiniteNormal) {
  EXPECT_THAT([] { Plane(Eigen::Vector3d::Zero(), 0.0); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("non-zero")));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Plane(Eigen::Vector3d(nan, 0, 1), 0.0), std::invalid_argument);
  EXPECT_THROW(Plane(Eigen::Vector3d(0, 0, 1), nan), std::invalid_argument);
}

}  // namespace
}  // namespace sqgrasp
