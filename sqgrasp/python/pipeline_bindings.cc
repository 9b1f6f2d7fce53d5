#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sqgrasp/common/stopwatch.h"
#include "sqgrasp/geometry/superquadric.h"
#include "sqgrasp/grasp/grasp_options.h"
#include "sqgrasp/grasp/gripper.h"
#include "sqgrasp/pipeline/plan_output.h"
#include "sqgrasp/pipeline/planner.h"
#include "sqgrasp/pipeline/robot_filter.h"
#include "sqgrasp/pipeline/scene.h"
#include "sqgrasp/python/bindings.h"
#include "sqgrasp/robot/reach_map.h"
#include "sqgrasp/robot/robot_model.h"
#include "sqgrasp/viewer/html_view.h"

namespace sqgrasp::python {
namespace {

// The planner as Python sees it: the options, and the arm whose filter is
// composed per call (the base's pose in the planner's frame depends on the
// camera pose of the view).
struct PyPlanner {
  PlannerOptions options;
  std::optional<RobotModel> robot;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  std::optional<ReachabilityMap> map;
  std::shared_ptr<const Planner> planner;  // built once when there is no arm
};

// A plan and what its writers need: the options it was made with, the
// output frame, and the input points (for the viewer).
struct PyPlan {
  PlanResult plan;
  PlannerOptions options;
  OutputFrame frame;
  /// The input, kept alive without a copy (the viewer draws its points).
  CloudInput input;
};

// One ranked grasp's fields, in the output frame.
struct RankedArrays {
  std::vector<Eigen::Isometry3d> poses, pregrasp_poses;
  std::vector<double> widths, scores;
  std::vector<int> object_ids, object_indices;
};

RankedArrays Ranked(const PyPlan& p) {
  RankedArrays out;
  const Eigen::Isometry3d X_WC = p.frame.transform();
  for (std::size_t r = 0; r < p.plan.ranking.size(); ++r) {
    const Grasp& g = p.plan.RankedGraspAt(r);
    const Eigen::Isometry3d X_WG = X_WC * g.X_WG;
    Eigen::Isometry3d X_WQ = X_WG;
    X_WQ.translation() = X_WC * g.pregrasp_W;
    out.poses.push_back(X_WG);
    out.pregrasp_poses.push_back(X_WQ);
    out.widths.push_back(g.width_m);
    out.scores.push_back(g.score);
    const int object = p.plan.ranking[r].object;
    out.object_indices.push_back(object);
    out.object_ids.push_back(static_cast<int>(p.plan.scene.objects[object].label));
  }
  return out;
}

template <typename T>
py::array_t<T> ToArray(const std::vector<T>& values) {
  return py::array_t<T>(static_cast<py::ssize_t>(values.size()), values.data());
}

std::shared_ptr<PyPlan> RunPlan(const PyPlanner& self, const py::handle& cloud,
                                const py::handle& sensor_origin, const py::handle& camera_pose) {
  auto result = std::make_shared<PyPlan>();
  result->input = ToCloudInput(cloud, sensor_origin, "cloud");
  const CloudInput& input = result->input;
  if (!camera_pose.is_none()) result->frame.X_WC = ToIsometry(camera_pose, "camera_pose");
  {
    py::gil_scoped_release release;
    if (self.robot) {
      // plan --robot: X_BC = X_WB⁻¹ · X_WC, the filter's hooks share the arm.
      PlannerOptions options = self.options;
      RobotFilter(*self.robot, self.X_WB.inverse() * result->frame.transform(), options.gripper,
                  self.map)
          .ApplyTo(&options.grasp);
      const Planner planner(options);
      result->plan = planner.Plan(input.view);
      result->options = std::move(options);
    } else {
      result->plan = self.planner->Plan(input.view);
      result->options = self.options;
    }
  }
  return result;
}

const char kPlanResultDoc[] =
    "A plan: grasps in ranking order as arrays, the objects and their models, the table.\n\n"
    "Poses are in the output frame: the world frame when plan() was given camera_pose, else\n"
    "the cloud's (camera) frame. poses (M, 4, 4) X_WG (TCP; +z approach, +y closing),\n"
    "pregrasp_poses (M, 4, 4), widths (M,) metres, scores (M,), object_ids (M,) the\n"
    "objects' labels (sqgrasp/1 object_id), object_indices (M,) into `objects`.\n"
    "to_json() is the CLI's sqgrasp/1 document for the same input.";

}  // namespace

void BindPipeline(py::module_& m) {
  py::class_<SceneOptions> scene_options(
      m, "SceneOptions",
      "Options of the scene pipeline: segmentation (SegmentationOptions), fit (FitOptions), "
      "num_threads (0: all cores), min_cells_for_fit, max_fit_points, and the model-based split "
      "(model_split, split_min_rms_m, split_max_rms_ratio, split_min_part_points) and merge "
      "(model_merge, merge_min_explained).");
  DefOptionsInit<SceneOptions>(scene_options, "SceneOptions");
  scene_options.def_readwrite("segmentation", &SceneOptions::segmentation)
      .def_readwrite("fit", &SceneOptions::fit)
      .def_readwrite("num_threads", &SceneOptions::num_threads)
      .def_readwrite("min_cells_for_fit", &SceneOptions::min_cells_for_fit)
      .def_readwrite("max_fit_points", &SceneOptions::max_fit_points)
      .def_readwrite("model_split", &SceneOptions::model_split)
      .def_readwrite("split_min_rms_m", &SceneOptions::split_min_rms_m)
      .def_readwrite("split_max_rms_ratio", &SceneOptions::split_max_rms_ratio)
      .def_readwrite("split_min_part_points", &SceneOptions::split_min_part_points)
      .def_readwrite("model_merge", &SceneOptions::model_merge)
      .def_readwrite("merge_min_explained", &SceneOptions::merge_min_explained)
      .def("validate", &SceneOptions::Validate);

  py::class_<GraspOptions> grasp_options(
      m, "GraspOptions",
      "Options of grasp synthesis (docs/grasps.md), with the CLI's defaults; angles in radians. "
      "formula is 'normalized' or 'thesis'.");
  DefOptionsInit<GraspOptions>(grasp_options, "GraspOptions");
  grasp_options.def_readwrite("friction_coefficient", &GraspOptions::friction_coefficient)
      .def_readwrite("level_lines_within_rad", &GraspOptions::level_lines_within_rad)
      .def_readwrite("tilt_range_rad", &GraspOptions::tilt_range_rad)
      .def_readwrite("tilt_step_rad", &GraspOptions::tilt_step_rad)
      .def_readwrite("max_approach_angle_rad", &GraspOptions::max_approach_angle_rad)
      .def_readwrite("pregrasp_distance_m", &GraspOptions::pregrasp_distance_m)
      .def_readwrite("opening_margin_m", &GraspOptions::opening_margin_m)
      .def_readwrite("min_opening_margin_m", &GraspOptions::min_opening_margin_m)
      .def_readwrite("table_clearance_m", &GraspOptions::table_clearance_m)
      .def_readwrite("palm_clearance_m", &GraspOptions::palm_clearance_m)
      .def_readwrite("min_insertion_m", &GraspOptions::min_insertion_m)
      .def_readwrite("min_pad_overlap_m", &GraspOptions::min_pad_overlap_m)
      .def_readwrite("fingertip_contact_margin_m", &GraspOptions::fingertip_contact_margin_m)
      .def_readwrite("point_tolerance_m", &GraspOptions::point_tolerance_m)
      .def_readwrite("max_points_in_body", &GraspOptions::max_points_in_body)
      .def_readwrite("model_sample_spacing_m", &GraspOptions::model_sample_spacing_m)
      .def_readwrite("free_space_margin_m", &GraspOptions::free_space_margin_m)
      .def_readwrite("exact_collision", &GraspOptions::exact_collision)
      .def_readwrite("neighbour_clearance_m", &GraspOptions::neighbour_clearance_m)
      .def_readwrite("extra_heights", &GraspOptions::extra_heights)
      .def_readwrite("raised_object_min_m", &GraspOptions::raised_object_min_m)
      .def_readwrite("sampled_headings", &GraspOptions::sampled_headings)
      .def_property(
          "formula",
          [](const GraspOptions& o) {
            return o.formula == ScoreFormula::kNormalized ? "normalized" : "thesis";
          },
          [](GraspOptions& o, const std::string& name) {
            if (name == "normalized") {
              o.formula = ScoreFormula::kNormalized;
            } else if (name == "thesis") {
              o.formula = ScoreFormula::kThesis;
            } else {
              throw py::value_error("unknown score formula '" + name +
                                    "', use normalized or thesis");
            }
          })
      .def_readwrite("preferred_approach_W", &GraspOptions::preferred_approach_W)
      .def_readwrite("home_W", &GraspOptions::home_W)
      .def_readwrite("clearance_cap_m", &GraspOptions::clearance_cap_m)
      .def_readwrite("thesis_c", &GraspOptions::thesis_c)
      .def("validate", &GraspOptions::Validate);

  py::class_<PlannerOptions> planner_options(
      m, "PlannerOptions",
      "Options of the whole planner (the CLI's defaults): scene (SceneOptions), gripper "
      "(GripperSpec), grasp (GraspOptions), top_per_object (0: all), the obstacle grid "
      "(obstacle_voxel_m, obstacle_margin_m, obstacle_min_height_m, "
      "obstacle_min_points_per_cell), max_centre_outside_silhouette_m and grasp_budget_ms "
      "(the grasp stage's wall-time budget, 0: none).");
  DefOptionsInit<PlannerOptions>(planner_options, "PlannerOptions");
  planner_options.def_readwrite("scene", &PlannerOptions::scene)
      .def_readwrite("gripper", &PlannerOptions::gripper)
      .def_readwrite("grasp", &PlannerOptions::grasp)
      .def_readwrite("top_per_object", &PlannerOptions::top_per_object)
      .def_readwrite("obstacle_voxel_m", &PlannerOptions::obstacle_voxel_m)
      .def_readwrite("obstacle_margin_m", &PlannerOptions::obstacle_margin_m)
      .def_readwrite("obstacle_min_height_m", &PlannerOptions::obstacle_min_height_m)
      .def_readwrite("obstacle_min_points_per_cell", &PlannerOptions::obstacle_min_points_per_cell)
      .def_readwrite("max_centre_outside_silhouette_m",
                     &PlannerOptions::max_centre_outside_silhouette_m)
      .def_readwrite("grasp_budget_ms", &PlannerOptions::grasp_budget_ms)
      .def("validate", &PlannerOptions::Validate);

  py::class_<PyPlanner, std::shared_ptr<PyPlanner>>(m, "_Planner")
      .def(py::init([](const PlannerOptions& options, std::optional<RobotModel> robot,
                       const py::handle& robot_base, std::optional<ReachabilityMap> map) {
             auto self = std::make_shared<PyPlanner>();
             self->options = options;
             self->options.Validate();
             if (!robot && (!robot_base.is_none() || map)) {
               throw py::value_error("robot_base and reach need robot, pass e.g. robot='ur5'");
             }
             if (robot) {
               if (robot_base.is_none()) {
                 throw py::value_error(
                     "robot " + robot->name() +
                     " needs robot_base, the base's 4 x 4 pose in the world frame (the camera's "
                     "frame when plan() gets no camera_pose)");
               }
               self->X_WB = ToIsometry(robot_base, "robot_base");
               if (map && (map->robot() != robot->name() || map->dof() != robot->dof())) {
                 throw py::value_error("reach map is for " + map->robot() + ", not robot " +
                                       robot->name() + ", build it for the same arm");
               }
               // Checks the gripper and the base now, not at the first plan().
               RobotFilter(*robot, self->X_WB, self->options.gripper, map);
               self->robot = std::move(robot);
               self->map = std::move(map);
             } else {
               self->planner = std::make_shared<const Planner>(self->options);
             }
             return self;
           }),
           py::arg("options"), py::arg("robot") = py::none(), py::arg("robot_base") = py::none(),
           py::arg("reach") = py::none())
      .def_property_readonly("options", [](const PyPlanner& p) { return p.options; })
      .def("plan", &RunPlan, py::arg("cloud"), py::arg("sensor_origin") = py::none(),
           py::arg("camera_pose") = py::none());

  py::class_<PlannedObject>(m, "PlannedObject",
                            "Grasps planned for one scene object (index into the plan's "
                            "objects); see PlanResult.objects for the model.")
      .def_readonly("num_grasps", &PlannedObject::num_grasps)
      .def_readonly("no_grasp_reason", &PlannedObject::no_grasp_reason)
      .def_readonly("num_hypotheses", &PlannedObject::num_hypotheses)
      .def_readonly("num_skipped", &PlannedObject::num_skipped);

  py::class_<PyPlan, std::shared_ptr<PyPlan>>(m, "PlanResult", kPlanResultDoc)
      .def_property_readonly(
          "frame", [](const PyPlan& p) { return p.frame.name(); },
          "'camera' or 'world' (plan() was given camera_pose).")
      .def_property_readonly("camera_pose",
                             [](const PyPlan& p) { return IsometryToArray(p.frame.transform()); })
      .def_property_readonly("gripper", [](const PyPlan& p) { return p.options.gripper; })
      .def_property_readonly("options", [](const PyPlan& p) { return p.options; })
      .def_property_readonly("num_grasps", [](const PyPlan& p) { return p.plan.ranking.size(); })
      .def("__len__", [](const PyPlan& p) { return p.plan.ranking.size(); })
      .def_property_readonly("poses",
                             [](const PyPlan& p) { return IsometriesToArray(Ranked(p).poses); })
      .def_property_readonly(
          "pregrasp_poses",
          [](const PyPlan& p) { return IsometriesToArray(Ranked(p).pregrasp_poses); })
      .def_property_readonly("widths", [](const PyPlan& p) { return ToArray(Ranked(p).widths); })
      .def_property_readonly("scores", [](const PyPlan& p) { return ToArray(Ranked(p).scores); })
      .def_property_readonly("object_ids",
                             [](const PyPlan& p) { return ToArray(Ranked(p).object_ids); })
      .def_property_readonly("object_indices",
                             [](const PyPlan& p) { return ToArray(Ranked(p).object_indices); })
      .def_property_readonly(
          "segmentation", [](const PyPlan& p) { return p.plan.scene.segmentation; },
          "The Segmentation (labels per input point).")
      .def_property_readonly(
          "table",
          [](const PyPlan& p) -> std::optional<Plane> {
            if (!p.plan.scene.segmentation.table) return std::nullopt;
            return TransformPlane(p.frame.transform(), p.plan.scene.segmentation.table->plane);
          },
          "The table plane in the output frame, or None.")
      .def_property_readonly("_object_models",
                             [](const PyPlan& p) {
                               // The models in the output frame; None for an object without one.
                               std::vector<std::optional<Superquadric>> models;
                               for (const SceneObjectFit& fit : p.plan.scene.objects) {
                                 if (!fit.fitted) {
                                   models.emplace_back();
                                   continue;
                                 }
                                 const Superquadric& sq = fit.fit.superquadric;
                                 models.emplace_back(sq.WithPose(p.frame.transform() * sq.X_WO()));
                               }
                               return models;
                             })
      .def_property_readonly("_scene_objects", [](const PyPlan& p) { return p.plan.scene.objects; })
      .def_property_readonly("_planned_objects", [](const PyPlan& p) { return p.plan.objects; })
      .def_property_readonly(
          "pick_first", [](const PyPlan& p) -> std::optional<int> { return p.plan.pick_first; },
          "Index into objects of the object to pick first, or None.")
      .def_property_readonly("timing_ms",
                             [](const PyPlan& p) {
                               py::dict t;
                               t["perception"] = p.plan.scene.perception_ms;
                               t["fitting"] = p.plan.scene.fitting_ms;
                               t["grasps"] = p.plan.grasps_ms;
                               t["total"] = p.plan.total_ms;
                               return t;
                             })
      .def(
          "to_json",
          [](const PyPlan& p, int top_overall) {
            if (top_overall < 0) {
              throw py::value_error("top_overall is " + std::to_string(top_overall) +
                                    ", pass 0 (all) or the number of grasps to list");
            }
            return PlanJson(p.plan, p.options, p.frame, top_overall);
          },
          py::arg("top_overall") = 0,
          "The sqgrasp/1 document, as `sqgrasp plan` writes it for the same input and "
          "options (one writer serves both).")
      .def(
          "to_html",
          [](const PyPlan& p, const std::string& title) {
            const std::vector<Eigen::Vector3d> points_C(p.input.view.points.begin(),
                                                        p.input.view.points.end());
            return RenderViewerHtml(PlanViewerScene(p.plan, p.options, points_C,
                                                    p.input.view.sensor_origin, p.frame, title));
          },
          py::arg("title") = "sqgrasp plan",
          "The self-contained viewer page of `sqgrasp plan --html`, as text.");

  py::class_<SceneObjectFit>(m, "SceneObjectFit", "One segmented object and its model.")
      .def_readonly("label", &SceneObjectFit::label)
      .def_readonly("num_points", &SceneObjectFit::num_points)
      .def_readonly("fitted", &SceneObjectFit::fitted)
      .def_readonly("error", &SceneObjectFit::error)
      .def_property_readonly("_fit", [](const SceneObjectFit& o) { return o.fit; });

  py::class_<SceneResult>(m, "SceneResult",
                          "fit_scene()'s result: the segmentation and one fit per object.")
      .def_readonly("segmentation", &SceneResult::segmentation)
      .def_readonly("objects", &SceneResult::objects)
      .def_readonly("num_splits", &SceneResult::num_splits)
      .def_readonly("num_merges", &SceneResult::num_merges)
      .def_readonly("perception_ms", &SceneResult::perception_ms)
      .def_readonly("fitting_ms", &SceneResult::fitting_ms)
      .def_readonly("total_ms", &SceneResult::total_ms)
      .def("to_json", &SceneFitJson, "The sqgrasp/1 document of `sqgrasp fit SCENE`.");

  // For bench/plan_bench.py: the wall time of one Planner::Plan() call made
  // from C++ on the same view, without the Python layer, milliseconds.
  m.def(
      "_time_plan_cpp",
      [](const PyPlanner& self, const PointCloud& cloud) {
        if (!self.planner)
          throw py::value_error("_time_plan_cpp: only for a planner without a robot");
        py::gil_scoped_release release;
        const Stopwatch stopwatch;
        const PlanResult plan = self.planner->Plan(CloudView(cloud));
        const double ms = stopwatch.ElapsedMs();
        return std::make_pair(ms, plan.ranking.size());
      },
      py::arg("planner"), py::arg("cloud"));

  m.def(
      "_fit_scene",
      [](const py::handle& cloud, const SceneOptions& options, const py::handle& sensor_origin) {
        const CloudInput input = ToCloudInput(cloud, sensor_origin, "cloud");
        py::gil_scoped_release release;
        return FitScene(input.view, options);
      },
      py::arg("cloud"), py::arg("options"), py::arg("sensor_origin") = py::none());
}

}  // namespace sqgrasp::python
