#include "sqgrasp/geometry/pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/geometry/plane.h"

namespace sqgrasp {
namespace {

Eigen::Isometry3d RandomPose(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  q.normalize();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
  return X;
}

TEST(IsRigidTransform, AcceptsRotationsAndRefusesEverythingElse) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(IsRigidTransform(RandomPose(rng)));
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() *= 2.0;  // a scale
  EXPECT_FALSE(IsRigidTransform(X));
  X = Eigen::Isometry3d::Identity();
  X.linear().col(0) *= -1.0;  // a reflection
  EXPECT_FALSE(IsRigidTransform(X));
  X = Eigen::Isometry3d::Identity();
  X.translation().x() = std::nan("");
  EXPECT_FALSE(IsRigidTransform(X));
  X = Eigen::Isometry3d::Identity();
  X.matrix()(3, 0) = 1.0;  // not affine
  EXPECT_FALSE(IsRigidTransform(X));
}

TEST(QuaternionWxyz, IsTheRotationWithNonNegativeW) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Matrix3d R = RandomPose(rng).linear();
    const Eigen::Vector4d q = QuaternionWxyz(R);
    EXPECT_GE(q[0], 0.0);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    const Eigen::Quaterniond back(q[0], q[1], q[2], q[3]);
    EXPECT_TRUE(back.toRotationMatrix().isApprox(R, 1e-12));
  }
  // A half turn about z: w = 0.
  const Eigen::Matrix3d half_turn =
      Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(QuaternionWxyz(half_turn)[0], 0.0, 1e-12);
}

TEST(TransformPlane, KeepsEveryPointsSignedDistance) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Plane plane_A(Eigen::Vector3d(0.2, -0.7, 0.6), 0.4);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Isometry3d X_BA = RandomPose(rng);
    const Plane plane_B = TransformPlane(X_BA, plane_A);
    const Eigen::Vector3d p_A(normal(rng), normal(rng), normal(rng));
    EXPECT_NEAR(plane_B.SignedDistance(X_BA * p_A), plane_A.SignedDistance(p_A), 1e-12);
    EXPECT_NEAR(plane_B.normal().norm(), 1.0, 1e-12);
  }
}

}  // namespace
}  // namespace sqgrasp
