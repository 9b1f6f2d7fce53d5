#include "sqgrasp/pipeline/plan_output.h"

#include <nlohmann/json.hpp>

#include "sqgrasp/geometry/pose.h"

namespace sqgrasp {
namespace {

// Keys keep the order they are written in, so documents read like the schema.
using Json = nlohmann::ordered_json;

Json ToJson(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json WxyzJson(const Eigen::Matrix3d& R) {
  const Eigen::Vector4d q = QuaternionWxyz(R);
  return Json::array({q[0], q[1], q[2], q[3]});
}

std::string Text(const Json& document) { return document.dump(2) + "\n"; }

Json SuperquadricJson(const Superquadric& superquadric) {
  Json json;
  json["semi_axes_m"] = ToJson(superquadric.semi_axes());
  json["exponents"] = Json::array({superquadric.e1(), superquadric.e2()});
  json["position_m"] = ToJson(superquadric.center_W());
  json["orientation_wxyz"] = WxyzJson(superquadric.X_WO().rotation());
  return json;
}

// A failed fit has no residual or cost to report: they are null, not 0 (which
// would read as a perfect fit).
Json FitSummaryJson(const FitSummary& summary) {
  const bool failed = summary.termination == FitTermination::kFailed;
  Json json;
  json["rms_radial_m"] = failed ? Json(nullptr) : Json(summary.rms_radial_m);
  json["iterations"] = summary.iterations;
  json["time_ms"] = summary.time_ms;
  json["termination"] = ToString(summary.termination);
  json["message"] = summary.message;
  json["final_cost"] = failed ? Json(nullptr) : Json(summary.final_cost);
  return json;
}

// {"normal", "offset_m", "hull_m"}: the hull is the segmented table's convex
// hull (empty when the table was given, not found).
Json TableJson(const Plane& table, const std::vector<Eigen::Vector3d>& hull) {
  Json json;
  json["normal"] = ToJson(table.normal());
  json["offset_m"] = table.offset();
  json["hull_m"] = Json::array();
  for (const Eigen::Vector3d& p : hull) json["hull_m"].push_back(ToJson(p));
  return json;
}

// One entry of "objects": {"id", "num_points", "superquadric", "fit"}; the
// model of a failed fit is only a placeholder, so it is null.
Json ObjectJson(int id, int num_points, const FitResult& fit) {
  Json json;
  json["id"] = id;
  json["num_points"] = num_points;
  json["superquadric"] = fit.summary.termination == FitTermination::kFailed
                             ? Json(nullptr)
                             : SuperquadricJson(fit.superquadric);
  json["fit"] = FitSummaryJson(fit.summary);
  return json;
}

Json TimingJson(const TimingMs& timing) {
  Json json;
  json["perception"] = timing.perception;
  json["fitting"] = timing.fitting;
  json["grasps"] = timing.grasps;
  json["total"] = timing.total;
  return json;
}

// The document of fits in the camera frame: "table" only when there is one.
Json FitDocument(const std::optional<Plane>& table, const std::vector<Eigen::Vector3d>& hull,
                 const Json& objects, const TimingMs& timing) {
  Json document;
  document["schema"] = kResultSchema;
  document["frame"] = "camera";
  if (table) document["table"] = TableJson(*table, hull);
  document["objects"] = objects;
  document["grasps"] = Json::array();
  document["timing_ms"] = TimingJson(timing);
  return document;
}

Json GraspJson(const Grasp& grasp_C, const Eigen::Isometry3d& X_WC, int object_id, int rank,
               int object_rank) {
  const Eigen::Isometry3d X_WG = X_WC * grasp_C.X_WG;
  const GraspQuality& q = grasp_C.quality;
  Json json;
  json["object_id"] = object_id;
  json["rank"] = rank;
  json["object_rank"] = object_rank;
  json["score"] = grasp_C.score;
  json["position_m"] = ToJson(X_WG.translation());
  json["orientation_wxyz"] = WxyzJson(X_WG.linear());
  json["width_m"] = grasp_C.width_m;
  json["approach"] = ToJson(X_WG.linear().col(2));
  json["closing"] = ToJson(X_WG.linear().col(1));
  json["pregrasp_position_m"] = ToJson(X_WC * grasp_C.pregrasp_W);
  json["reachability"] = q.reachability ? Json(*q.reachability) : Json(nullptr);
  json["contacts_m"] = {ToJson(X_WC * grasp_C.contact_W[0]), ToJson(X_WC * grasp_C.contact_W[1])};
  json["closing_kind"] = ToString(grasp_C.kind);
  json["tilt_rad"] = grasp_C.tilt_rad;
  json["terms"] = {{"antipodal", q.antipodal}, {"approach", q.approach},   {"vertical", q.vertical},
                   {"centre", q.centre},       {"clearance", q.clearance}, {"width", q.width}};
  json["worst_contact_angle_rad"] = q.worst_contact_angle_rad;
  json["distance_to_centre_m"] = q.distance_to_centre_m;
  json["height_above_table_m"] = q.height_above_table_m;
  return json;
}

// Every object of a plan, in W: its model, num_grasps and no_grasp_reason.
Json PlannedObjectsJson(const PlanResult& plan, const Eigen::Isometry3d& X_WC) {
  Json objects = Json::array();
  for (std::size_t k = 0; k < plan.objects.size(); ++k) {
    const SceneObjectFit& fit = plan.scene.objects[k];
    const PlannedObject& planned = plan.objects[k];
    Json object;
    if (fit.fitted) {
      FitResult fit_W = fit.fit;
      fit_W.superquadric = fit.fit.superquadric.WithPose(X_WC * fit.fit.superquadric.X_WO());
      object = ObjectJson(static_cast<int>(fit.label), fit.num_points, fit_W);
    } else {
      object["id"] = fit.label;
      object["num_points"] = fit.num_points;
      object["superquadric"] = nullptr;
      object["fit"] = nullptr;
    }
    object["num_grasps"] = planned.num_grasps;
    object["hypotheses_skipped"] = planned.num_skipped;
    object["no_grasp_reason"] =
        planned.num_grasps > 0 ? Json(nullptr) : Json(planned.no_grasp_reason);
    objects.push_back(object);
  }
  return objects;
}

}  // namespace

std::string PlanJson(const PlanResult& plan, const PlannerOptions& options,
                     const OutputFrame& frame, int top_overall) {
  const Eigen::Isometry3d X_WC = frame.transform();
  Json document;
  document["schema"] = kResultSchema;
  document["frame"] = frame.name();
  if (frame.X_WC) {
    document["camera_pose"] = {{"position_m", ToJson(X_WC.translation())},
                               {"orientation_wxyz", WxyzJson(X_WC.linear())}};
  }
  document["gripper"] = {{"name", options.gripper.name},
                         {"max_opening_m", options.gripper.max_opening_m},
                         {"finger_depth_m", options.gripper.finger_depth_m}};
  const Segmentation& segmentation = plan.scene.segmentation;
  if (segmentation.table) {
    std::vector<Eigen::Vector3d> hull;
    for (const Eigen::Vector3d& p : segmentation.table->hull_m) hull.push_back(X_WC * p);
    document["table"] = TableJson(TransformPlane(X_WC, segmentation.table->plane), hull);
  } else {
    document["table"] = nullptr;
  }
  document["objects"] = PlannedObjectsJson(plan, X_WC);
  Json grasps = Json::array();
  for (std::size_t r = 0; r < plan.ranking.size(); ++r) {
    if (top_overall > 0 && static_cast<int>(r) >= top_overall) break;
    const RankedGrasp& ranked = plan.ranking[r];
    const int id = static_cast<int>(plan.scene.objects[ranked.object].label);
    grasps.push_back(
        GraspJson(plan.RankedGraspAt(r), X_WC, id, static_cast<int>(r) + 1, ranked.grasp + 1));
  }
  document["grasps"] = grasps;
  if (plan.pick_first) {
    document["pick_first"] = {{"object_id", plan.scene.objects[*plan.pick_first].label},
                              {"grasp_rank", 1}};
  } else {
    document["pick_first"] = nullptr;
  }
  document["timing_ms"] = {
      {"perception", plan.scene.perception_ms},
      {"fitting", plan.scene.fitting_ms},
      {"grasps", plan.grasps_ms},
      {"total", plan.total_ms},
      {"grasp_budget",
       options.grasp_budget_ms > 0.0 ? Json(options.grasp_budget_ms) : Json(nullptr)}};
  return Text(document);
}

std::string SceneFitJson(const SceneResult& scene) {
  Json objects = Json::array();
  for (const SceneObjectFit& object : scene.objects) {
    if (!object.fitted) continue;
    objects.push_back(ObjectJson(static_cast<int>(object.label), object.num_points, object.fit));
  }
  TimingMs timing;
  timing.perception = scene.perception_ms;
  timing.fitting = scene.fitting_ms;
  timing.total = scene.total_ms;
  std::optional<Plane> table;
  std::vector<Eigen::Vector3d> hull;
  if (scene.segmentation.table) {
    table = scene.segmentation.table->plane;
    hull = scene.segmentation.table->hull_m;
  }
  return Text(FitDocument(table, hull, objects, timing));
}

std::string ObjectFitJson(const FitResult& fit, int num_points, const std::optional<Plane>& table,
                          const TimingMs& timing) {
  Json objects = Json::array();
  objects.push_back(ObjectJson(1, num_points, fit));
  return Text(FitDocument(table, {}, objects, timing));
}

ViewerScene PlanViewerScene(const PlanResult& plan, const PlannerOptions& options,
                            const std::vector<Eigen::Vector3d>& points_C,
                            const Eigen::Vector3d& sensor_origin_C, const OutputFrame& frame,
                            const std::string& title) {
  const Eigen::Isometry3d X_WC = frame.transform();
  ViewerScene scene;
  scene.title = title;
  scene.frame = frame.name();
  scene.points.reserve(points_C.size());
  for (const Eigen::Vector3d& p : points_C) scene.points.push_back(X_WC * p);
  scene.labels = plan.scene.segmentation.labels;
  if (plan.scene.segmentation.table) {
    scene.table = TransformPlane(X_WC, plan.scene.segmentation.table->plane);
    for (const Eigen::Vector3d& p : plan.scene.segmentation.table->hull_m) {
      scene.table_hull_W.push_back(X_WC * p);
    }
  }
  for (std::size_t k = 0; k < plan.objects.size(); ++k) {
    const SceneObjectFit& fit = plan.scene.objects[k];
    ViewerObject object;
    object.id = static_cast<int>(fit.label);
    if (fit.fitted) {
      object.superquadric = fit.fit.superquadric.WithPose(X_WC * fit.fit.superquadric.X_WO());
    }
    object.num_grasps = plan.objects[k].num_grasps;
    object.no_grasp_reason = plan.objects[k].no_grasp_reason;
    scene.objects.push_back(object);
  }
  // Each object's best grasp, in the overall order (more boxes hide the scene).
  for (std::size_t r = 0; r < plan.ranking.size(); ++r) {
    if (plan.ranking[r].grasp != 0) continue;
    const Grasp& grasp = plan.RankedGraspAt(r);
    ViewerGrasp view;
    view.object_id = static_cast<int>(plan.scene.objects[plan.ranking[r].object].label);
    view.rank = static_cast<int>(r) + 1;
    view.score = options.grasp.formula == ScoreFormula::kNormalized ? grasp.score : 0.5;
    view.X_WG = X_WC * grasp.X_WG;
    view.width_m = grasp.width_m;
    view.pregrasp_W = X_WC * grasp.pregrasp_W;
    for (const GripperBox& body : GripperBodies(options.gripper, grasp.width_m)) {
      ViewerBox box;
      box.X_WB = view.X_WG * Eigen::Translation3d(body.center_G);
      box.half_extents_m = body.half_extents_m;
      view.bodies_W.push_back(box);
    }
    scene.grasps.push_back(view);
  }
  scene.camera_W = X_WC * sensor_origin_C;
  return scene;
}

}  // namespace sqgrasp
