#include "sqgrasp/pipeline/planner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/perception/cloud_io.h"
#include "sqgrasp/pipeline/internal/silhouette.h"
#include "sqgrasp/synthetic/depth_camera.h"
#include "sqgrasp/synthetic/view.h"
#include "sqgrasp/testing/grasp_checks.h"

namespace sqgrasp {
namespace {

using Eigen::Vector3d;
using ::testing::HasSubstr;

// Every kept grasp meets the invariants on the model it was planned on and
// the detected table; the ranking is sorted and complete.
void CheckPlan(const PlanResult& plan, const PlannerOptions& options) {
  ASSERT_TRUE(plan.scene.segmentation.table.has_value());
  const Plane& table = plan.scene.segmentation.table->plane;
  std::size_t kept = 0;
  for (const PlannedObject& object : plan.objects) {
    const SceneObjectFit& fit = plan.scene.objects[object.scene_index];
    EXPECT_LE(object.grasps.size(), static_cast<std::size_t>(options.top_per_object));
    EXPECT_GE(object.num_grasps, static_cast<int>(object.grasps.size()));
    EXPECT_EQ(object.grasps.empty(), !object.no_grasp_reason.empty()) << object.no_grasp_reason;
    for (const Grasp& grasp : object.grasps) {
      EXPECT_EQ(grasp.object_index, object.scene_index);
      EXPECT_TRUE(test::GraspMeetsInvariants(grasp, fit.fit.superquadric, table, options.gripper,
                                             options.grasp));
    }
    kept += object.grasps.size();
  }
  ASSERT_EQ(plan.ranking.size(), kept);
  for (std::size_t r = 1; r < plan.ranking.size(); ++r) {
    EXPECT_GE(plan.RankedGraspAt(r - 1).score, plan.RankedGraspAt(r).score);
  }
  if (kept > 0) {
    ASSERT_TRUE(plan.pick_first.has_value());
    EXPECT_EQ(*plan.pick_first, plan.ranking.front().object);
  }
}

TEST(Planner, DemoSceneEveryObjectGetsValidGrasps) {
  const DemoScene demo = MakeDemoScene();
  std::mt19937_64 rng(7);
  const DepthImage image = RenderDepthImage(demo.objects_W, demo.X_WC, {}, rng);
  PlannerOptions options;
  const Planner planner(options);
  const PlanResult plan = planner.Plan(image.points_C, Vector3d::Zero());
  ASSERT_EQ(plan.objects.size(), demo.objects_W.size());
  CheckPlan(plan, options);
  for (const PlannedObject& object : plan.objects) {
    EXPECT_GT(object.num_grasps, 0) << object.no_grasp_reason;
  }
  EXPECT_GT(plan.grasps_ms, 0.0);
  EXPECT_GE(plan.total_ms, plan.grasps_ms);
}

TEST(Planner, UprightBoxInASceneIsClosedAcrossItsSmallerSide) {
  // 6 cm x 7 cm x 12 cm box (both sides fit the 8 cm opening), turned by
  // 0.5 rad, and a can beside it.
  const std::vector<Superquadric> objects = {
      StandingSuperquadric(0.0, 0.0, {0.03, 0.035, 0.06}, 0.1, 0.1, 0.5),
      StandingSuperquadric(0.05, 0.15, {0.03, 0.03, 0.05}, 0.1, 1.0)};
  const Eigen::Isometry3d X_WC = LookAtCamera(Vector3d(-0.5, 0.2, 0.55), Vector3d(0, 0.05, 0.04));
  std::mt19937_64 rng(3);
  const DepthImage image = RenderDepthImage(objects, X_WC, {}, rng);
  const PlannerOptions options;
  const PlanResult plan = Planner(options).Plan(image.points_C, Vector3d::Zero());
  CheckPlan(plan, options);
  // The box is the object whose fitted centre is nearest the truth's.
  const Vector3d truth_C = image.objects_C[0].center_W();
  int box = -1;
  for (std::size_t k = 0; k < plan.objects.size(); ++k) {
    if ((plan.scene.objects[k].fit.superquadric.center_W() - truth_C).norm() < 0.02) box = k;
  }
  ASSERT_GE(box, 0);
  ASSERT_FALSE(plan.objects[box].grasps.empty()) << plan.objects[box].no_grasp_reason;
  const Vector3d small_side_C = image.objects_C[0].X_WO().linear().col(0);
  const Vector3d closing = plan.objects[box].grasps.front().closing_W();
  EXPECT_GT(std::abs(closing.dot(small_side_C)), std::cos(15.0 * kPi / 180));
}

TEST(Planner, ObjectWiderThanTheOpeningIsKeptWithAReason) {
  const std::vector<Superquadric> objects = {
      StandingSuperquadric(0.0, -0.1, {0.07, 0.065, 0.05}, 0.1, 0.1, 0.2),
      StandingSuperquadric(0.0, 0.12, {0.03, 0.03, 0.05}, 0.1, 1.0)};
  const Eigen::Isometry3d X_WC = LookAtCamera(Vector3d(-0.55, 0.0, 0.55), Vector3d(0, 0, 0.04));
  std::mt19937_64 rng(4);
  const DepthImage image = RenderDepthImage(objects, X_WC, {}, rng);
  const PlannerOptions options;
  const PlanResult plan = Planner(options).Plan(image.points_C, Vector3d::Zero());
  ASSERT_EQ(plan.objects.size(), 2u);
  CheckPlan(plan, options);
  int without = 0;
  for (const PlannedObject& object : plan.objects) {
    if (object.num_grasps == 0) {
      ++without;
      EXPECT_THAT(object.no_grasp_reason, HasSubstr("wider than the gripper's maximum opening"));
    }
  }
  EXPECT_EQ(without, 1);
  ASSERT_TRUE(plan.pick_first.has_value());
  EXPECT_GT(plan.objects[*plan.pick_first].num_grasps, 0);
}

TEST(Planner, PlanNextPicksTheBestObjectAndSaysWhenTheTableIsClear) {
  const DemoScene demo = MakeDemoScene();
  std::mt19937_64 rng(8);
  const DepthImage image = RenderDepthImage(demo.objects_W, demo.X_WC, {}, rng);
  const Planner planner{PlannerOptions()};
  const NextPick next = planner.PlanNext(image.points_C, Vector3d::Zero());
  ASSERT_TRUE(next.found) << next.reason;
  EXPECT_EQ(next.grasp.score, next.plan.RankedGraspAt(0).score);
  EXPECT_EQ(next.label, next.plan.scene.objects[next.object].label);

  // The same table without objects.
  std::vector<Vector3d> table_only;
  for (std::size_t i = 0; i < image.points_C.size(); ++i) {
    if (image.labels[i] == -1) table_only.push_back(image.points_C[i]);
  }
  const NextPick clear = planner.PlanNext(table_only, Vector3d::Zero());
  EXPECT_FALSE(clear.found);
  EXPECT_THAT(clear.reason, HasSubstr("the table is clear"));
}

TEST(CentreOutsideSilhouette, MeasuresHowFarTheCentreLiesBesideThePoints) {
  // A 4 cm x 4 cm patch 0.5 m in front of the sensor.
  std::vector<Vector3d> patch;
  for (double x = -0.02; x <= 0.02 + 1e-12; x += 0.005) {
    for (double y = -0.02; y <= 0.02 + 1e-12; y += 0.005) patch.emplace_back(x, y, 0.5);
  }
  const Vector3d sensor = Vector3d::Zero();
  // Behind the patch (the unseen depth of the object): inside.
  EXPECT_EQ(internal::CentreOutsideSilhouette(patch, Vector3d(0.01, 0.0, 0.55), sensor), 0.0);
  // Beside it: 3 cm to the side at 0.5 m is 1 cm beyond the patch's edge.
  EXPECT_NEAR(internal::CentreOutsideSilhouette(patch, Vector3d(0.03, 0.0, 0.5), sensor), 0.01,
              1e-9);
  // The same direction farther away is as far outside (in the patch's metres).
  EXPECT_NEAR(internal::CentreOutsideSilhouette(patch, Vector3d(0.06, 0.0, 1.0), sensor), 0.01,
              1e-9);
  EXPECT_TRUE(std::isinf(internal::CentreOutsideSilhouette(patch, Vector3d(0, 0, -0.1), sensor)));
  EXPECT_EQ(internal::CentreOutsideSilhouette({}, Vector3d::Zero(), sensor), 0.0);
}

TEST(PlannerOptions, ValidateNamesTheField) {
  PlannerOptions options;
  options.top_per_object = -2;
  EXPECT_THROW(options.Validate(), std::invalid_argument);
  options = PlannerOptions();
  options.obstacle_voxel_m = 0.0;
  try {
    Planner planner(options);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("obstacle_voxel_m is 0"));
  }
}

// Real scans: every grasp the planner outputs meets the invariants.
void CheckScanGrasps(const std::string& file, std::optional<CropBox> crop, int min_points,
                     int min_graspable, double max_opening_m = 0.08) {
  const std::string path = std::string(SQGRASP_SHARED_DATA_DIR) + "/scans/" + file;
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data not found: " << path;
  const PointCloud cloud = ReadPointCloud(path);
  PlannerOptions options;
  // The counts below are the synthesis's, not the machine's: no wall-time
  // budget (on the 50-segment scan it runs out, and how many objects keep
  // grasps then depends on the load).
  options.grasp_budget_ms = 0.0;
  options.gripper.max_opening_m = max_opening_m;
  options.scene.segmentation.crop_box = crop;
  options.scene.segmentation.min_object_points = min_points;
  const PlanResult plan = Planner(options).Plan(cloud.points, cloud.sensor_origin);
  CheckPlan(plan, options);
  int graspable = 0;
  std::string reasons;
  for (const PlannedObject& object : plan.objects) {
    graspable += object.num_grasps > 0;
    const Superquadric& sq = plan.scene.objects[object.scene_index].fit.superquadric;
    std::ostringstream line;
    line << "\n  object " << object.scene_index << " (semi-axes " << sq.semi_axes().transpose()
         << ", e " << sq.e1() << " " << sq.e2() << "): " << object.num_grasps << " grasps "
         << object.no_grasp_reason;
    reasons += line.str();
  }
  EXPECT_GE(graspable, min_graspable) << reasons;
}

TEST(PlannerOnScans, TableMug) { CheckScanGrasps("table_mug.pcd", std::nullopt, 100, 1); }

TEST(PlannerOnScans, StereoMug) {
  CheckScanGrasps("table_scene_mug_stereo_textured.pcd", std::nullopt, 1000, 1);
}

TEST(PlannerOnScans, MilkCloroxDetergent) {
  // All three are 10–13 cm across (as fitted) in every direction: nothing
  // fits the Franka hand's 8 cm (each object gets the reason) ...
  CheckScanGrasps("milk_cartoon_all_small_clorox.pcd",
                  CropBox{Vector3d(-1.0, -1.0, 0.0), Vector3d(1.0, 1.0, 1.3)}, 1500, 0);
  // ... and a 16 cm hand grasps them all.
  CheckScanGrasps("milk_cartoon_all_small_clorox.pcd",
                  CropBox{Vector3d(-1.0, -1.0, 0.0), Vector3d(1.0, 1.0, 1.3)}, 1500, 3, 0.16);
}

TEST(PlannerOnScans, SixPack) {
  // Kinect clutter: 50 segments, most of them furniture, slivers or wider
  // than the hand; the bottles' tops and a few small pieces are graspable.
  CheckScanGrasps("region_growing_rgb_tutorial.pcd", std::nullopt, 100, 3);
}

}  // namespace
}  // namespace sqgrasp
