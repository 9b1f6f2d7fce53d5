#include "sqgrasp/pipeline/robot_filter.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "sqgrasp/geometry/pose.h"
#include "sqgrasp/testing/random_joints.h"

namespace sqgrasp {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

Eigen::Isometry3d Translation(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

// A coarse map of an arm: quick to build, enough to check the plumbing.
ReachabilityMap CoarseMap(const RobotModel& robot) {
  ReachMapOptions options;
  options.resolution_m = 0.25;
  options.azimuth_samples = 4;
  options.elevation_samples = 3;
  return ReachabilityMap::Build(robot.MapArm(false), options);
}

TEST(RobotFilter, ToolPoseComposesTheBaseAndTheGrippersOffsetOnce) {
  const GripperSpec franka = GripperPreset("franka");
  const Eigen::Isometry3d X_BP = Translation(0.4, -0.1, 0.2);
  const RobotFilter filter(RobotModel::Load("ur5"), X_BP, franka);
  const Eigen::Isometry3d X_PG = Translation(0.1, 0.2, 0.3);
  const Eigen::Isometry3d X_BT = filter.ToolPose(X_PG);
  EXPECT_TRUE(X_BT.isApprox(X_BP * X_PG * franka.X_FG.inverse(), 1e-12));
  // The flange sits the TCP offset behind the TCP.
  EXPECT_NEAR((X_BT.translation() - (X_BP * X_PG).translation()).norm(),
              franka.X_FG.translation().norm(), 1e-12);
}

TEST(RobotFilter, TheTableIsAnObstacleUnlessTheBaseStandsBelowIt) {
  const GripperSpec franka = GripperPreset("franka");
  const Plane table_P(Eigen::Vector3d::UnitZ(), 0.0);  // z = 0 in the planner frame
  for (const double base_z : {0.3, 0.0, -0.01, -0.019}) {
    const RobotFilter filter(RobotModel::Load("ur5"), Translation(0, 0, -base_z), franka);
    const std::vector<Plane> obstacles = filter.TableObstacles(table_P);
    ASSERT_EQ(obstacles.size(), 1u) << "base at " << base_z;
    // In B the base origin's height above the table is the plane's offset.
    EXPECT_NEAR(obstacles[0].offset(), base_z, 1e-12);
  }
  const RobotFilter below(RobotModel::Load("ur5"), Translation(0, 0, 0.05), franka);
  EXPECT_TRUE(below.TableObstacles(table_P).empty());
}

TEST(RobotFilter, KeepsPosesTheArmReachesAndDropsOthers) {
  const RobotModel ur5 = RobotModel::Load("ur5");
  const GripperSpec franka = GripperPreset("franka");
  const RobotFilter filter(ur5, Eigen::Isometry3d::Identity(), franka);
  const Plane floor_level(Eigen::Vector3d::UnitZ(), 1.0);  // 1 m below the base: no obstacle
  // A collision-free configuration's tool pose, as the gripper pose it holds.
  std::mt19937_64 rng(5);
  int checked = 0;
  for (int attempt = 0; attempt < 200 && checked < 5; ++attempt) {
    const Eigen::VectorXd q = test::RandomInLimits(ur5.lower(), ur5.upper(), &rng);
    if (ur5.InCollision(q, {})) continue;
    const Eigen::Isometry3d X_PG = ur5.ToolPose(q) * franka.X_FG;
    EXPECT_TRUE(filter.CanExecute(X_PG, X_PG, floor_level)) << q.transpose();
    ++checked;
  }
  EXPECT_EQ(checked, 5);
  const Eigen::Isometry3d far = Translation(3.0, 0.0, 0.5);
  EXPECT_FALSE(filter.CanExecute(far, far, floor_level));
  EXPECT_FALSE(filter.Reachability(far).has_value());  // no map
}

TEST(RobotFilter, ApplyToInstallsTheHooksAndTheMapsRi) {
  const RobotModel ur5 = RobotModel::Load("ur5");
  const GripperSpec franka = GripperPreset("franka");
  GraspOptions options;
  const RobotFilter without_map(ur5, Eigen::Isometry3d::Identity(), franka);
  without_map.ApplyTo(&options);
  EXPECT_TRUE(options.kinematic_filter);
  EXPECT_FALSE(options.reachability);

  const ReachabilityMap map = CoarseMap(ur5);
  const RobotFilter with_map(ur5, Eigen::Isometry3d::Identity(), franka, map);
  with_map.ApplyTo(&options);
  ASSERT_TRUE(options.reachability);
  const Eigen::Isometry3d X_PG = Translation(0.4, 0.1, 0.3);
  const std::optional<double> ri = options.reachability(X_PG);
  ASSERT_TRUE(ri.has_value());
  EXPECT_EQ(*ri, map.Reachability(with_map.ToolPose(X_PG).translation()));
}

TEST(RobotFilter, TheHooksOutliveTheFilter) {
  GraspOptions options;
  {
    const RobotFilter filter(RobotModel::Load("ur5"), Eigen::Isometry3d::Identity(),
                             GripperPreset("franka"), CoarseMap(RobotModel::Load("ur5")));
    filter.ApplyTo(&options);
  }
  const Eigen::Isometry3d far = Translation(3.0, 0.0, 0.5);
  EXPECT_FALSE(options.kinematic_filter(far, far, Plane(Eigen::Vector3d::UnitZ(), 1.0)));
  EXPECT_EQ(options.reachability(far), std::optional<double>(0.0));  // outside the map
}

TEST(RobotFilter, RefusesAMapOfAnotherArmAndABadPose) {
  const GripperSpec franka = GripperPreset("franka");
  const ReachabilityMap ur5_map = CoarseMap(RobotModel::Load("ur5"));
  EXPECT_THAT(
      [&] {
        RobotFilter(RobotModel::Load("panda"), Eigen::Isometry3d::Identity(), franka, ur5_map);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("the reachability map is for ur5")));
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 2.0;
  EXPECT_THAT([&] { RobotFilter(RobotModel::Load("ur5"), scaled, franka); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("X_BP")));
}

}  // namespace
}  // namespace sqgrasp
