#include "sqgrasp/robot/panda_kinematics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <sstream>

#include "sqgrasp/common/angles.h"

namespace sqgrasp {
namespace {

double PoseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

double MaxJointDifference(const JointVector7& a, const JointVector7& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

JointVector7 RandomConfiguration(const PandaParameters& panda, std::mt19937_64& rng) {
  JointVector7 q;
  for (int j = 0; j < 7; ++j) {
    q[j] = std::uniform_real_distribution<double>(panda.lower[j], panda.upper[j])(rng);
  }
  return q;
}

// The modified-DH chain built from elementary 4×4 matrices, independently of
// the library: joint i's row (a(i−1), d(i), α(i−1)) gives
// RotX(α) TransX(a) RotZ(q_i) TransZ(d); the flange is TransZ(0.107) after
// frame 7. Returns frames 0–7 and the flange.
std::array<Eigen::Matrix4d, 9> ReferenceFrames(const JointVector7& q) {
  auto rot_x = [](double angle) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.block<3, 3>(0, 0) = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix();
    return m;
  };
  auto rot_z = [](double angle) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.block<3, 3>(0, 0) = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return m;
  };
  auto trans = [](int axis, double length) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m(axis, 3) = length;
    return m;
  };
  const double table[7][3] = {{0.0, 0.333, 0.0},          {0.0, 0.0, -kPi / 2},
                              {0.0, 0.316, kPi / 2},      {0.0825, 0.0, kPi / 2},
                              {-0.0825, 0.384, -kPi / 2}, {0.0, 0.0, kPi / 2},
                              {0.088, 0.0, kPi / 2}};
  std::array<Eigen::Matrix4d, 9> frames;
  frames[0] = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 7; ++i) {
    frames[i + 1] = frames[i] * rot_x(table[i][2]) * trans(0, table[i][0]) * rot_z(q[i]) *
                    trans(2, table[i][1]);
  }
  frames[8] = frames[7] * trans(2, 0.107);
  return frames;
}

void ExpectInLimitsAndFinite(const PandaParameters& panda, const JointVector7& q) {
  ASSERT_TRUE(q.allFinite());
  for (int j = 0; j < 7; ++j) {
    EXPECT_GE(q[j], panda.lower[j]) << "joint " << j + 1;
    EXPECT_LE(q[j], panda.upper[j]) << "joint " << j + 1;
  }
}

