#include "sqgrasp/sim/arm.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/sim/clutter_removal.h"
#include "sqgrasp/sim/depth_renderer.h"
#include "sqgrasp/sim/object_set.h"
#include "sqgrasp/sim/physics.h"
#include "sqgrasp/testing/sim_poses.h"

namespace sqgrasp::sim {
namespace {

using test::TopDownGrasp;
using test::Translation;
using testing::HasSubstr;

PhysicsOptions WithArm(const std::string& robot) {
  PhysicsOptions options;
  options.arm = SimArm::Load(robot, std::nullopt, HandBoxesOf(options));
  return options;
}

class EveryRobot : public testing::TestWithParam<std::string> {};

TEST_P(EveryRobot, HomeHasTheHandPointingDownAboveTheTableOutsideTheWorkspace) {
  const PhysicsOptions options = WithArm(GetParam());
  const SimArm& arm = *options.arm;
  ASSERT_EQ(arm.home().size(), arm.dof());
  EXPECT_FALSE(arm.InCollision(arm.home()));
  const Eigen::Isometry3d X_WG = arm.HandPose(arm.home());
  EXPECT_NEAR(X_WG.translation().z(), 0.45, 1e-6);
  EXPECT_NEAR(X_WG.translation().x(), -0.25, 1e-6);
  EXPECT_NEAR(X_WG.linear().col(2).z(), -1.0, 1e-6);
}

TEST_P(EveryRobot, NearestIkReachesTheWorkspaceFromAbove) {
  const PhysicsOptions options = WithArm(GetParam());
  const SimArm& arm = *options.arm;
  for (const double x : {-0.15, 0.0, 0.15}) {
    for (const double y : {-0.15, 0.0, 0.15}) {
      const Eigen::Isometry3d X_WG = TopDownGrasp({x, y, 0.03});
      const std::optional<Eigen::VectorXd> q = arm.NearestIk(X_WG, arm.home());
      ASSERT_TRUE(q.has_value()) << x << ' ' << y;
      EXPECT_LT((arm.HandPose(*q).matrix() - X_WG.matrix()).cwiseAbs().maxCoeff(), 1e-6);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Bundled, EveryRobot, testing::Values("ur5", "ur5e", "panda"));

TEST_P(EveryRobot, TheWorldsHandIsWhereTheKinematicsPutItAndHoldsHome) {
  const PhysicsOptions options = WithArm(GetParam());
  auto world = SimWorld::Create({}, {}, options);
  const Eigen::VectorXd home = world->ArmConfiguration();
  EXPECT_LT((home - options.arm->home()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(
      (world->HandPose().matrix() - options.arm->HandPose(home).matrix()).cwiseAbs().maxCoeff(),
      1e-9);
  world->Advance(1.0);
  EXPECT_LT((world->ArmConfiguration() - home).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(SimArmWorld, ReachableBoxGraspSucceedsWithTheArm) {
  for (const std::string robot : {"ur5", "panda"}) {
    SCOPED_TRACE(robot);
    const ObjectType box = MakeBox({0.05, 0.05, 0.06}, 0.2);
    auto world = SimWorld::Create({box}, {Translation(0.05, 0.05, 0.03)}, WithArm(robot));
    const Eigen::VectorXd home = world->ArmConfiguration();
    const GraspOutcome outcome = world->ExecuteGrasp(TopDownGrasp({0.05, 0.05, 0.03}));
    EXPECT_EQ(outcome.result, GraspResult::kSuccess)
        << GraspResultName(outcome.result) << ' ' << outcome.unreachable_reason;
    EXPECT_TRUE(world->removed(0));
    EXPECT_NEAR(outcome.opening_m, 0.05, 0.004);
    // Back home afterwards.
    EXPECT_LT((world->ArmConfiguration() - home).cwiseAbs().maxCoeff(), 0.01);
  }
}

TEST(SimArmWorld, GraspBeyondTheArmsReachIsUnreachableAndNothingMoves) {
  const ObjectType box = MakeBox({0.05, 0.05, 0.06}, 0.2);
  auto world = SimWorld::Create({box}, {Translation(0.6, 0.0, 0.03)}, WithArm("ur5"));
  world->Settle(0.5);
  const Eigen::VectorXd home = world->ArmConfiguration();
  const Eigen::Isometry3d before = world->ObjectPose(0);
  const GraspOutcome outcome = world->ExecuteGrasp(TopDownGrasp({0.6, 0.0, 0.03}));
  EXPECT_EQ(outcome.result, GraspResult::kUnreachable) << GraspResultName(outcome.result);
  EXPECT_EQ(outcome.unreachable_reason, "no_ik_pregrasp");
  EXPECT_LT((world->ArmConfiguration() - home).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((world->ObjectPose(0).translation() - before.translation()).norm(), 1e-3);
  EXPECT_STREQ(GraspResultName(GraspResult::kUnreachable), "unreachable");
  EXPECT_STREQ(GraspResultName(GraspResult::kArmCollision), "arm_collision");
}

// A column the arm's links sweep through on the way to the pre-grasp,
// clear of the hand's path: unseen (no observed points), the arm runs into
// it; seen, the planner does not take that motion.
TEST(SimArmWorld, MotionThroughAnUnseenObjectIsAnArmCollision) {
  const PhysicsOptions options = WithArm("ur5");
  const SimArm& arm = *options.arm;
  const Eigen::Vector3d target_W(0.1, 0.1, 0.03);
  const Eigen::Isometry3d X_WG = TopDownGrasp(target_W);
  Eigen::Isometry3d X_WP = X_WG;
  X_WP.translation().z() += 0.05;
  const std::optional<Eigen::VectorXd> q_pre = arm.NearestIk(X_WP, arm.home());
  ASSERT_TRUE(q_pre.has_value());
  // Along the straight joint move: the hand's positions, and the midpoints
  // of the links' capsules.
  std::vector<Eigen::Vector3d> hand_W, links_W;
  for (int k = 0; k <= 50; ++k) {
    const Eigen::VectorXd q = arm.home() + (*q_pre - arm.home()) * (k / 50.0);
    hand_W.push_back(arm.HandPose(q).translation());
    std::vector<Eigen::Isometry3d> X_BL;
    arm.robot().chain().LinkPoses(q, &X_BL);
    for (const int c : arm.robot().plane_checked_capsules()) {
      const RobotCapsule& capsule = arm.robot().capsules()[c];
      links_W.push_back(arm.X_WB() * X_BL[capsule.link] *
                        (0.5 * (capsule.capsule.a + capsule.capsule.b)));
    }
  }
  // The link point farthest (horizontally) from every hand position.
  Eigen::Vector3d column_top = Eigen::Vector3d::Zero();
  double clearance = 0.0;
  for (const Eigen::Vector3d& p : links_W) {
    double nearest = INFINITY;
    for (const Eigen::Vector3d& h : hand_W) nearest = std::min(nearest, (p - h).head<2>().norm());
    if (nearest > clearance && p.z() > 0.15) {
      clearance = nearest;
      column_top = p;
    }
  }
  ASSERT_GT(clearance, 0.2);  // the premise: the hand never comes near the column
  const double height = column_top.z() + 0.02;
  const ObjectType target = MakeBox({0.05, 0.05, 0.06}, 0.2);
  const ObjectType column = MakeBox({0.06, 0.06, height}, 20.0);
  const std::vector<Eigen::Isometry3d> poses = {
      Translation(target_W.x(), target_W.y(), 0.03),
      Translation(column_top.x(), column_top.y(), 0.5 * height)};
  {
    auto world = SimWorld::Create({target, column}, poses, options);
    const GraspOutcome outcome = world->ExecuteGrasp(X_WG);
    EXPECT_EQ(outcome.result, GraspResult::kArmCollision) << GraspResultName(outcome.result);
    EXPECT_EQ(outcome.object, 1);
  }
  {
    auto world = SimWorld::Create({target, column}, poses, options);
    std::vector<Eigen::Vector3d> points;
    for (double z = 0.01; z <= height; z += 0.01) {
      for (double a = 0.0; a < 2.0 * kPi; a += 0.3) {
        points.push_back(column_top + Eigen::Vector3d(0.03 * std::cos(a), 0.03 * std::sin(a),
                                                      z - column_top.z()));
      }
    }
    world->SetObservedPoints(points);
    const GraspOutcome outcome = world->ExecuteGrasp(X_WG);
    EXPECT_NE(outcome.result, GraspResult::kArmCollision);
    EXPECT_TRUE(outcome.result == GraspResult::kUnreachable || outcome.detour)
        << GraspResultName(outcome.result);
  }
}

TEST(ObstaclePoints, CapsuleAndBoxQueries) {
  const ObstaclePoints points({{0.0, 0.0, 0.1}, {0.3, 0.0, 0.002}});
  EXPECT_EQ(points.size(), 1u);  // the second lies on the table
  EXPECT_TRUE(points.NearCapsule({-0.1, 0.05, 0.1}, {0.1, 0.05, 0.1}, 0.04, 0.011));
  EXPECT_FALSE(points.NearCapsule({-0.1, 0.05, 0.1}, {0.1, 0.05, 0.1}, 0.04, 0.009));
  EXPECT_TRUE(points.InBox(Translation(0.0, 0.0, 0.12), {0.01, 0.01, 0.01}, 0.011));
  EXPECT_FALSE(points.InBox(Translation(0.0, 0.0, 0.12), {0.01, 0.01, 0.01}, 0.009));
}

TEST(SimArm, PhysicsOptionsRefuseAHandChangedAfterTheArmWasLoaded) {
  PhysicsOptions options = WithArm("ur5");
  options.Validate();
  options.max_opening_m = 0.1;
  EXPECT_THAT([&] { options.Validate(); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("load the arm again")));
}

TEST(SimArm, RejectsABaseBelowTheTableAndAnUnknownRobot) {
  const HandBoxes hand = HandBoxesOf(PhysicsOptions{});
  EXPECT_THAT([&] { SimArm::Load("ur5", Translation(-0.5, 0, -0.2), hand); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("below the table")));
  EXPECT_THROW(SimArm::Load("nonexistent-robot", std::nullopt, hand), std::invalid_argument);
}

}  // namespace
}  // namespace sqgrasp::sim

namespace sqgrasp::sim {
namespace {

// The arm-aware planner on a rendered view of two boxes: every grasp it
// proposes has a motion the simulator's planner finds (from home, against
// the view's points), and with the arm standing out of reach it proposes
// none where the robot-agnostic planner proposes some.
TEST(ArmAwarePlanner, ProposesOnlyGraspsTheArmCanExecute) {
  const ObjectType box = MakeBox({0.05, 0.06, 0.08}, 0.2);
  auto world =
      SimWorld::Create({box, box}, {Translation(0.04, 0.02, 0.04), Translation(-0.06, -0.05, 0.04)},
                       PhysicsOptions{});
  world->Settle(0.5);
  const Eigen::Isometry3d X_WC =
      LookAtCamera(Eigen::Vector3d(0, 0, 0.05), 0.6, 1.0471975511965976, 2.0);
  std::vector<std::pair<const TriangleMesh*, Eigen::Isometry3d>> meshes;
  for (int i = 0; i < 2; ++i) meshes.push_back({&world->object(i).visual, world->ObjectPose(i)});
  const DepthView view = DepthRenderer().Render(meshes, X_WC, CameraModel{}, DepthNoise{}, 3);
  const PlannerInput input{&view, ""};

  const std::vector<GraspProposal> agnostic = SqgraspPlanner()(input);
  ASSERT_FALSE(agnostic.empty());
  const PhysicsOptions options = WithArm("ur5");
  const std::vector<GraspProposal> aware = SqgraspPlanner(options.arm)(input);
  ASSERT_FALSE(aware.empty());
  std::vector<Eigen::Vector3d> points_W;
  for (const Eigen::Vector3d& p : ViewCloud(view).points) {
    if (p.allFinite()) points_W.push_back(X_WC * p);
  }
  const ObstaclePoints points(points_W);
  for (const GraspProposal& proposal : aware) {
    Eigen::Isometry3d X_WP = proposal.X_WG;
    X_WP.translation() -= 0.05 * proposal.X_WG.linear().col(2);
    const double angle = std::acos(std::clamp(-proposal.X_WG.linear()(2, 2), -1.0, 1.0));
    const Eigen::Vector3d lift = angle > kPi / 3.0
                                     ? Eigen::Vector3d(0, 0, 0.1)
                                     : Eigen::Vector3d(-0.1 * proposal.X_WG.linear().col(2));
    const ArmPlan plan = PlanArmAttempt(*options.arm, options.arm->home(), X_WP, proposal.X_WG,
                                        lift, 0.08, points, ArmMotionOptions());
    EXPECT_EQ(plan.failure, ArmPlanFailure::kNone) << ArmPlanFailureName(plan.failure);
  }

  Eigen::Isometry3d far = Translation(-1.4, 0.0, 0.0);
  const std::shared_ptr<const SimArm> distant =
      SimArm::Load("ur5", far, HandBoxesOf(PhysicsOptions{}));
  EXPECT_TRUE(SqgraspPlanner(distant)(input).empty());
}

}  // namespace
}  // namespace sqgrasp::sim
