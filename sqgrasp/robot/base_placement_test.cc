#include "sqgrasp/robot/base_placement.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sqgrasp/common/angles.h"

namespace sqgrasp {
namespace {

using ::testing::HasSubstr;

const RobotModel& Ur5() {
  static const RobotModel robot = RobotModel::Load("ur5");
  return robot;
}

const ReachabilityMap& Ur5Map() {
  static const ReachabilityMap map = ReachabilityMap::Build(Ur5().MapArm(true), ReachMapOptions());
  return map;
}

// Tool poses X_WT of random collision-free configurations of an arm whose
// base stands at X_WB: every one is reachable from there.
std::vector<Eigen::Isometry3d> TasksFrom(const Eigen::Isometry3d& X_WB, int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::vector<Eigen::Isometry3d> tasks;
  while (static_cast<int>(tasks.size()) < count) {
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j) {
      q[j] = std::uniform_real_distribution<double>(-kPi, kPi)(rng);
    }
    if (Ur5().InSelfCollision(q) || Ur5().InPlaneCollision(q, {})) continue;
    const Eigen::Isometry3d X_BT = Ur5().ToolPose(q);
    // Table-height work in front of the arm, pointing downwards-ish.
    if (X_BT.translation().z() < 0.05 || X_BT.translation().z() > 0.5 ||
        X_BT.linear().col(2).z() > -0.5) {
      continue;
    }
    tasks.push_back(X_WB * X_BT);
  }
  return tasks;
}

Eigen::Isometry3d BaseAt(double x, double y, double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(x, y, 0.0);
  return X;
}

TEST(RankBasePlacements, FindsABaseThatReachesEveryTask) {
  const std::vector<Eigen::Isometry3d> tasks = TasksFrom(BaseAt(2.0, -1.0, 0.7), 8, 21);
  BasePlacementOptions options;
  options.resolution_m = 0.1;
  options.yaw_samples = 12;
  const std::vector<BasePlacement> placements = RankBasePlacements(Ur5Map(), Ur5(), tasks, options);
  ASSERT_EQ(placements.size(), 10u);
  const BasePlacement& best = placements.front();
  EXPECT_EQ(best.ik_reachable, 8);
  ASSERT_EQ(best.task_reached.size(), 8u);
  ASSERT_EQ(best.task_ri.size(), 8u);
  // Upright on the floor, and the verdicts are true: IK from that base.
  EXPECT_NEAR(best.X_WB.translation().z(), 0.0, 1e-12);
  EXPECT_NEAR(best.X_WB.linear().col(2).z(), 1.0, 1e-12);
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    const Eigen::Isometry3d X_BT = best.X_WB.inverse() * tasks[t];
    EXPECT_EQ(Ur5().CollisionFreeSolution(X_BT).has_value(), best.task_reached[t]) << t;
  }
  // Within the tasks' reach, and best first.
  EXPECT_LT((best.X_WB.translation() - tasks[0].translation()).head<2>().norm(),
            Ur5().max_reach_m() + 0.1);
  for (std::size_t r = 1; r < placements.size(); ++r) {
    EXPECT_GE(placements[r - 1].ik_reachable, placements[r].ik_reachable);
  }
  // The same ranking again (deterministic, whatever the threads).
  options.num_threads = 1;
  const std::vector<BasePlacement> again = RankBasePlacements(Ur5Map(), Ur5(), tasks, options);
  ASSERT_EQ(again.size(), placements.size());
  for (std::size_t r = 0; r < again.size(); ++r) {
    EXPECT_TRUE(again[r].X_WB.isApprox(placements[r].X_WB)) << r;
  }
}

TEST(RankBasePlacements, TasksTooFarApartAreNotAllReached) {
  std::vector<Eigen::Isometry3d> tasks = TasksFrom(BaseAt(0.0, 0.0, 0.0), 3, 22);
  const std::vector<Eigen::Isometry3d> far = TasksFrom(BaseAt(4.0, 0.0, 0.0), 3, 23);
  tasks.insert(tasks.end(), far.begin(), far.end());
  BasePlacementOptions options;
  options.resolution_m = 0.1;
  options.yaw_samples = 8;
  const std::vector<BasePlacement> placements = RankBasePlacements(Ur5Map(), Ur5(), tasks, options);
  ASSERT_FALSE(placements.empty());
  EXPECT_EQ(placements.front().ik_reachable, 3);
  EXPECT_LE(placements.front().map_reachable, 3);
}

TEST(RankBasePlacements, RejectsBadInput) {
  BasePlacementOptions options;
  EXPECT_THAT(
      [&] {
        try {
          RankBasePlacements(Ur5Map(), Ur5(), {}, options);
        } catch (const std::invalid_argument& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr("no task poses"));
  options.resolution_m = 0.0;
  EXPECT_THROW(options.Validate(), std::invalid_argument);
  const RobotModel panda = RobotModel::Load("panda");
  try {
    RankBasePlacements(Ur5Map(), panda, {Eigen::Isometry3d::Identity()}, BasePlacementOptions());
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("the map is for ur5, the robot is panda"));
  }
}

}  // namespace
}  // namespace sqgrasp