TEST(PandaForwardKinematics, ZeroConfigurationMatchesTheDhTable) {
  // At q = 0 the arm stands upright: the shoulder–elbow offsets a3 and a4
  // cancel, a6 = 0.088 puts the flange at x = 0.088, and frame 7 is turned
  // by π about x, so the flange points down:
  // z = 0.333 + 0.316 + 0.384 − 0.107 = 0.926.
  const Eigen::Isometry3d X_BF =
      PandaForwardKinematics(PandaDefaultParameters(), JointVector7::Zero());
  EXPECT_NEAR(X_BF.translation().x(), 0.088, 1e-12);
  EXPECT_NEAR(X_BF.translation().y(), 0.0, 1e-12);
  EXPECT_NEAR(X_BF.translation().z(), 0.926, 1e-12);
  const Eigen::Matrix3d expected = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  EXPECT_LT((X_BF.linear() - expected).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(PandaForwardKinematics, MatchesAProductOfModifiedDhMatrices) {
  const PandaParameters panda = PandaDefaultParameters();
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 1000; ++trial) {
    const JointVector7 q = RandomConfiguration(panda, rng);
    const std::array<Eigen::Isometry3d, 9> X = PandaFramePoses(panda, q);
    const std::array<Eigen::Matrix4d, 9> reference = ReferenceFrames(q);
    for (int i = 0; i < 9; ++i) {
      EXPECT_LT((X[i].matrix() - reference[i]).cwiseAbs().maxCoeff(), 1e-12)
          << "frame " << i << ", trial " << trial;
    }
    EXPECT_EQ(PoseError(PandaForwardKinematics(panda, q), X[8]), 0.0);
  }
}

// FK∘IK round trips on 10,000 seeded random in-limit configurations, solved
// with their own q7: every solution is finite, inside the limits, distinct
// from the others and reproduces the pose to 1e-9; the original configuration
// is among them. No configuration is skipped (random draws do not land within
// rounding distance of a singularity). The solution counts are printed.
TEST(PandaInverseKinematics, RoundTripsOn10000RandomConfigurations) {
  const PandaParameters panda = PandaDefaultParameters();
  std::mt19937_64 rng(7);
  constexpr int kTrials = 10000;
  std::array<int, 9> histogram{};
  // Configurations near full extension, where the second elbow root
  // −0.9340 − q4 is inside q4's limits too.
  const double q4_extended = std::atan2(panda.d3, panda.a3) - std::atan2(panda.d5, panda.a4);
  int two_elbow_roots = 0, found = 0, consistent = 0;
  double worst_error = 0.0, worst_joint = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const JointVector7 q = RandomConfiguration(panda, rng);
    const Eigen::Isometry3d X_BF = PandaForwardKinematics(panda, q);
    const std::vector<JointVector7> solutions = PandaInverseKinematics(panda, X_BF, q[6]);
    ASSERT_LE(solutions.size(), 8u);
    ++histogram[solutions.size()];
    two_elbow_roots += 2.0 * q4_extended - q[3] <= panda.upper[3];
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < solutions.size(); ++i) {
      const JointVector7& s = solutions[i];
      ExpectInLimitsAndFinite(panda, s);
      EXPECT_EQ(s[6], q[6]);
      const double error = PoseError(PandaForwardKinematics(panda, s), X_BF);
      worst_error = std::max(worst_error, error);
      EXPECT_LT(error, 1e-9) << "trial " << trial << ", solution " << i;
      nearest = std::min(nearest, MaxJointDifference(s, q));
      for (std::size_t k = 0; k < i; ++k) {
        EXPECT_GT(MaxJointDifference(s, solutions[k]), 1e-9) << "trial " << trial;
      }
    }
    EXPECT_LT(nearest, 1e-6) << "trial " << trial << ": the original configuration is missing";
    if (nearest < 1e-6) {
      ++found;
      worst_joint = std::max(worst_joint, nearest);
    }
    // The solution set is a property of the pose: solving again from any
    // member gives as many solutions (checked on the first 1,000).
    if (trial < 1000) {
      bool same = true;
      for (const JointVector7& s : solutions) {
        same =
            same && PandaInverseKinematics(panda, PandaForwardKinematics(panda, s), q[6]).size() ==
                        solutions.size();
      }
      consistent += same;
    }
  }
  std::ostringstream report;
  report << "Panda IK solution counts over " << kTrials << " random configurations (q7 given):";
  for (int n = 1; n <= 8; ++n) report << " " << n << ":" << histogram[n];
  report << "; " << two_elbow_roots << " with both elbow roots in q4's limits; worst pose error "
         << worst_error << ", worst joint difference to the original " << worst_joint;
  std::cout << report.str() << std::endl;
  RecordProperty("solution_counts", report.str());
  EXPECT_EQ(histogram[0], 0);
  EXPECT_EQ(found, kTrials);
  EXPECT_EQ(consistent, 1000);
  EXPECT_GT(histogram[8], 0) << "the Panda's limits admit all eight branches";
}

// With every limit but q4's widened to [−π, π], the 2 (q4) × 2 (q6) × 2
// (shoulder) branches all appear near full extension and 4 elsewhere (the
// second q4 root, −0.9340 − q4, leaves q4's range); the Panda's own limits
// keep a subset of them.
TEST(PandaInverseKinematics, BranchCountsAreEightNearExtensionAndFourElsewhere) {
  const PandaParameters panda = PandaDefaultParameters();
  PandaParameters wide = panda;
  wide.lower = JointVector7::Constant(-kPi);
  wide.upper = JointVector7::Constant(kPi);
  wide.lower[3] = -kPi;  // w = a4 + a3 cos q4 + d3 sin q4 < 0 on [−π, 0)
  wide.upper[3] = -1e-3;
  ASSERT_NO_THROW(wide.Validate());
  JointVector7 extended, bent;
  extended << 0.8, 0.5, -0.4, -0.5, 0.3, 1.4, 0.2;
  bent << 0.3, 0.4, -0.2, -2.0, 0.5, 1.8, 0.7;
  for (const auto& [q, expected] : {std::make_pair(extended, 8u), std::make_pair(bent, 4u)}) {
    const Eigen::Isometry3d X_BF = PandaForwardKinematics(panda, q);
    const std::vector<JointVector7> all = PandaInverseKinematics(wide, X_BF, q[6]);
    ASSERT_EQ(all.size(), expected) << q.transpose();
    std::size_t inside = 0;
    for (std::size_t i = 0; i < all.size(); ++i) {
      EXPECT_LT(PoseError(PandaForwardKinematics(panda, all[i]), X_BF), 1e-9);
      for (std::size_t k = 0; k < i; ++k) EXPECT_GT(MaxJointDifference(all[i], all[k]), 1e-3);
      inside += ((all[i].array() >= panda.lower.array()) && (all[i].array() <= panda.upper.array()))
                    .all();
    }
    EXPECT_EQ(PandaInverseKinematics(panda, X_BF, q[6]).size(), inside) << q.transpose();
  }
}

