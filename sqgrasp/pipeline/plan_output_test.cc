#include "sqgrasp/pipeline/plan_output.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>

#include "sqgrasp/geometry/sampling.h"
#include "sqgrasp/synthetic/depth_camera.h"

namespace sqgrasp {
namespace {

using Json = nlohmann::json;
using ::testing::HasSubstr;

// The demo scene planned once for every test here.
const PlanResult& DemoPlan() {
  static const PlanResult plan = [] {
    const DemoScene demo = MakeDemoScene();
    std::mt19937_64 rng(7);
    const DepthImage image = RenderDepthImage(demo.objects_W, demo.X_WC, {}, rng);
    return Planner(PlannerOptions()).Plan(image.points_C, Eigen::Vector3d::Zero());
  }();
  return plan;
}

Eigen::Vector3d Vec(const Json& array) {
  return Eigen::Vector3d(array.at(0).get<double>(), array.at(1).get<double>(),
                         array.at(2).get<double>());
}

TEST(PlanJson, IsTheSchemasDocumentWithEveryRankedGrasp) {
  const PlanResult& plan = DemoPlan();
  const std::string text = PlanJson(plan, PlannerOptions(), OutputFrame());
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  const Json doc = Json::parse(text);
  EXPECT_EQ(doc["schema"], "sqgrasp/1");
  EXPECT_EQ(doc["frame"], "camera");
  EXPECT_FALSE(doc.contains("camera_pose"));
  EXPECT_EQ(doc["gripper"]["name"], "franka");
  ASSERT_EQ(doc["objects"].size(), plan.objects.size());
  ASSERT_EQ(doc["grasps"].size(), plan.ranking.size());
  for (std::size_t r = 0; r < plan.ranking.size(); ++r) {
    const Json& grasp = doc["grasps"][r];
    EXPECT_EQ(grasp["rank"], r + 1);
    EXPECT_TRUE(Vec(grasp["position_m"]).isApprox(plan.RankedGraspAt(r).X_WG.translation()));
    EXPECT_GE(grasp["orientation_wxyz"][0].get<double>(), 0.0);
  }
  // At most top_overall grasps.
  EXPECT_EQ(Json::parse(PlanJson(plan, PlannerOptions(), OutputFrame(), 2))["grasps"].size(),
            std::min<std::size_t>(2, plan.ranking.size()));
}

TEST(PlanJson, AWorldFrameMovesEveryPoseAndNamesTheCamera) {
  const PlanResult& plan = DemoPlan();
  ASSERT_FALSE(plan.ranking.empty());
  OutputFrame frame;
  frame.X_WC = MakeDemoScene().X_WC;
  const Json doc = Json::parse(PlanJson(plan, PlannerOptions(), frame));
  EXPECT_EQ(doc["frame"], "world");
  EXPECT_TRUE(Vec(doc["camera_pose"]["position_m"]).isApprox(frame.X_WC->translation()));
  const Eigen::Vector3d p_W = *frame.X_WC * plan.RankedGraspAt(0).X_WG.translation();
  EXPECT_TRUE(Vec(doc["grasps"][0]["position_m"]).isApprox(p_W, 1e-12));
  // The table's up normal in the world of the demo is +z.
  EXPECT_NEAR(Vec(doc["table"]["normal"]).z(), 1.0, 0.02);
}

TEST(SceneFitJson, ListsTheFittedObjectsOnly) {
  SceneResult scene = DemoPlan().scene;
  ASSERT_GE(scene.objects.size(), 2u);
  scene.objects[1].fitted = false;
  scene.objects[1].error = "collinear";
  const Json doc = Json::parse(SceneFitJson(scene));
  EXPECT_EQ(doc["schema"], "sqgrasp/1");
  EXPECT_EQ(doc["objects"].size(), scene.objects.size() - 1);
  EXPECT_TRUE(doc["grasps"].empty());
  EXPECT_TRUE(doc.contains("table"));
}

TEST(ObjectFitJson, AFailedFitHasNoModel) {
  FitResult fit{Superquadric(Eigen::Vector3d(0.03, 0.04, 0.05), 1.0, 1.0), {}};
  fit.summary.termination = FitTermination::kFailed;
  fit.summary.message = "the solver found no valid start";
  const Json failed = Json::parse(ObjectFitJson(fit, 42, std::nullopt, TimingMs()));
  ASSERT_EQ(failed["objects"].size(), 1u);
  EXPECT_TRUE(failed["objects"][0]["superquadric"].is_null());
  EXPECT_EQ(failed["objects"][0]["fit"]["termination"], "failed");
  EXPECT_TRUE(failed["objects"][0]["fit"]["rms_radial_m"].is_null());
  EXPECT_TRUE(failed["objects"][0]["fit"]["final_cost"].is_null());
  EXPECT_THAT(failed["objects"][0]["fit"]["message"].get<std::string>(),
              HasSubstr("no valid start"));
  EXPECT_FALSE(failed.contains("table"));

  fit.summary.termination = FitTermination::kConverged;
  const Json ok =
      Json::parse(ObjectFitJson(fit, 42, Plane(Eigen::Vector3d::UnitZ(), 0.1), TimingMs()));
  EXPECT_EQ(ok["objects"][0]["num_points"], 42);
  EXPECT_TRUE(Vec(ok["objects"][0]["superquadric"]["semi_axes_m"])
                  .isApprox(Eigen::Vector3d(0.03, 0.04, 0.05)));
  EXPECT_TRUE(ok["table"]["hull_m"].empty());
}

TEST(PlanViewerScene, HoldsEachObjectsBestGraspInTheOutputFrame) {
  const PlanResult& plan = DemoPlan();
  const std::vector<Eigen::Vector3d> points = {Eigen::Vector3d(0, 0, 1)};
  OutputFrame frame;
  frame.X_WC = MakeDemoScene().X_WC;
  const ViewerScene scene =
      PlanViewerScene(plan, PlannerOptions(), points, Eigen::Vector3d::Zero(), frame, "demo");
  EXPECT_EQ(scene.frame, "world");
  EXPECT_EQ(scene.objects.size(), plan.objects.size());
  int with_grasps = 0;
  for (const PlannedObject& object : plan.objects) with_grasps += !object.grasps.empty();
  EXPECT_EQ(static_cast<int>(scene.grasps.size()), with_grasps);
  EXPECT_TRUE(scene.camera_W.isApprox(frame.X_WC->translation()));
  EXPECT_TRUE(scene.points[0].isApprox(*frame.X_WC * points[0]));
}

}  // namespace
}  // namespace sqgrasp
