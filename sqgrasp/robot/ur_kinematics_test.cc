#include "sqgrasp/robot/ur_kinematics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sqgrasp/common/angles.h"

namespace sqgrasp {
namespace {

double PoseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

// Distance between joint vectors with every joint compared modulo 2π (UR
// joints have ±2π limits, so q and q ± 2π are the same configuration).
double JointDistanceModulo2Pi(const JointVector6& a, const JointVector6& b) {
  double worst = 0.0;
  for (int j = 0; j < 6; ++j) {
    worst = std::max(worst, std::abs(std::remainder(a[j] - b[j], 2.0 * kPi)));
  }
  return worst;
}

TEST(UrForwardKinematics, ZeroConfigurationMatchesTheDhTable) {
  // At q = 0 the UR5 is stretched out along −x (a2, a3 < 0), the flange at
  // (a2 + a3, −(d4 + d6), d1 − d5), pointing along −y.
  const UrParameters ur = Ur5Parameters();
  const Eigen::Isometry3d X = UrForwardKinematics(ur, JointVector6::Zero());
  EXPECT_NEAR(X.translation().x(), ur.a2 + ur.a3, 1e-12);
  EXPECT_NEAR(X.translation().y(), -(ur.d4 + ur.d6), 1e-12);
  EXPECT_NEAR(X.translation().z(), ur.d1 - ur.d5, 1e-12);
  EXPECT_NEAR(X.linear().col(2).y(), -1.0, 1e-12);
}

// FK∘IK round trips on 10,000 seeded random in-limit configurations of each
// arm: every solution reproduces the pose to 1e-9 and the original
// configuration is among them (modulo 2π).
void CheckRoundTrips(const UrParameters& ur, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-2.0 * kPi, 2.0 * kPi);
  int found = 0, total = 0;
  double worst_error = 0.0;
  for (int trial = 0; trial < 10000; ++trial) {
    JointVector6 q;
    for (int j = 0; j < 6; ++j) q[j] = angle(rng);
    const Eigen::Isometry3d X = UrForwardKinematics(ur, q);
    const std::vector<JointVector6> solutions = UrInverseKinematics(ur, X);
    ASSERT_FALSE(solutions.empty()) << "trial " << trial;
    EXPECT_LE(solutions.size(), 8u);
    double nearest = 1e9;
    for (const JointVector6& s : solutions) {
      const double error = PoseError(UrForwardKinematics(ur, s), X);
      worst_error = std::max(worst_error, error);
      EXPECT_LT(error, 1e-9) << "trial " << trial;
      nearest = std::min(nearest, JointDistanceModulo2Pi(s, q));
      for (int j = 0; j < 6; ++j) {
        EXPECT_GE(s[j], ur.lower[j]);
        EXPECT_LE(s[j], ur.upper[j]);
      }
    }
    found += nearest < 1e-6;
    ++total;
  }
  // Random configurations are generic: none is at the wrist singularity.
  EXPECT_EQ(found, total) << "worst pose error " << worst_error;
}

TEST(UrInverseKinematics, Ur5RoundTripsOn10000RandomConfigurations) {
  CheckRoundTrips(Ur5Parameters(), 1);
}

TEST(UrInverseKinematics, Ur5eRoundTripsOn10000RandomConfigurations) {
  CheckRoundTrips(Ur5eParameters(), 2);
}

TEST(UrInverseKinematics, GenericPosesHaveEightSolutions) {
  const UrParameters ur = Ur5Parameters();
  JointVector6 q;
  q << 0.3, -1.2, 1.4, -0.8, 1.1, 0.5;
  EXPECT_EQ(UrInverseKinematics(ur, UrForwardKinematics(ur, q)).size(), 8u);
}

TEST(UrInverseKinematics, UnreachablePoseHasNoSolution) {
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(2.0, 0.0, 0.3);  // beyond the 0.85 m reach
  EXPECT_TRUE(UrInverseKinematics(Ur5Parameters(), far).empty());
}

TEST(UrInverseKinematics, JointLimitsDropSolutions) {
  UrParameters ur = Ur5Parameters();
  JointVector6 q;
  q << 0.3, -1.2, 1.4, -0.8, 1.1, 0.5;
  const Eigen::Isometry3d X = UrForwardKinematics(ur, q);
  // The elbow limited to [0, π]: the other elbow branch (q3 < 0, or q3 + 2π
  // > π) is dropped, and with ±2π limits it would be kept, shifted by 2π.
  ur.lower[2] = 0.0;
  ur.upper[2] = kPi;
  const std::vector<JointVector6> solutions = UrInverseKinematics(ur, X);
  ASSERT_EQ(solutions.size(), 4u);
  for (const JointVector6& s : solutions) {
    EXPECT_GE(s[2], 0.0);
    EXPECT_LE(s[2], kPi);
    EXPECT_LT(PoseError(UrForwardKinematics(ur, s), X), 1e-9);
  }
}

TEST(UrParameters, ValidateRejectsDegenerateTables) {
  UrParameters ur = Ur5Parameters();
  EXPECT_NO_THROW(ur.Validate());
  ur.a2 = 0.0;
  EXPECT_THROW(ur.Validate(), std::invalid_argument);
  ur = Ur5Parameters();
  ur.lower[0] = 1.0;
  ur.upper[0] = 0.0;
  EXPECT_THROW(ur.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace sqgrasp