TEST(PandaInverseKinematics, UnreachablePoseHasNoSolution) {
  const PandaParameters panda = PandaDefaultParameters();
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(2.0, 0.0, 0.3);  // beyond the 1.2 m reach
  for (const double q7 : {-2.5, -1.0, 0.0, 0.785, 2.0}) {
    EXPECT_TRUE(PandaInverseKinematics(panda, far, q7).empty()) << q7;
    // Wrist centre (frame 6) on the shoulder: closer than the elbow's
    // shortest shoulder–wrist distance | |P| − |Q| | = 0.066 m.
    Eigen::Matrix4d X_B6 = Eigen::Matrix4d::Identity();
    X_B6(2, 3) = panda.d1;
    JointVector7 q = JointVector7::Zero();
    q[6] = q7;
    const std::array<Eigen::Matrix4d, 9> frames = ReferenceFrames(q);
    const Eigen::Isometry3d folded(X_B6 * frames[6].inverse() * frames[8]);
    EXPECT_TRUE(PandaInverseKinematics(panda, folded, q7).empty()) << q7;
  }
  EXPECT_TRUE(PandaInverseKinematicsSweep(panda, far, 36).empty());
}

TEST(PandaInverseKinematics, Q7OutsideItsLimitsOrNonFiniteInputHasNoSolution) {
  const PandaParameters panda = PandaDefaultParameters();
  JointVector7 q;
  q << 0.3, 0.4, -0.2, -2.0, 0.5, 1.8, 0.7;
  const Eigen::Isometry3d X_BF = PandaForwardKinematics(panda, q);
  ASSERT_FALSE(PandaInverseKinematics(panda, X_BF, q[6]).empty());
  for (const double q7 : {2.9, -2.9, 10.0, std::numeric_limits<double>::quiet_NaN(),
                          std::numeric_limits<double>::infinity()}) {
    EXPECT_TRUE(PandaInverseKinematics(panda, X_BF, q7).empty()) << q7;
  }
  Eigen::Isometry3d broken = X_BF;
  broken.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(PandaInverseKinematics(panda, broken, q[6]).empty());
}

TEST(PandaInverseKinematics, SweepSolutionsReproduceThePose) {
  const PandaParameters panda = PandaDefaultParameters();
  std::mt19937_64 rng(13);
  for (int trial = 0; trial < 100; ++trial) {
    const JointVector7 q = RandomConfiguration(panda, rng);
    const Eigen::Isometry3d X_BF = PandaForwardKinematics(panda, q);
    const std::vector<JointVector7> solutions = PandaInverseKinematicsSweep(panda, X_BF, 36);
    double previous_q7 = panda.lower[6];
    for (const JointVector7& s : solutions) {
      ExpectInLimitsAndFinite(panda, s);
      EXPECT_LT(PoseError(PandaForwardKinematics(panda, s), X_BF), 1e-9) << "trial " << trial;
      // q7 on the grid of 36 samples, in increasing order.
      const double step = (panda.upper[6] - panda.lower[6]) / 35.0;
      const double index = (s[6] - panda.lower[6]) / step;
      EXPECT_NEAR(index, std::round(index), 1e-9);
      EXPECT_GE(s[6], previous_q7);
      previous_q7 = s[6];
    }
  }
}

TEST(PandaInverseKinematics, SweepSamplesBothEndsAndRejectsTooFewSamples) {
  const PandaParameters panda = PandaDefaultParameters();
  JointVector7 q;
  q << 0.3, 0.4, -0.2, -2.0, 0.5, 1.8, panda.upper[6];
  const Eigen::Isometry3d X_BF = PandaForwardKinematics(panda, q);
  const std::vector<JointVector7> solutions = PandaInverseKinematicsSweep(panda, X_BF, 2);
  bool original = false;
  for (const JointVector7& s : solutions) {
    EXPECT_TRUE(s[6] == panda.lower[6] || s[6] == panda.upper[6]);
    original = original || MaxJointDifference(s, q) < 1e-9;
  }
  EXPECT_TRUE(original);
  try {
    PandaInverseKinematicsSweep(panda, X_BF, 1);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "PandaInverseKinematicsSweep(): q7_samples is 1; at least 2 are needed (both ends "
                 "of q7's limits are sampled).");
  }
  EXPECT_THROW(PandaInverseKinematicsSweep(panda, X_BF, -3), std::invalid_argument);
}

