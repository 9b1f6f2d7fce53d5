// sqgrasp plan: grasps on the objects of a scene, as sqgrasp/1 JSON and an
// optional HTML viewer; with --robot, only those the arm can execute.

#include <Eigen/Geometry>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/apps/cli_io.h"
#include "sqgrasp/apps/commands.h"
#include "sqgrasp/apps/scene_args.h"
#include "sqgrasp/common/format.h"
#include "sqgrasp/grasp/gripper.h"
#include "sqgrasp/pipeline/plan_output.h"
#include "sqgrasp/pipeline/planner.h"
#include "sqgrasp/pipeline/robot_filter.h"
#include "sqgrasp/robot/reach_map.h"
#include "sqgrasp/robot/robot_model.h"

namespace sqgrasp::cli {
namespace {

struct PlanArgs {
  std::string input;
  SceneArgs scene;
  std::string gripper = "franka";
  std::vector<double> camera_pose;
  int top = 5;
  int top_overall = 0;
  double friction = 0.5;
  std::string score = "normalized";
  int threads = 0;
  double grasp_budget_ms = 50.0;
  std::string robot;
  std::vector<double> robot_base;
  std::string reach;
  std::string output;
  std::string html;
};

PlannerOptions BuildPlannerOptions(const PlanArgs& args) {
  PlannerOptions options;
  options.scene.segmentation = BuildSegmentationOptions(args.scene);
  options.scene.model_split = !args.scene.no_model_split;
  options.scene.model_merge = !args.scene.no_model_merge;
  options.gripper = LoadGripper(args.gripper);
  if (args.top < 0) {
    throw UsageError("--top is " + std::to_string(args.top) +
                     ", pass 0 (all) or the number of grasps to keep per object");
  }
  if (args.top_overall < 0) {
    throw UsageError("--top-overall is " + std::to_string(args.top_overall) +
                     ", pass 0 (all) or the number of grasps to list");
  }
  if (args.threads < 0) {
    throw UsageError("--threads is " + std::to_string(args.threads) +
                     ", pass 0 (all cores) or a positive count");
  }
  options.top_per_object = args.top;
  options.scene.num_threads = args.threads;
  options.grasp.friction_coefficient = args.friction;
  if (!(args.grasp_budget_ms >= 0.0 && args.grasp_budget_ms <= 1e6)) {
    throw UsageError("--grasp-budget-ms is " + FormatNumber(args.grasp_budget_ms) +
                     "; give milliseconds in [0, 1e6] (0: no budget)");
  }
  options.grasp_budget_ms = args.grasp_budget_ms;
  if (args.score == "normalized") {
    options.grasp.formula = ScoreFormula::kNormalized;
  } else if (args.score == "thesis") {
    options.grasp.formula = ScoreFormula::kThesis;
  } else {
    throw UsageError("unknown --score '" + args.score + "', use normalized or thesis");
  }
  options.Validate();
  return options;
}

// The arm of `plan --robot`: the base's pose in the world frame (the
// camera's without --camera-pose), the gripper's TCP offset, and the map
// of --reach, which must be for the same arm.
RobotFilter PlanRobotFilter(const PlanArgs& args, const OutputFrame& frame,
                            const GripperSpec& gripper) {
  if (args.robot_base.empty()) {
    throw UsageError("--robot " + args.robot +
                     " needs --robot-base X Y Z QW QX QY QZ, the base's pose in the world "
                     "frame (the camera's without --camera-pose)");
  }
  RobotModel model = LoadRobotArg(args.robot, "--robot");
  const Eigen::Isometry3d X_WB = ParsePose(args.robot_base, "--robot-base");
  std::optional<ReachabilityMap> map;
  if (!args.reach.empty()) {
    map = ReachabilityMap::Load(args.reach);
    if (map->robot() != model.name() || map->dof() != model.dof()) {
      throw UsageError("--reach map '" + args.reach + "' is for " + map->robot() +
                       ", not --robot " + model.name() + ", build it for the same arm");
    }
  }
  // The planner's frame is the camera's: X_BC = X_WB⁻¹ · X_WC.
  return RobotFilter(std::move(model), X_WB.inverse() * frame.transform(), gripper, std::move(map));
}

int RunPlan(const PlanArgs& args) {
  PlannerOptions options = BuildPlannerOptions(args);
  OutputFrame frame;
  if (!args.camera_pose.empty()) frame.X_WC = ParsePose(args.camera_pose, "--camera-pose");
  if (args.robot.empty() && (!args.robot_base.empty() || !args.reach.empty())) {
    throw UsageError("--robot-base and --reach need --robot, pass e.g. --robot ur5");
  }
  // The hooks share the arm: the filter itself need not outlive this line.
  if (!args.robot.empty()) PlanRobotFilter(args, frame, options.gripper).ApplyTo(&options.grasp);
  if (!args.output.empty()) CheckOutputPath(args.output);
  if (!args.html.empty()) CheckOutputPath(args.html);

  const PointCloud cloud = ReadSceneCloud(args.input, args.scene.intrinsics);
  const Planner planner(options);
  const PlanResult plan = planner.Plan(cloud);
  WarnWithoutTable("plan", plan.scene.segmentation, args.input);
  EmitPlan(plan, options, frame, args.top_overall, cloud.points, cloud.sensor_origin,
           "sqgrasp plan " + args.input, args.output, args.html);
  int graspable = 0;
  for (const PlannedObject& object : plan.objects) graspable += object.num_grasps > 0;
  std::fprintf(stderr,
               "sqgrasp plan: %zu objects, %d graspable, %zu grasps listed, in %.1f ms "
               "(perception %.1f, fitting %.1f, grasps %.1f)%s%s\n",
               plan.objects.size(), graspable, plan.ranking.size(), plan.total_ms,
               plan.scene.perception_ms, plan.scene.fitting_ms, plan.grasps_ms,
               args.html.empty() ? "" : "; viewer in ", args.html.c_str());
  return kExitSuccess;
}

}  // namespace

Command AddPlanCommand(CLI::App& app) {
  auto args = std::make_shared<PlanArgs>();
  CLI::App* plan = app.add_subcommand(
      "plan",
      "Plan parallel-jaw grasps on the objects of a scene: find the table, split the objects, "
      "fit superquadrics and compute antipodal grasps from them, collision-checked against the "
      "table, the other objects and the observed points; write the ranked grasps as sqgrasp/1 "
      "JSON and optionally an HTML viewer.");
  plan->add_option("INPUT", args->input,
                   "Scene in the camera frame, metres: .pcd, .ply, or a 16-bit depth .png with "
                   "--intrinsics.")
      ->required()
      ->type_name("FILE");
  AddSceneOptions(plan, &args->scene, "--segmentation");
  plan->add_option("--gripper", args->gripper,
                   "Built-in gripper (franka, robotiq-2f85, pr2) or a YAML description "
                   "(docs/grasps.md).")
      ->type_name("NAME|FILE.yaml")
      ->capture_default_str();
  plan->add_option("--camera-pose", args->camera_pose,
                   "Camera pose in the world frame (position in metres, unit quaternion w "
                   "first); the output is then in the world frame, else in the camera's.")
      ->expected(7)
      ->allow_extra_args(false)
      ->delimiter(',')
      ->type_name("X Y Z QW QX QY QZ");
  plan->add_option("--top", args->top, "Grasps kept per object, best first (0: all).")
      ->capture_default_str();
  plan->add_option("--top-overall", args->top_overall,
                   "Grasps listed in all, best first, after the per-object cut (0: all).")
      ->capture_default_str();
  plan->add_option("--friction", args->friction,
                   "Friction coefficient: contact normals must lie within atan(MU) of the "
                   "closing line.")
      ->type_name("MU")
      ->capture_default_str();
  plan->add_option("--score", args->score,
                   "normalized (terms in [0, 1], weighted; docs/grasps.md) or thesis (eq. 5.11 "
                   "as printed, for comparison).")
      ->type_name("normalized|thesis")
      ->capture_default_str();
  plan->add_option("--threads", args->threads, "Threads for the objects (0: all cores).")
      ->capture_default_str();
  plan->add_option("--grasp-budget-ms", args->grasp_budget_ms,
                   "Wall-time budget of the grasp stage (after fitting): hypotheses are tried "
                   "best first and those not started when it runs out are skipped (each "
                   "object's hypotheses_skipped); 0: no budget.")
      ->type_name("MS")
      ->capture_default_str();
  plan->add_option("--robot", args->robot,
                   "Keep only grasps the arm can execute: IK with joint limits, self-collision, "
                   "the floor and the table (when the base is not below it) for the grasp and "
                   "the pre-grasp tool poses (the gripper's TCP offset composed once).")
      ->type_name("ur5|ur5e|panda|ROBOT.yaml");
  plan->add_option("--robot-base", args->robot_base,
                   "With --robot: the base's pose in the world frame (the camera's frame "
                   "without --camera-pose).")
      ->expected(7)
      ->allow_extra_args(false)
      ->delimiter(',')
      ->type_name("X Y Z QW QX QY QZ");
  plan->add_option("--reach", args->reach,
                   "With --robot: a map from `sqgrasp reach build` for the same arm; its RI "
                   "enters the score and the output's `reachability`.")
      ->type_name("MAP");
  plan->add_option("-o,--output", args->output,
                   "Write the JSON result to FILE (atomically) instead of stdout.")
      ->type_name("FILE");
  plan->add_option("--html", args->html,
                   "Also write a self-contained viewer page (three.js inlined, no network).")
      ->type_name("VIEW.html");
  plan->footer(
      "Examples:\n"
      "  sqgrasp plan scene.pcd -o grasps.json --html grasps.html\n"
      "  sqgrasp plan scene.pcd --gripper robotiq-2f85 --camera-pose 0.5 -0.2 0.8 0 1 0 0 "
      "--top 3\n"
      "Exit codes: 0 success (also when nothing is graspable), 2 bad input or usage, 1 internal "
      "error.");
  return {plan, [args] { return RunPlan(*args); }};
}

}  // namespace sqgrasp::cli
