// sqgrasp's planner on rendered views of single YCB objects: regressions
// found in the clutter-removal runs, pinned on the simulator's own views.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/pipeline/planner.h"
#include "sqgrasp/sim/depth_renderer.h"
#include "sqgrasp/sim/object_set.h"
#include "sqgrasp/sim/physics.h"

namespace sqgrasp::sim {
namespace {

const std::string kYcbDir = std::string(SQGRASP_SHARED_DATA_DIR) + "/ycb";

TEST(PlannerOnSimViews, NoGraspOnAModelFittedBesideACupsInside) {
  // The small YCB cup at scale 0.8 seen from GIGA's viewing circle: the
  // segmentation cuts the cup's concave inside from its rim, and one piece's
  // model lies 2 cm beside the cup, where the hand closed on air. The
  // silhouette check (PlannerOptions::max_centre_outside_silhouette_m) drops
  // that model; without it, its grasps rank first.
  if (!std::filesystem::is_directory(kYcbDir)) {
    GTEST_SKIP() << "shared YCB data not found at " << kYcbDir;
  }
  const std::vector<ObjectType> set = LoadObjectSet(kYcbDir);
  const ObjectType* cup = nullptr;
  for (const ObjectType& type : set) {
    if (type.name == "065-a_cups") cup = &type;
  }
  ASSERT_NE(cup, nullptr);
  const ObjectType scaled = cup->Scaled(0.8);
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WO.translation() = Eigen::Vector3d(0.02, -0.03, -scaled.min_corner().z() + 5e-4);
  auto world = SimWorld::Create({scaled}, {X_WO}, PhysicsOptions{});
  world->Settle();
  const Eigen::Isometry3d X_WC =
      LookAtCamera(Eigen::Vector3d::Zero(), 0.6, 1.0471975511965976, 0.0);
  const DepthView view = DepthRenderer().Render({{&world->object(0).visual, world->ObjectPose(0)}},
                                                X_WC, CameraModel{}, DepthNoise{}, 7);
  const PointCloud cloud = ViewCloud(view);
  const Eigen::Vector3d centre_W = world->ObjectPose(0).translation();
  // The farthest grasp from the cup's axis, horizontally, in W.
  const auto farthest = [&](const PlanResult& plan) {
    double worst = 0.0;
    for (std::size_t r = 0; r < plan.ranking.size(); ++r) {
      const Eigen::Vector3d p_W = X_WC * plan.RankedGraspAt(r).X_WG.translation();
      worst = std::max(worst, (p_W - centre_W).head<2>().norm());
    }
    return worst;
  };
  PlannerOptions unchecked;
  unchecked.max_centre_outside_silhouette_m = -1.0;
  const PlanResult without = Planner(unchecked).Plan(cloud);
  EXPECT_GT(farthest(without), 0.04);
  const PlanResult with = Planner(PlannerOptions()).Plan(cloud);
  EXPECT_LT(farthest(with), 0.03);
  bool named = false;
  for (const PlannedObject& object : with.objects) {
    named |= object.no_grasp_reason.find("outside the object's silhouette") != std::string::npos;
  }
  EXPECT_TRUE(named);
}

}  // namespace
}  // namespace sqgrasp::sim