// At q2 = 0 the axes of joints 1 and 3 coincide and only q1 + q3 is
// determined: one solution of that family is reported, with q1 = q3.
TEST(PandaInverseKinematics, ShoulderSingularitySplitsQ1PlusQ3Evenly) {
  const PandaParameters panda = PandaDefaultParameters();
  for (const double sum : {-2.0, 0.4, 1.1, 3.0}) {
    JointVector7 q;
    q << sum - 0.2, 0.0, 0.2, -1.6, 0.8, 2.0, -0.4;
    const Eigen::Isometry3d X_BF = PandaForwardKinematics(panda, q);
    const std::vector<JointVector7> solutions = PandaInverseKinematics(panda, X_BF, q[6]);
    bool family = false;
    for (const JointVector7& s : solutions) {
      ExpectInLimitsAndFinite(panda, s);
      EXPECT_LT(PoseError(PandaForwardKinematics(panda, s), X_BF), 1e-9) << sum;
      if (s[1] == 0.0) {
        EXPECT_NEAR(s[0], s[2], 1e-12);
        EXPECT_NEAR(std::remainder(s[0] + s[2] - sum, 2.0 * kPi), 0.0, 1e-9);
        family = family || (s.tail<4>() - q.tail<4>()).cwiseAbs().maxCoeff() < 1e-9;
      }
    }
    EXPECT_TRUE(family) << sum;
  }
  // Just off the singularity: the generic branches (q2 = 1e-8) or the
  // singular one (q2 = 1e-12, within kShoulderSingular), all exact to 1e-9.
  for (const double q2 : {1e-6, 1e-8, 1e-12, -1e-12}) {
    JointVector7 q;
    q << 0.5, q2, -0.3, -1.6, 0.8, 2.0, -0.4;
    const Eigen::Isometry3d X_BF = PandaForwardKinematics(panda, q);
    const std::vector<JointVector7> solutions = PandaInverseKinematics(panda, X_BF, q[6]);
    ASSERT_FALSE(solutions.empty()) << q2;
    for (const JointVector7& s : solutions) {
      ExpectInLimitsAndFinite(panda, s);
      EXPECT_LT(PoseError(PandaForwardKinematics(panda, s), X_BF), 1e-9) << q2;
    }
  }
}

// q5 = ±π/2 makes the two q6 roots a double root, and full extension
// (q4 = atan2(d3, a3) − atan2(d5, a4)) the two q4 roots: the original is
// still found, and nothing is NaN.
TEST(PandaInverseKinematics, DoubleRootsOfQ4AndQ6AreSolved) {
  const PandaParameters panda = PandaDefaultParameters();
  const double q4_extended = std::atan2(panda.d3, panda.a3) - std::atan2(panda.d5, panda.a4);
  std::vector<JointVector7> cases;
  JointVector7 q;
  q << 0.3, 0.7, -0.5, -1.2, kPi / 2, 1.0, 0.6;
  cases.push_back(q);
  q[4] = -kPi / 2;
  cases.push_back(q);
  q << 0.3, 0.7, -0.5, q4_extended, 0.9, 1.0, 0.6;
  cases.push_back(q);
  q[4] = kPi / 2;  // both at once
  cases.push_back(q);
  for (const JointVector7& c : cases) {
    const Eigen::Isometry3d X_BF = PandaForwardKinematics(panda, c);
    const std::vector<JointVector7> solutions = PandaInverseKinematics(panda, X_BF, c[6]);
    double nearest = std::numeric_limits<double>::infinity();
    for (const JointVector7& s : solutions) {
      ExpectInLimitsAndFinite(panda, s);
      EXPECT_LT(PoseError(PandaForwardKinematics(panda, s), X_BF), 1e-9) << c.transpose();
      nearest = std::min(nearest, MaxJointDifference(s, c));
    }
    // Each double root alone costs √ε ≈ 1e-8 rad; both at once (the last
    // case) compound to ε^(1/4) ≈ 1e-4 rad, the pose still exact.
    EXPECT_LT(nearest, &c == &cases.back() ? 1e-3 : 1e-6) << c.transpose();
  }
}

TEST(PandaParameters, ValidateRejectsTablesTheSolverCannotHandle) {
  PandaParameters panda = PandaDefaultParameters();
  EXPECT_NO_THROW(panda.Validate());
  panda.d5 = 0.3;
  try {
    panda.Validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'panda': d5 = 0.3 is not above hypot(a3, d3)"),
              std::string::npos)
        << e.what();
  }
  panda = PandaDefaultParameters();
  panda.lower[1] = 1.0;
  panda.upper[1] = 0.0;
  EXPECT_THROW(panda.Validate(), std::invalid_argument);
  panda = PandaDefaultParameters();
  panda.a6 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(panda.Validate(), std::invalid_argument);
  // With q4 up to 3.0 the chain S–W can lie along joint 5's axis (at q4 ≈ 2.63).
  panda = PandaDefaultParameters();
  panda.upper[3] = 3.0;
  EXPECT_THROW(panda.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace sqgrasp
