#include "sqgrasp/sim/physics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/sim/object_set.h"
#include "sqgrasp/testing/sim_poses.h"

namespace sqgrasp::sim {
namespace {

using testing::HasSubstr;

const std::string kYcbDir = std::string(SQGRASP_SHARED_DATA_DIR) + "/ycb";

// The YCB set, loaded once (about 2 s).
const std::vector<ObjectType>& YcbSet() {
  static const std::vector<ObjectType> set = LoadObjectSet(kYcbDir);
  return set;
}

using test::TopDownGrasp;
using test::Translation;

double RotationAngle(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

const ObjectType* FindType(const std::vector<ObjectType>& set, const std::string& name) {
  for (const ObjectType& type : set) {
    if (type.name == name) return &type;
  }
  return nullptr;
}

// Upright on the table (lowest collision vertex at z = 0), at (x, y).
Eigen::Isometry3d OnTable(const ObjectType& type, double x, double y) {
  double lowest = INFINITY;
  for (const TriangleMesh& part : type.collision_parts) {
    for (const Eigen::Vector3d& v : part.vertices) lowest = std::min(lowest, v.z());
  }
  return Translation(x, y, -lowest);
}

void ExpectAtRestFor2s(const ObjectType& type) {
  SCOPED_TRACE(type.name);
  const Eigen::Isometry3d X_WO = OnTable(type, 0.02, -0.01);
  auto world = SimWorld::Create({type}, {X_WO}, PhysicsOptions{});
  world->Advance(2.0);
  EXPECT_NEAR(world->time_s(), 2.0, 1e-9);
  const Eigen::Isometry3d after = world->ObjectPose(0);
  EXPECT_LT((after.translation() - X_WO.translation()).norm(), 0.002);
  EXPECT_LT(RotationAngle(after, X_WO), 1.0 * kPi / 180.0);
  EXPECT_FALSE(world->removed(0));
}

TEST(SimWorld, BoxAtRestOnTheTableStaysAtRest) {
  ExpectAtRestFor2s(MakeBox({0.05, 0.05, 0.08}, 0.15));
  ExpectAtRestFor2s(MakeCylinder(0.03, 0.1, 0.3));
}

TEST(SimWorld, YcbObjectsAtRestOnTheTableStayAtRest) {
  if (!std::filesystem::is_directory(kYcbDir)) {
    GTEST_SKIP() << "shared YCB data not found at " << kYcbDir;
  }
  const std::vector<ObjectType>& set = YcbSet();
  for (const char* name : {"003_cracker_box", "006_mustard_bottle", "025_mug"}) {
    const ObjectType* type = FindType(set, name);
    ASSERT_NE(type, nullptr) << name;
    ExpectAtRestFor2s(*type);
  }
}

TEST(SimWorld, BoxGraspedAcrossItsCentreIsHeldAfterTheLift) {
  const ObjectType box = MakeBox({0.05, 0.05, 0.06}, 0.2);
  auto world = SimWorld::Create({box}, {Translation(0, 0, 0.03)}, PhysicsOptions{});
  const GraspOutcome outcome = world->ExecuteGrasp(TopDownGrasp({0, 0, 0.03}));
  EXPECT_EQ(outcome.result, GraspResult::kSuccess) << GraspResultName(outcome.result);
  EXPECT_EQ(outcome.object, 0);
  EXPECT_NEAR(outcome.opening_m, 0.05, 0.003);
  EXPECT_TRUE(world->removed(0));
  EXPECT_TRUE(world->RemainingObjects().empty());
}

TEST(SimWorld, SideGraspOfACylinderIsHeld) {
  const ObjectType cylinder = MakeCylinder(0.025, 0.1, 0.2);
  auto world = SimWorld::Create({cylinder}, {Translation(0, 0, 0.05)}, PhysicsOptions{});
  // Approach along +x of W, closing along y, 6 cm up: lifts vertically.
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  X_WG.linear().col(2) = Eigen::Vector3d::UnitX();
  X_WG.linear().col(1) = Eigen::Vector3d::UnitY();
  X_WG.linear().col(0) = X_WG.linear().col(1).cross(X_WG.linear().col(2));
  X_WG.translation() = Eigen::Vector3d(0.0, 0.0, 0.06);
  const GraspOutcome outcome = world->ExecuteGrasp(X_WG);
  EXPECT_EQ(outcome.result, GraspResult::kSuccess) << GraspResultName(outcome.result);
  EXPECT_NEAR(outcome.opening_m, 0.05, 0.003);
}

TEST(SimWorld, ApproachStopsAtTheFirstContactOrPushesUntilBlocked) {
  // A side approach (+x) aimed 2 cm into a light box 10 cm wide, wider than
  // the opening: the fingertips meet its face 3 cm before the target. VGN's
  // rule stops the hand there, and the box stays put; pushing on, the hand
  // slides the box about 3 cm and gets (almost) to its target.
  const ObjectType box = MakeBox({0.1, 0.1, 0.06}, 0.1);
  Eigen::Isometry3d grasp = Eigen::Isometry3d::Identity();
  grasp.linear().col(2) = Eigen::Vector3d::UnitX();
  grasp.linear().col(1) = Eigen::Vector3d::UnitY();
  grasp.linear().col(0) = grasp.linear().col(1).cross(grasp.linear().col(2));
  grasp.translation() = Eigen::Vector3d(-0.05 + 0.02, 0.0, 0.04);  // the palm clears the table
  const Eigen::Vector3d start(0.0, 0.0, 0.03);
  auto stopping = SimWorld::Create({box}, {Translation(0, 0, 0.03)}, PhysicsOptions{});
  const GraspOutcome stopped = stopping->ExecuteGrasp(grasp);
  ASSERT_NE(stopped.result, GraspResult::kCollisionAtPregrasp);
  EXPECT_NEAR(stopped.approach_shortfall_m, 0.03, 0.003);
  EXPECT_NE(stopped.result, GraspResult::kSuccess);
  EXPECT_LT((stopping->ObjectPose(0).translation() - start).norm(), 0.003);
  PhysicsOptions push;
  push.stop_approach_at_contact = false;
  auto pushing = SimWorld::Create({box}, {Translation(0, 0, 0.03)}, push);
  const GraspOutcome pushed = pushing->ExecuteGrasp(grasp);
  EXPECT_LT(pushed.approach_shortfall_m, 0.005);
  EXPECT_GT(pushing->ObjectPose(0).translation().x() - start.x(), 0.02);
}

TEST(SimWorld, PreShapedHandPassesBetweenNeighbours) {
  // A 4 cm box 3 mm from a neighbour on the closing side (+y), grasped from
  // above at half height. Fully open, the finger (pads at ±4 cm, 12 mm thick)
  // lands on the neighbour's top and the approach stops there, 4 cm short;
  // pre-shaped to the box's width (opening 5 cm) the fingers pass between the
  // two boxes and the grasp holds. A pre-shape wider than the hand opens fully.
  const ObjectType box = MakeBox({0.04, 0.04, 0.08}, 0.15);
  const std::vector<Eigen::Isometry3d> X_WO = {Translation(0, 0, 0.04),
                                               Translation(0, 0.063, 0.04)};
  const Eigen::Isometry3d grasp = TopDownGrasp({0, 0, 0.05});
  auto open = SimWorld::Create({box, box}, X_WO, PhysicsOptions{});
  const GraspOutcome fully_open = open->ExecuteGrasp(grasp);
  ASSERT_NE(fully_open.result, GraspResult::kCollisionAtPregrasp);
  EXPECT_NEAR(fully_open.approach_shortfall_m, 0.04, 0.004);
  EXPECT_NE(fully_open.result, GraspResult::kSuccess);
  auto too_wide = SimWorld::Create({box, box}, X_WO, PhysicsOptions{});
  const GraspOutcome clamped = too_wide->ExecuteGrasp(grasp, 0.05, 0.2);
  EXPECT_EQ(clamped.result, fully_open.result);
  EXPECT_DOUBLE_EQ(clamped.approach_shortfall_m, fully_open.approach_shortfall_m);
  auto shaped = SimWorld::Create({box, box}, X_WO, PhysicsOptions{});
  const GraspOutcome pre_shaped = shaped->ExecuteGrasp(grasp, 0.05, 0.04);
  EXPECT_EQ(pre_shaped.result, GraspResult::kSuccess) << GraspResultName(pre_shaped.result);
  EXPECT_EQ(pre_shaped.object, 0);
  EXPECT_LT(pre_shaped.approach_shortfall_m, 0.002);
  EXPECT_NEAR(pre_shaped.opening_m, 0.04, 0.003);
  EXPECT_FALSE(shaped->removed(1));
  // At the pre-grasp the reported opening is the pre-shaped one: a 2 cm
  // pre-shape straddles a box top poking into the hand there.
  auto blocked = SimWorld::Create({box}, {Translation(0, 0, 0.04)}, PhysicsOptions{});
  const GraspOutcome at_pregrasp = blocked->ExecuteGrasp(TopDownGrasp({0, 0, 0.03}), 0.05, 0.02);
  EXPECT_EQ(at_pregrasp.result, GraspResult::kCollisionAtPregrasp);
  EXPECT_NEAR(at_pregrasp.opening_m, 0.03, 1e-9);
}

TEST(SimWorld, SmallLightDieIsHeldNearTheFingertips) {
  // The YCB die at scale 0.7 (11 mm, 1.8 g), grasped from above with the
  // fingertips 5 mm over the table, 1 cm ahead of the TCP. One 5 cm finger
  // box pushed it into the table (MuJoCo's box-mesh normals), and soft pad
  // contacts let the squeeze sink the opening below the "held" threshold.
  if (!std::filesystem::is_directory(kYcbDir)) {
    GTEST_SKIP() << "shared YCB data not found at " << kYcbDir;
  }
  const ObjectType* die = FindType(YcbSet(), "062_dice");
  ASSERT_NE(die, nullptr);
  const ObjectType small = die->Scaled(0.7);
  const Eigen::Isometry3d X_WO = OnTable(small, 0.0, 0.0);
  for (const double yaw : {0.0, 0.3}) {
    SCOPED_TRACE(yaw);
    auto world = SimWorld::Create({small}, {X_WO}, PhysicsOptions{});
    world->Settle();
    Eigen::Isometry3d grasp = TopDownGrasp(world->ObjectPose(0).translation());
    grasp.translation().z() = 0.015;
    grasp.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * grasp.linear();
    const GraspOutcome outcome = world->ExecuteGrasp(grasp);
    EXPECT_EQ(outcome.result, GraspResult::kSuccess) << GraspResultName(outcome.result);
    // Its faces are 11 mm apart (0.7 × 16 mm); across the corners, more.
    EXPECT_GT(outcome.opening_m, 0.0095);
  }
}

TEST(ObjectsThatFit, KeepsTheTypesWhoseUprightFootprintFitsAtTheLargestScale) {
  // Footprints 5 cm, 8.5 cm and 8.5 cm x 9.5 cm (upright; 3 cm lying).
  const std::vector<ObjectType> set = {MakeBox({0.05, 0.2, 0.03}, 0.1),
                                       MakeBox({0.085, 0.2, 0.03}, 0.1),
                                       MakeBox({0.095, 0.085, 0.03}, 0.1)};
  std::vector<std::string> excluded;
  // Packed scales reach 0.9: 8.5 cm becomes 7.65 cm and fits 8 cm.
  const std::vector<ObjectType> packed = ObjectsThatFit(set, Scenario::kPacked, 0.08, &excluded);
  ASSERT_EQ(packed.size(), 3u);
  EXPECT_TRUE(excluded.empty());
  // Pile scales reach 1.0: only the 5 cm box fits.
  const std::vector<ObjectType> pile = ObjectsThatFit(set, Scenario::kPile, 0.08, &excluded);
  ASSERT_EQ(pile.size(), 1u);
  EXPECT_EQ(pile[0].name, set[0].name);
  EXPECT_EQ(excluded, (std::vector<std::string>{set[1].name, set[2].name}));
  EXPECT_THROW(ObjectsThatFit(set, Scenario::kPacked, 0.0), std::invalid_argument);
}

TEST(SimWorld, ClosingOnAirIsMissed) {
  const ObjectType box = MakeBox({0.05, 0.05, 0.06}, 0.2);
  auto world = SimWorld::Create({box}, {Translation(0.1, 0.1, 0.03)}, PhysicsOptions{});
  const GraspOutcome outcome = world->ExecuteGrasp(TopDownGrasp({-0.05, 0.0, 0.05}));
  EXPECT_EQ(outcome.result, GraspResult::kMissed) << GraspResultName(outcome.result);
  EXPECT_LT(outcome.opening_m, 0.008);
  EXPECT_FALSE(world->removed(0));
  // The box was not touched.
  EXPECT_LT((world->ObjectPose(0).translation() - Eigen::Vector3d(0.1, 0.1, 0.03)).norm(), 0.002);
}

TEST(SimWorld, PregraspInsideTheTableOrAnObjectIsACollision) {
  const ObjectType box = MakeBox({0.05, 0.05, 0.06}, 0.2);
  auto world = SimWorld::Create({box}, {Translation(0.05, 0, 0.03)}, PhysicsOptions{});
  // Pre-grasp 5 cm above a grasp 8 cm under the table top: still 3 cm inside.
  const GraspOutcome in_table = world->ExecuteGrasp(TopDownGrasp({-0.05, 0.0, -0.08}));
  EXPECT_EQ(in_table.result, GraspResult::kCollisionAtPregrasp) << GraspResultName(in_table.result);
  EXPECT_EQ(in_table.object, -1);
  // Pre-grasp at the box's height, shifted along y so a finger cuts the box.
  const GraspOutcome in_box = world->ExecuteGrasp(TopDownGrasp({0.05, 0.04, -0.02}));
  EXPECT_EQ(in_box.result, GraspResult::kCollisionAtPregrasp) << GraspResultName(in_box.result);
  EXPECT_EQ(in_box.object, 0);
  EXPECT_FALSE(world->removed(0));
}

TEST(SimWorld, GenerateIsDeterministicForASeed) {
  const std::vector<ObjectType> set = PrimitiveObjectSet();
  for (const Scenario scenario : {Scenario::kPacked, Scenario::kPile}) {
    auto a = SimWorld::Generate(scenario, set, 5, 42, PhysicsOptions{});
    auto b = SimWorld::Generate(scenario, set, 5, 42, PhysicsOptions{});
    ASSERT_EQ(a->num_objects(), b->num_objects());
    for (int i = 0; i < a->num_objects(); ++i) {
      EXPECT_EQ(a->object(i).name, b->object(i).name);
      EXPECT_EQ(a->removed(i), b->removed(i));
      EXPECT_TRUE(a->ObjectPose(i).matrix() == b->ObjectPose(i).matrix());
    }
    auto c = SimWorld::Generate(scenario, set, 5, 43, PhysicsOptions{});
    bool differs = c->num_objects() != a->num_objects();
    for (int i = 0; !differs && i < a->num_objects(); ++i) {
      differs = !c->ObjectPose(i).isApprox(a->ObjectPose(i));
    }
    EXPECT_TRUE(differs);
  }
}

// Packed scenes start without interpenetration: after settling nothing moves.
void ExpectPackedScenesStayStill(const std::vector<ObjectType>& set, int seeds) {
  for (int seed = 0; seed < seeds; ++seed) {
    SCOPED_TRACE(seed);
    auto world = SimWorld::Generate(Scenario::kPacked, set, 5, seed, PhysicsOptions{});
    EXPECT_GE(world->num_objects(), 4);
    EXPECT_EQ(world->RemainingObjects().size(), static_cast<std::size_t>(world->num_objects()));
    std::vector<Eigen::Isometry3d> before;
    for (int i = 0; i < world->num_objects(); ++i) {
      before.push_back(world->ObjectPose(i));
      // Upright: the object's z stays up.
      EXPECT_GT(before.back().linear()(2, 2), std::cos(5.0 * kPi / 180.0));
    }
    world->Advance(1.0);
    for (int i = 0; i < world->num_objects(); ++i) {
      EXPECT_LT((world->ObjectPose(i).translation() - before[i].translation()).norm(), 0.002)
          << world->object(i).name;
      EXPECT_LT(RotationAngle(world->ObjectPose(i), before[i]), 1.0 * kPi / 180.0);
    }
  }
}

TEST(SimWorld, PackedPrimitiveScenesHaveNoInterpenetration) {
  ExpectPackedScenesStayStill(PrimitiveObjectSet(), 4);
}

TEST(SimWorld, PackedYcbScenesHaveNoInterpenetration) {
  if (!std::filesystem::is_directory(kYcbDir)) {
    GTEST_SKIP() << "shared YCB data not found at " << kYcbDir;
  }
  ExpectPackedScenesStayStill(YcbSet(), 3);
}

// Pile scenes keep most objects on the table, inside the workspace.
void ExpectPilesMostlyStay(const std::vector<ObjectType>& set, int seeds) {
  int placed = 0;
  int remaining = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    auto world = SimWorld::Generate(Scenario::kPile, set, 5, seed, PhysicsOptions{});
    EXPECT_EQ(world->num_objects(), 5);
    placed += world->num_objects();
    for (const int i : world->RemainingObjects()) {
      ++remaining;
      const Eigen::Vector3d p = world->ObjectPose(i).translation();
      EXPECT_LE(p.head<2>().cwiseAbs().maxCoeff(), 0.15);
      EXPECT_GT(p.z(), 0.0);
      EXPECT_LT(p.z(), 0.25);
    }
  }
  EXPECT_GE(remaining, 0.8 * placed);
}

TEST(SimWorld, PilePrimitiveScenesKeepMostObjectsOnTheTable) {
  ExpectPilesMostlyStay(PrimitiveObjectSet(), 4);
}

TEST(SimWorld, PileYcbScenesKeepMostObjectsOnTheTable) {
  if (!std::filesystem::is_directory(kYcbDir)) {
    GTEST_SKIP() << "shared YCB data not found at " << kYcbDir;
  }
  // MuJoCo prints a warning on stdout when its contact or constraint buffers
  // overflow: there must be none.
  testing::internal::CaptureStdout();
  ExpectPilesMostlyStay(YcbSet(), 3);
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
}

TEST(SimWorld, GraspsInAYcbPileKeepTheBookkeeping) {
  if (!std::filesystem::is_directory(kYcbDir)) {
    GTEST_SKIP() << "shared YCB data not found at " << kYcbDir;
  }
  testing::internal::CaptureStdout();
  auto world = SimWorld::Generate(Scenario::kPile, YcbSet(), 5, 11, PhysicsOptions{});
  for (const int i : world->RemainingObjects()) {
    if (world->removed(i)) continue;  // pushed out by an earlier attempt
    const Eigen::Vector3d p_W = world->ObjectPose(i).translation();
    const std::size_t before = world->RemainingObjects().size();
    const GraspOutcome outcome =
        world->ExecuteGrasp(TopDownGrasp(p_W + Eigen::Vector3d(0, 0, 0.02)));
    SCOPED_TRACE(GraspResultName(outcome.result));
    if (outcome.result == GraspResult::kSuccess) {
      ASSERT_GE(outcome.object, 0);
      EXPECT_TRUE(world->removed(outcome.object));
      EXPECT_GT(outcome.opening_m, 0.008);
      EXPECT_LT(world->RemainingObjects().size(), before);
    } else {
      EXPECT_LE(world->RemainingObjects().size(), before);
    }
  }
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
}

TEST(SimWorld, GeneratesAnEmptyRound) {
  auto world = SimWorld::Generate(Scenario::kPile, PrimitiveObjectSet(), 0, 1, PhysicsOptions{});
  EXPECT_EQ(world->num_objects(), 0);
  EXPECT_EQ(world->ExecuteGrasp(TopDownGrasp({0, 0, 0.05})).result, GraspResult::kMissed);
}

TEST(SimWorld, RemovedObjectsLeaveTheScene) {
  const ObjectType box = MakeBox({0.05, 0.05, 0.06}, 0.2);
  auto world = SimWorld::Create(
      {box, box}, {Translation(-0.05, 0, 0.03), Translation(0.05, 0, 0.03)}, PhysicsOptions{});
  world->RemoveObject(0);
  EXPECT_TRUE(world->removed(0));
  EXPECT_EQ(world->RemainingObjects(), std::vector<int>{1});
  world->Advance(0.5);
  EXPECT_GT(world->ObjectPose(0).translation().norm(), 10.0);
  EXPECT_LT((world->ObjectPose(1).translation() - Eigen::Vector3d(0.05, 0, 0.03)).norm(), 0.002);
  // An object placed outside the workspace is removed by Settle().
  auto outside = SimWorld::Create({box}, {Translation(0.3, 0, 0.03)}, PhysicsOptions{});
  outside->Settle(0.5);
  EXPECT_TRUE(outside->removed(0));
}

TEST(SimWorld, RejectsBadInput) {
  PhysicsOptions options;
  options.finger_force_n = -1.0;
  EXPECT_THAT([&] { SimWorld::Create({}, {}, options); },
              testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("PhysicsOptions: finger_force_n is -1; it must be positive")));
  EXPECT_THAT([] { SimWorld::Generate(Scenario::kPacked, {}, 5, 1, PhysicsOptions{}); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("the object set is empty")));
  const ObjectType box = MakeBox({0.05, 0.05, 0.06}, 0.2);
  EXPECT_THAT([&] { SimWorld::Create({box}, {}, PhysicsOptions{}); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("1 objects but 0 poses")));
  auto world = SimWorld::Create({box}, {Translation(0, 0, 0.03)}, PhysicsOptions{});
  EXPECT_THROW(world->object(1), std::out_of_range);
  EXPECT_THROW(world->ExecuteGrasp(TopDownGrasp({0, 0, 0.03}), -0.01), std::invalid_argument);
  EXPECT_THAT(
      [&] {
        world->ExecuteGrasp(TopDownGrasp({0, 0, 0.03}), 0.05, -0.01);
      },
      testing::ThrowsMessage<std::invalid_argument>(
          HasSubstr("pre_shape_width_m is -0.010000; it must be >= 0")));
  EXPECT_THROW(world->ExecuteGrasp(TopDownGrasp({0, 0, 0.03}), 0.05, NAN), std::invalid_argument);
  EXPECT_STREQ(GraspResultName(GraspResult::kCollisionAtPregrasp), "collision_at_pregrasp");
}

}  // namespace
}  // namespace sqgrasp::sim
