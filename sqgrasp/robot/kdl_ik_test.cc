#include "sqgrasp/robot/kdl_ik.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <thread>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/testing/random_joints.h"

namespace sqgrasp {
namespace {

using ::testing::HasSubstr;

const std::string kRobots = SQGRASP_ROBOTS_DIR;

KinematicChain Ur5() {
  return KinematicChain::LoadUrdf(kRobots + "/ur5.urdf", "base_link", "flange");
}

KinematicChain Panda() {
  return KinematicChain::LoadUrdf(kRobots + "/panda.urdf", "panda_link0", "panda_link8");
}

Eigen::VectorXd RandomInLimits(const KinematicChain& chain, std::mt19937_64* rng) {
  return test::RandomInLimits(chain.lower(), chain.upper(), rng);
}

// The tip pose of a generic UR5 configuration (no joint at a singularity).
Eigen::Isometry3d GenericPose(const KdlIkSolver& solver) {
  Eigen::VectorXd q(6);
  q << 0.3, -1.2, 1.4, -0.8, 1.1, 0.5;
  return solver.chain().TipPose(q);
}

// IK for the tool at p_BT with the base's orientation.
std::vector<Eigen::VectorXd> SolveAt(const KdlIkSolver& solver, const Eigen::Vector3d& p_BT,
                                     KdlIkSummary* summary) {
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();
  X_BT.translation() = p_BT;
  return solver.Solve(X_BT, nullptr, summary);
}

void ExpectReproducesPoseInLimits(const KinematicChain& chain, const Eigen::VectorXd& q,
                                  const Eigen::Isometry3d& X_BT) {
  const Eigen::Isometry3d X = chain.TipPose(q);
  EXPECT_LT((X.translation() - X_BT.translation()).norm(), 1e-6);
  EXPECT_LT(Eigen::AngleAxisd(X_BT.linear().transpose() * X.linear()).angle(), 1e-6);
  EXPECT_TRUE((q.array() >= chain.lower().array()).all()) << q.transpose();
  EXPECT_TRUE((q.array() <= chain.upper().array()).all()) << q.transpose();
}

// Targets are the tips of random in-limit configurations, so every one is
// reachable; KDL's local solver still misses some within its restarts.
double SuccessRate(const KinematicChain& chain, unsigned seed) {
  const KdlIkSolver solver(chain);
  std::mt19937_64 rng(seed);
  int solved = 0, starts = 0;
  const int kTargets = 1000;
  for (int trial = 0; trial < kTargets; ++trial) {
    const Eigen::Isometry3d X_BT = chain.TipPose(RandomInLimits(chain, &rng));
    KdlIkSummary summary;
    const std::vector<Eigen::VectorXd> solutions = solver.Solve(X_BT, nullptr, &summary);
    EXPECT_LE(solutions.size(), 1u);
    for (const Eigen::VectorXd& q : solutions) ExpectReproducesPoseInLimits(chain, q, X_BT);
    EXPECT_EQ(summary.termination,
              solutions.empty() ? KdlIkTermination::kStartsExhausted : KdlIkTermination::kSolved);
    solved += !solutions.empty();
    starts += summary.starts;
  }
  const double rate = static_cast<double>(solved) / kTargets;
  std::cout << chain.link_names().back() << ": KDL LMA solved " << 100.0 * rate << " % of "
            << kTargets << " reachable targets, " << static_cast<double>(starts) / kTargets
            << " starts per target\n";
  return rate;
}

TEST(KdlIkSolver, Ur5SolvesReachableTargets) {
  // Measured: 100 % with the default options (1.2 starts per target).
  EXPECT_GE(SuccessRate(Ur5(), 21), 0.99);
}

TEST(KdlIkSolver, PandaSolvesReachableTargets) {
  // Measured: 99.5 % with the default options (2.8 starts per target); the
  // misses converge outside the joint limits (LMA ignores them) on every start.
  EXPECT_GE(SuccessRate(Panda(), 22), 0.98);
}

TEST(KdlIkSolver, SeedAtTheSolutionConvergesAtOnce) {
  for (const KinematicChain& chain : {Ur5(), Panda()}) {
    const KdlIkSolver solver(chain);
    std::mt19937_64 rng(23);
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::VectorXd q = RandomInLimits(chain, &rng);
      KdlIkSummary summary;
      const std::vector<Eigen::VectorXd> solutions = solver.Solve(chain.TipPose(q), &q, &summary);
      ASSERT_EQ(solutions.size(), 1u);
      EXPECT_LT((solutions[0] - q).cwiseAbs().maxCoeff(), 1e-9);
      EXPECT_EQ(summary.starts, 1);
      EXPECT_EQ(summary.iterations, 0);
    }
  }
}

TEST(KdlIkSolver, UnreachableTargetIsRejectedByThePrefilter) {
  const KdlIkSolver solver(Ur5());
  KdlIkSummary summary;
  EXPECT_TRUE(SolveAt(solver, Eigen::Vector3d(2.0, 0.0, 0.3), &summary).empty());
  EXPECT_EQ(summary.termination, KdlIkTermination::kOutsideReachSphere);
  EXPECT_EQ(summary.starts, 0);
  EXPECT_THAT(summary.Message(), HasSubstr("target outside the reach sphere: 0 solution(s)"));
}

TEST(KdlIkSolver, UnreachableTargetInsideTheSphereExhaustsTheStarts) {
  // 1.1 m up: inside the 1.19 m bound but beyond the arm's real reach.
  KdlIkOptions options;
  options.restarts = 4;
  const KdlIkSolver solver(Ur5(), options);
  KdlIkSummary summary;
  EXPECT_TRUE(SolveAt(solver, Eigen::Vector3d(0.0, 0.0, 1.1), &summary).empty());
  EXPECT_EQ(summary.termination, KdlIkTermination::kStartsExhausted);
  EXPECT_EQ(summary.starts, 4);
  EXPECT_EQ(summary.not_converged, 4);
}

TEST(KdlIkSolver, FindsSeveralDistinctSolutions) {
  KdlIkOptions options;
  options.max_solutions = 8;
  options.restarts = 200;
  const KdlIkSolver solver(Ur5(), options);
  const Eigen::Isometry3d X_BT = GenericPose(solver);
  KdlIkSummary summary;
  const std::vector<Eigen::VectorXd> solutions = solver.Solve(X_BT, nullptr, &summary);
  // The UR5 has 8 configurations for a generic pose (ur_kinematics.h).
  EXPECT_EQ(solutions.size(), 8u) << summary.Message();
  for (std::size_t a = 0; a < solutions.size(); ++a) {
    ExpectReproducesPoseInLimits(solver.chain(), solutions[a], X_BT);
    for (std::size_t b = 0; b < a; ++b) {
      double apart = 0.0;
      for (int j = 0; j < 6; ++j) {
        apart =
            std::max(apart, std::abs(std::remainder(solutions[a][j] - solutions[b][j], 2.0 * kPi)));
      }
      EXPECT_GT(apart, 1e-6);
    }
  }
}

TEST(KdlIkSolver, AcceptSkipsSolutionsTheCallerTurnsDown) {
  KdlIkOptions options;
  options.restarts = 200;
  const KdlIkSolver solver(Ur5(), options);
  const Eigen::Isometry3d X_BT = GenericPose(solver);
  // Only the elbow-down branch of the original (its q3 sign) is accepted.
  KdlIkSummary summary;
  const std::vector<Eigen::VectorXd> solutions =
      solver.Solve(X_BT, nullptr, &summary, [](const Eigen::VectorXd& s) { return s[2] < 0.0; });
  ASSERT_EQ(solutions.size(), 1u) << summary.Message();
  EXPECT_LT(solutions[0][2], 0.0);
  ExpectReproducesPoseInLimits(solver.chain(), solutions[0], X_BT);
  // Nothing accepted: every start is tried and each new solution turned down.
  const std::vector<Eigen::VectorXd> none =
      solver.Solve(X_BT, nullptr, &summary, [](const Eigen::VectorXd&) { return false; });
  EXPECT_TRUE(none.empty());
  EXPECT_EQ(summary.termination, KdlIkTermination::kStartsExhausted);
  EXPECT_GT(summary.rejected, 0);
}

// Oblique, negative and coordinate axes, a prismatic joint and a fixed joint
// between moving ones: KDL's chain (re-oriented RotZ / TransZ joints) must
// agree with KinematicChain, or no solution would pass the pose check.
const char kMixedRobot[] =
    "<robot name='mixed'>"
    "<link name='l0'/><link name='l1'/><link name='l2'/><link name='l3'/><link name='l3b'/>"
    "<link name='l4'/><link name='l5'/><link name='l6'/>"
    "<joint name='j1' type='revolute'><parent link='l0'/><child link='l1'/>"
    "<origin xyz='0.1 0 0.2' rpy='0.1 0.2 0.3'/><axis xyz='1 1 1'/>"
    "<limit lower='-3' upper='3' effort='1' velocity='1'/></joint>"
    "<joint name='j2' type='prismatic'><parent link='l1'/><child link='l2'/>"
    "<origin xyz='0 0.3 0' rpy='0 0.5 0'/><axis xyz='0 0 -1'/>"
    "<limit lower='-0.2' upper='0.3' effort='1' velocity='1'/></joint>"
    "<joint name='j3' type='revolute'><parent link='l2'/><child link='l3'/>"
    "<origin xyz='0.25 0 0.05' rpy='-0.4 0 0.2'/><axis xyz='0 1 0'/>"
    "<limit lower='-2.5' upper='2.5' effort='1' velocity='1'/></joint>"
    "<joint name='f' type='fixed'><parent link='l3'/><child link='l3b'/>"
    "<origin xyz='0 0 0.1' rpy='0 0 1.0'/></joint>"
    "<joint name='j4' type='revolute'><parent link='l3b'/><child link='l4'/>"
    "<origin xyz='0.2 0 0'/><axis xyz='0 0.6 0.8'/>"
    "<limit lower='-3' upper='3' effort='1' velocity='1'/></joint>"
    "<joint name='j5' type='continuous'><parent link='l4'/><child link='l5'/>"
    "<origin xyz='0 0.1 0' rpy='1.0 0 0'/><axis xyz='1 0 0'/></joint>"
    "<joint name='j6' type='revolute'><parent link='l5'/><child link='l6'/>"
    "<origin xyz='0 0 0.08'/><axis xyz='0 -1 1'/>"
    "<limit lower='-3' upper='3' effort='1' velocity='1'/></joint>"
    "</robot>";

TEST(KdlIkSolver, SolvesAChainWithObliqueAndPrismaticJoints) {
  const KdlIkSolver solver(KinematicChain::FromUrdf(kMixedRobot, "<string>", "l0", "l6"));
  const KinematicChain& chain = solver.chain();
  ASSERT_EQ(chain.dof(), 6);
  std::mt19937_64 rng(25);
  int solved = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Isometry3d X_BT = chain.TipPose(RandomInLimits(chain, &rng));
    const std::vector<Eigen::VectorXd> solutions = solver.Solve(X_BT);
    for (const Eigen::VectorXd& q : solutions) ExpectReproducesPoseInLimits(chain, q, X_BT);
    solved += !solutions.empty();
  }
  EXPECT_GE(solved, 90);
}

TEST(KdlIkSolver, ConcurrentCallsMatchSerialOnes) {
  const KdlIkSolver solver(Panda());
  std::mt19937_64 rng(24);
  std::vector<Eigen::Isometry3d> targets;
  for (int i = 0; i < 64; ++i)
    targets.push_back(solver.chain().TipPose(RandomInLimits(solver.chain(), &rng)));
  std::vector<std::vector<Eigen::VectorXd>> serial;
  for (const Eigen::Isometry3d& X : targets) serial.push_back(solver.Solve(X));
  std::vector<std::vector<std::vector<Eigen::VectorXd>>> parallel(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (const Eigen::Isometry3d& X : targets) parallel[t].push_back(solver.Solve(X));
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < 4; ++t) {
    ASSERT_EQ(parallel[t].size(), serial.size());
    for (std::size_t i = 0; i < serial.size(); ++i) {
      ASSERT_EQ(parallel[t][i].size(), serial[i].size());
      for (std::size_t k = 0; k < serial[i].size(); ++k) {
        EXPECT_EQ(parallel[t][i][k], serial[i][k]);
      }
    }
  }
}

TEST(KdlIkSolver, ContinuousJointsAreWrappedIntoMinusPiPi) {
  const std::string xml =
      "<robot name='arm'><link name='a'/><link name='b'/><link name='c'/>"
      "<joint name='j1' type='continuous'><parent link='a'/><child link='b'/>"
      "<axis xyz='0 0 1'/></joint>"
      "<joint name='j2' type='continuous'><parent link='b'/><child link='c'/>"
      "<origin xyz='0.5 0 0'/><axis xyz='0 0 1'/></joint></robot>";
  const KinematicChain chain = KinematicChain::FromUrdf(xml, "<string>", "a", "c");
  const KdlIkSolver solver(chain);
  // A planar 2R arm asked only for what it can do: a tip pose of itself, from
  // a seed a few turns away.
  Eigen::VectorXd q(2), seed(2);
  q << 2.5, -3.0;
  seed << 2.5 + 4.0 * kPi, -3.0 - 2.0 * kPi;
  const std::vector<Eigen::VectorXd> solutions = solver.Solve(chain.TipPose(q), &seed);
  ASSERT_EQ(solutions.size(), 1u);
  EXPECT_NEAR(solutions[0][0], 2.5, 1e-9);
  EXPECT_NEAR(solutions[0][1], -3.0, 1e-9);
}

TEST(KdlIkSolver, RejectsBadInput) {
  const KdlIkSolver solver(Ur5());
  const Eigen::VectorXd seed = Eigen::VectorXd::Zero(7);
  try {
    solver.Solve(Eigen::Isometry3d::Identity(), &seed);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("KdlIkSolver::Solve(): the seed has 7 entries"));
  }
  Eigen::Isometry3d nan = Eigen::Isometry3d::Identity();
  nan.translation().x() = std::nan("");
  EXPECT_THROW(solver.Solve(nan), std::invalid_argument);

  KdlIkOptions options;
  options.restarts = 0;
  try {
    KdlIkSolver bad(Ur5(), options);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "KdlIkOptions: restarts is 0; it must be at least 1.");
  }
  options = KdlIkOptions();
  options.position_tolerance_m = 0.0;
  EXPECT_THROW(options.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace sqgrasp
