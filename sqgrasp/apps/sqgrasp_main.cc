// sqgrasp: the command-line tool. Results go to -o FILE or, without it, to
// stdout as JSON and nothing else; logs go to stderr. Exit codes: 0 success,
// 2 bad input or usage, 1 unexpected internal failure (DESIGN.md §2).

#include <malloc.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/apps/cli_io.h"
#include "sqgrasp/apps/plan_io.h"
#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/atomic_file.h"
#include "sqgrasp/fitting/fit.h"
#include "sqgrasp/geometry/metrics.h"
#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/geometry/superquadric.h"
#include "sqgrasp/perception/cloud_io.h"
#include "sqgrasp/perception/depth_io.h"
#include "sqgrasp/perception/segmentation.h"
#include "sqgrasp/pipeline/planner.h"
#include "sqgrasp/pipeline/scene.h"
#include "sqgrasp/robot/base_placement.h"
#include "sqgrasp/robot/reach_hdf5.h"
#include "sqgrasp/robot/reach_map.h"
#include "sqgrasp/robot/robot_model.h"
#include "sqgrasp/synthetic/depth_camera.h"
#include "sqgrasp/synthetic/view.h"
#include "sqgrasp/viewer/html_view.h"

#ifndef SQGRASP_VERSION
#define SQGRASP_VERSION "unknown"
#endif

namespace sqgrasp::cli {
namespace {

constexpr int kExitSuccess = 0;
constexpr int kExitInternalError = 1;
constexpr int kExitUsage = 2;

// The demo: seed of the camera placement and the noise, and
// the depth noise of DESIGN.md §7's reference figures.
constexpr unsigned kDemoSeed = 7;

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Messages must stay on one line.
std::string OneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

// Scene options shared by `segment` and `fit` without --object-only.
struct SceneArgs {
  std::string intrinsics;
  std::string segmentation = "touching";
  std::vector<double> crop;
  std::uint64_t seed = 0;
  int min_object_points = SegmentationOptions().min_object_points;
};

struct FitArgs {
  std::string input;
  bool object_only = false;
  SceneArgs scene;
  std::vector<double> table;
  std::string mirror;
  std::string mode;
  std::string residual;
  std::vector<double> viewpoint;
  std::string output;
};

struct SegmentArgs {
  std::string input;
  SceneArgs scene;
  std::string labels_out;
  std::string output;
};

struct DemoArgs {
  std::string output = "demo.json";
  std::string html = "demo.html";
};

struct ReachArgs {
  std::string robot = "ur5";
  std::string base_robot;  // reach base: the map's robot when empty
  std::string tasks;
  std::string gripper;  // reach base: the tasks file's gripper when empty
  double floor_z = 0.0;
  double base_resolution = 0.05;
  int yaw_samples = 36;
  int top = 10;
  double resolution = 0.08;
  double radius = 1.0;
  int poses_per_sphere = 50;
  int rolls = 1;
  int threads = 0;
  bool no_self_collision = false;
  std::string hdf5;
  std::string map;
  std::vector<double> pose;
  std::string output;
};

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
  std::string robot;
  std::vector<double> robot_base;
  std::string reach;
  std::string output;
  std::string html;
};

// Only what the user passed overrides the library's defaults (fitting/fit.h).
FitOptions BuildFitOptions(const FitArgs& args) {
  FitOptions options;
  options.mirror = ParseMirrorMode(args.mirror);
  options.mode = ParseFitMode(args.mode);
  options.residual = ParseResidualKind(args.residual);
  // CLI11 enforces the counts; the checks keep the indexing below safe.
  if (!args.table.empty() && args.table.size() != 4) {
    throw UsageError("--table takes 4 numbers, got " + std::to_string(args.table.size()) +
                     ", pass NX NY NZ D");
  }
  if (!args.viewpoint.empty() && args.viewpoint.size() != 3) {
    throw UsageError("--viewpoint takes 3 numbers, got " + std::to_string(args.viewpoint.size()) +
                     ", pass X Y Z");
  }
  if (!args.table.empty()) {
    try {
      options.table =
          Plane(Eigen::Vector3d(args.table[0], args.table[1], args.table[2]), args.table[3]);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--table: ") + e.what());
    }
  }
  if (!args.viewpoint.empty()) {
    const Eigen::Vector3d viewpoint(args.viewpoint[0], args.viewpoint[1], args.viewpoint[2]);
    if (!viewpoint.allFinite()) {
      std::ostringstream value;
      value << viewpoint.x() << " " << viewpoint.y() << " " << viewpoint.z();
      throw UsageError("--viewpoint has a non-finite value, " + value.str() +
                       ", pass three finite numbers in metres");
    }
    options.sensor_origin = viewpoint;
  }
  try {
    options.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  return options;
}

SegmentationOptions BuildSegmentationOptions(const SceneArgs& args) {
  SegmentationOptions options;
  try {
    options.mode = ParseSegmentationMode(args.segmentation);
  } catch (const std::invalid_argument&) {
    throw UsageError("unknown segmentation mode '" + args.segmentation +
                     "', use euclidean or touching");
  }
  if (!args.crop.empty()) {
    if (args.crop.size() != 6) {
      throw UsageError("--crop takes 6 numbers, got " + std::to_string(args.crop.size()) +
                       ", pass XMIN YMIN ZMIN XMAX YMAX ZMAX");
    }
    const Eigen::Vector3d min_m(args.crop[0], args.crop[1], args.crop[2]);
    const Eigen::Vector3d max_m(args.crop[3], args.crop[4], args.crop[5]);
    if (!min_m.allFinite() || !max_m.allFinite() || !(min_m.array() < max_m.array()).all()) {
      std::ostringstream given;
      given << min_m.transpose() << "  " << max_m.transpose();
      throw UsageError(
          "--crop needs finite corners with XMIN < XMAX, YMIN < YMAX and ZMIN < ZMAX, "
          "got " +
          given.str() + ", pass the box's lower corner first");
    }
    options.crop_box = CropBox{min_m, max_m};
  }
  options.seed = args.seed;
  if (args.min_object_points < 1) {
    throw UsageError("--min-object-points is " + std::to_string(args.min_object_points) +
                     ", pass a positive count (stereo cameras: about 1000)");
  }
  options.min_object_points = args.min_object_points;
  options.Validate();
  return options;
}

void AddSceneOptions(CLI::App* command, SceneArgs* args, const std::string& mode_flag) {
  command
      ->add_option("--intrinsics", args->intrinsics,
                   "Pinhole intrinsics YAML (width, height, fx, fy, cx, cy, depth_scale) for a "
                   "16-bit depth PNG INPUT.")
      ->type_name("FILE");
  command
      ->add_option(mode_flag, args->segmentation,
                   "How objects are split: touching (cuts the concave seams where objects "
                   "touch; the default, best on mOSD) or euclidean (gaps only; faster).")
      ->type_name("touching|euclidean")
      ->capture_default_str();
  command
      ->add_option("--crop", args->crop,
                   "Workspace box in the cloud's frame, metres; points outside are ignored.")
      ->expected(6)
      ->allow_extra_args(false)
      ->delimiter(',')
      ->type_name("XMIN YMIN ZMIN XMAX YMAX ZMAX");
  command->add_option("--seed", args->seed, "Seed of the table RANSAC.")->capture_default_str();
  command
      ->add_option("--min-object-points", args->min_object_points,
                   "Smaller segments are not objects (raise it for stereo cameras, whose "
                   "matching leaves floating blobs).")
      ->capture_default_str();
}

Json BoundsJson(const Eigen::AlignedBox3d& box) {
  Json json;
  json["min_m"] = ToJson(box.min());
  json["max_m"] = ToJson(box.max());
  return json;
}

void WarnWithoutTable(const char* command, const Segmentation& segmentation,
                      const std::string& input) {
  if (segmentation.status != SegmentationStatus::kOk) {
    std::fprintf(stderr, "sqgrasp %s: warning: %s in '%s': no objects\n", command,
                 segmentation.message.c_str(), input.c_str());
  }
}

int RunSegment(const SegmentArgs& args) {
  const SegmentationOptions options = BuildSegmentationOptions(args.scene);
  if (!args.output.empty()) CheckOutputPath(args.output);
  if (!args.labels_out.empty()) CheckOutputPath(args.labels_out);

  const PointCloud cloud = ReadCloudInput(args.input, args.scene.intrinsics);
  const Clock::time_point loaded = Clock::now();
  const Segmentation segmentation = SegmentScene(cloud.points, cloud.sensor_origin, options);
  const double perception_ms = MillisecondsSince(loaded);
  WarnWithoutTable("segment", segmentation, args.input);

  Json document;
  document["schema"] = "sqgrasp-segmentation/1";
  document["frame"] = "camera";
  document["input"] = args.input;
  document["mode"] = ToString(options.mode);
  document["status"] = ToString(segmentation.status);
  document["num_file_points"] = cloud.num_source_points;
  document["num_valid_points"] = static_cast<int>(cloud.points.size());
  if (segmentation.table) {
    document["table"] = TableJson(segmentation.table->plane, segmentation.table->hull_m);
    document["table"]["label"] = kTableLabel;
    document["table"]["num_points"] = segmentation.table->num_points;
  } else {
    document["table"] = nullptr;
  }
  document["objects"] = Json::array();
  for (size_t k = 0; k < segmentation.objects.size(); ++k) {
    const SceneObject& object = segmentation.objects[k];
    Json json;
    json["id"] = kFirstObjectLabel + k;
    json["num_points"] = static_cast<int>(object.point_indices.size());
    json["bounds_m"] = BoundsJson(object.bounds);
    document["objects"].push_back(json);
  }
  document["timing_ms"] = {{"perception", perception_ms}, {"total", MillisecondsSince(loaded)}};

  if (!args.labels_out.empty()) {
    WriteLabelledCloud(
        args.input,
        LabelsPerFilePoint(segmentation.labels, cloud.source_indices, cloud.num_source_points),
        args.labels_out, args.scene.intrinsics);
  }
  EmitDocument(document, args.output);
  std::fprintf(stderr, "sqgrasp segment: %zu objects (%s mode) in %.1f ms%s%s\n",
               segmentation.objects.size(), ToString(options.mode).c_str(), segmentation.time_ms,
               args.labels_out.empty() ? "" : "; labels in ",
               args.labels_out.empty() ? "" : args.labels_out.c_str());
  return kExitSuccess;
}

int RunFitObject(const FitArgs& args) {
  if (!args.scene.crop.empty() || args.scene.seed != 0 || args.scene.segmentation != "touching" ||
      args.scene.min_object_points != SegmentationOptions().min_object_points) {
    throw UsageError(
        "--crop, --seed, --segmentation and --min-object-points apply to scenes, INPUT '" +
        args.input + "' is fitted whole with --object-only; drop them or drop --object-only");
  }
  FitOptions options = BuildFitOptions(args);
  if (!args.output.empty()) CheckOutputPath(args.output);

  const PointCloud cloud = ReadCloudInput(args.input, args.scene.intrinsics);
  const Clock::time_point loaded = Clock::now();
  if (args.viewpoint.empty()) options.sensor_origin = cloud.sensor_origin;

  TimingMs timing;
  timing.perception = MillisecondsSince(loaded);
  const Clock::time_point fit_start = Clock::now();
  const FitResult fit = FitSuperquadric(cloud.points, options);
  timing.fitting = MillisecondsSince(fit_start);

  Json objects = Json::array();
  objects.push_back(ObjectJson(1, static_cast<int>(cloud.points.size()), fit));
  timing.total = MillisecondsSince(loaded);
  EmitDocument(ResultDocument(options.table, objects, timing), args.output);

  if (!args.output.empty()) {
    std::fprintf(stderr, "sqgrasp fit: %zu points, %s after %d iterations (%.1f ms); wrote %s\n",
                 cloud.points.size(), ToString(fit.summary.termination), fit.summary.iterations,
                 fit.summary.time_ms, args.output.c_str());
  }
  return kExitSuccess;
}

int RunFitScene(const FitArgs& args) {
  if (!args.table.empty()) {
    throw UsageError("--table is for --object-only, INPUT '" + args.input +
                     "', drop it: the scene's table is detected");
  }
  SceneOptions options;
  options.segmentation = BuildSegmentationOptions(args.scene);
  options.fit = BuildFitOptions(args);
  if (!args.output.empty()) CheckOutputPath(args.output);

  const PointCloud cloud = ReadCloudInput(args.input, args.scene.intrinsics);
  const Eigen::Vector3d sensor_origin =
      args.viewpoint.empty() ? cloud.sensor_origin : options.fit.sensor_origin;
  const SceneResult scene = FitScene(cloud.points, sensor_origin, options);
  WarnWithoutTable("fit", scene.segmentation, args.input);

  Json objects = Json::array();
  int failed = 0;
  for (const SceneObjectFit& object : scene.objects) {
    if (!object.fitted) {
      ++failed;
      std::fprintf(stderr, "sqgrasp fit: warning: object %u (%d points) has no model: %s\n",
                   object.label, object.num_points, object.error.c_str());
      continue;
    }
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
  EmitDocument(ResultDocument(table, objects, timing, hull), args.output);
  std::fprintf(stderr,
               "sqgrasp fit: %zu objects fitted%s in %.1f ms (segmentation %.1f ms, fits %.1f "
               "ms)\n",
               scene.objects.size() - failed, failed ? " (some without a model)" : "",
               scene.total_ms, scene.perception_ms, scene.fitting_ms);
  return kExitSuccess;
}

int RunFit(const FitArgs& args) {
  return args.object_only ? RunFitObject(args) : RunFitScene(args);
}

// A plan's outputs: the JSON document (to -o or stdout) and the HTML page.
// Both are rendered first, then written together (WriteFilesAtomically), so
// a failure leaves neither file behind; with the JSON on stdout the page is
// written before anything is printed.
void EmitPlan(const PlanResult& plan, const PlannerOptions& options, const OutputFrame& frame,
              int top_overall, const std::vector<Eigen::Vector3d>& points,
              const Eigen::Vector3d& sensor_origin, const std::string& title,
              const std::string& output, const std::string& html) {
  const std::string json = PlanDocument(plan, options, frame, top_overall).dump(2) + "\n";
  std::vector<std::pair<std::string, std::string>> files;
  if (!html.empty()) {
    files.emplace_back(html, RenderViewerHtml(PlanViewerScene(plan, options, points, sensor_origin,
                                                              frame, title)));
  }
  if (!output.empty()) files.emplace_back(output, json);
  try {
    WriteFilesAtomically("sqgrasp", files);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  if (output.empty()) std::cout << json << std::flush;
}

PlannerOptions BuildPlannerOptions(const PlanArgs& args) {
  PlannerOptions options;
  options.scene.segmentation = BuildSegmentationOptions(args.scene);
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

RobotModel LoadRobotArg(const std::string& name_or_path, const char* option);

// The arm of `plan --robot`: IK with limits, self-collision, the floor and
// (when the base stands above it) the table, for the grasp and pre-grasp
// tool poses, and the map's RI.
struct PlanRobot {
  explicit PlanRobot(RobotModel arm) : model(std::move(arm)) {}
  RobotModel model;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();  // camera (planner frame) in base
  Eigen::Isometry3d X_GT = Eigen::Isometry3d::Identity();  // tool frame in the gripper's TCP frame
  std::optional<ReachabilityMap> map;

  Eigen::Isometry3d Tool(const Eigen::Isometry3d& X_CG) const { return X_BC * X_CG * X_GT; }
  bool HasFreeIk(const Eigen::Isometry3d& X_CG, const std::vector<Plane>& obstacles_B) const {
    const Eigen::Isometry3d X_BT = Tool(X_CG);
    std::optional<ReachabilityMap::Seed> seed;
    if (map) seed = map->NearestSeed(X_BT);
    return model.CollisionFreeSolution(X_BT, obstacles_B, seed ? &seed->q : nullptr).has_value();
  }
  // The table as an obstacle in B, when the base is not below it (a table
  // plane is unbounded: an arm mounted below it would always "hit" it).
  std::vector<Plane> Obstacles(const Plane& table_C) const {
    const Eigen::Isometry3d X_CB = X_BC.inverse();
    const Plane table_B(X_CB.linear().transpose() * table_C.normal(),
                        table_C.normal().dot(X_CB.translation()) + table_C.offset());
    if (table_B.offset() < -0.02) return {};  // the base origin is below the table
    return {table_B};
  }
};

int RunPlan(const PlanArgs& args) {
  PlannerOptions options = BuildPlannerOptions(args);
  OutputFrame frame;
  if (!args.camera_pose.empty()) frame.X_WC = ParsePose(args.camera_pose, "--camera-pose");
  std::optional<PlanRobot> robot;
  if (args.robot.empty() && (!args.robot_base.empty() || !args.reach.empty())) {
    throw UsageError("--robot-base and --reach need --robot, pass e.g. --robot ur5");
  }
  if (!args.robot.empty()) {
    if (args.robot_base.empty()) {
      throw UsageError("--robot " + args.robot +
                       " needs --robot-base X Y Z QW QX QY QZ, the base's pose in the world "
                       "frame (the camera's without --camera-pose)");
    }
    robot.emplace(LoadRobotArg(args.robot, "--robot"));
    const Eigen::Isometry3d X_WB = ParsePose(args.robot_base, "--robot-base");
    robot->X_BC = X_WB.inverse() * frame.transform();
    robot->X_GT = options.gripper.X_FG.inverse();
    if (!args.reach.empty()) {
      robot->map = ReachabilityMap::Load(args.reach);
      if (robot->map->robot() != robot->model.name() || robot->map->dof() != robot->model.dof()) {
        throw UsageError("--reach map '" + args.reach + "' is for " + robot->map->robot() +
                         ", not --robot " + robot->model.name() + ", build it for the same arm");
      }
    }
    const PlanRobot* arm = &*robot;
    options.grasp.kinematic_filter = [arm](const Eigen::Isometry3d& X_CG,
                                           const Eigen::Isometry3d& X_CP, const Plane& table_C) {
      const std::vector<Plane> obstacles = arm->Obstacles(table_C);
      return arm->HasFreeIk(X_CG, obstacles) && arm->HasFreeIk(X_CP, obstacles);
    };
    if (robot->map) {
      options.grasp.reachability = [arm](const Eigen::Isometry3d& X_CG) {
        return std::optional<double>(arm->map->Reachability(arm->Tool(X_CG).translation()));
      };
    }
  }
  if (!args.output.empty()) CheckOutputPath(args.output);
  if (!args.html.empty()) CheckOutputPath(args.html);

  const PointCloud cloud = ReadCloudInput(args.input, args.scene.intrinsics);
  const Planner planner(options);
  const PlanResult plan = planner.Plan(cloud.points, cloud.sensor_origin);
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

// The demo: the bundled synthetic scene (synthetic/depth_camera.h), seen by
// a 640x480 depth camera, planned with the default options and the Franka
// hand, output in the table's world frame.
int RunDemo(const DemoArgs& args) {
  if (!args.output.empty()) CheckOutputPath(args.output);
  if (!args.html.empty()) CheckOutputPath(args.html);
  const DemoScene demo = MakeDemoScene();
  std::mt19937_64 rng(kDemoSeed);
  const DepthImage image = RenderDepthImage(demo.objects_W, demo.X_WC, {}, rng);

  const PlannerOptions options;
  const Planner planner(options);
  const PlanResult plan = planner.Plan(image.points_C, Eigen::Vector3d::Zero());
  OutputFrame frame;
  frame.X_WC = demo.X_WC;
  EmitPlan(plan, options, frame, 0, image.points_C, Eigen::Vector3d::Zero(),
           "sqgrasp demo: five objects on a table", args.output, args.html);

  std::fprintf(stderr,
               "sqgrasp demo: %zu objects on a table, one 640x480 depth view (%zu points, "
               "noise %.1f mm at 1 m) from %.2f m; gripper %s (opening %.3f m)\n",
               demo.objects_W.size(), image.points_C.size(),
               DepthImageOptions().depth_noise_at_1m_m * 1000.0,
               (demo.X_WC.translation() - Eigen::Vector3d(0, 0, 0.03)).norm(),
               options.gripper.name.c_str(), options.gripper.max_opening_m);
  std::fprintf(stderr, "  %-3s %-18s %6s %22s %6s %7s %6s %9s %7s\n", "id", "true object", "IoU",
               "fitted semi-axes [mm]", "grasps", "score", "width", "approach", "shift");
  for (std::size_t k = 0; k < plan.objects.size(); ++k) {
    const SceneObjectFit& fit = plan.scene.objects[k];
    const PlannedObject& planned = plan.objects[k];
    // The true object is the one whose centre is nearest the fitted centre.
    std::size_t truth = 0;
    double best_iou = 0.0;
    if (fit.fitted) {
      double nearest = 1e9;
      for (std::size_t t = 0; t < image.objects_C.size(); ++t) {
        const double d = (image.objects_C[t].center_W() - fit.fit.superquadric.center_W()).norm();
        if (d < nearest) {
          nearest = d;
          truth = t;
        }
      }
      best_iou = VolumetricIoU(image.objects_C[truth], fit.fit.superquadric);
    }
    const Eigen::Vector3d mm = fit.fitted
                                   ? Eigen::Vector3d(fit.fit.superquadric.semi_axes() * 1000.0)
                                   : Eigen::Vector3d::Zero();
    char axes[64];
    std::snprintf(axes, sizeof(axes), "%.0f %.0f %.0f", mm.x(), mm.y(), mm.z());
    if (planned.grasps.empty()) {
      std::fprintf(stderr, "  %-3u %-18s %6.2f %22s %6d  %s\n", fit.label, demo.names[truth],
                   best_iou, axes, 0, planned.no_grasp_reason.c_str());
      continue;
    }
    const Grasp& best = planned.grasps.front();
    const Eigen::Vector3d approach_W = demo.X_WC.linear() * best.approach_W();
    const double from_vertical_deg =
        std::acos(std::clamp(-approach_W.z(), -1.0, 1.0)) * 180.0 / kPi;
    std::fprintf(stderr, "  %-3u %-18s %6.2f %22s %6d %7.3f %6.3f %7.0f°  %5.3f\n", fit.label,
                 demo.names[truth], best_iou, axes, planned.num_grasps, best.score, best.width_m,
                 from_vertical_deg, best.shift_m);
  }
  std::fprintf(stderr,
               "  (grasps: admissible grasps found; score, width [m], approach angle from "
               "vertical and shift [m] back from the centre are the best grasp's)\n");
  if (plan.pick_first) {
    std::fprintf(stderr, "  pick first: object %u\n", plan.scene.objects[*plan.pick_first].label);
  }
  std::fprintf(stderr,
               "  time: %.1f ms (perception %.1f, fitting %.1f, grasps %.1f)\n"
               "sqgrasp demo: wrote %s and %s (open it in a browser)\n",
               plan.total_ms, plan.scene.perception_ms, plan.scene.fitting_ms, plan.grasps_ms,
               args.output.empty() ? "the JSON to stdout" : args.output.c_str(),
               args.html.empty() ? "no page" : args.html.c_str());
  return kExitSuccess;
}

void AddFitCommand(CLI::App& app, FitArgs* args) {
  const FitOptions defaults;
  args->mirror = CliName(defaults.mirror);
  args->mode = CliName(defaults.mode);
  args->residual = CliName(defaults.residual);

  CLI::App* fit = app.add_subcommand(
      "fit",
      "Fit superquadrics to the objects of a scene (or, with --object-only, to one object's "
      "points) and write the sqgrasp/1 JSON result.");
  fit->add_option("INPUT", args->input,
                  "Scene (or one object's points) in the camera frame, metres: .pcd (ascii, "
                  "binary or binary_compressed; organised or not; extra fields such as rgb or "
                  "label are ignored), .ply, or a 16-bit depth .png with --intrinsics. NaN/Inf "
                  "points are skipped; the PCD VIEWPOINT translation is the sensor origin, its "
                  "rotation is ignored.")
      ->required()
      ->type_name("FILE");
  fit->add_flag("--object-only", args->object_only,
                "INPUT holds a single object's points. Without it INPUT is a scene: the table "
                "is found, the objects are split (see `sqgrasp segment`) and each is fitted, "
                "in parallel, with the table as the support plane.");
  AddSceneOptions(fit, &args->scene, "--segmentation");
  fit->add_option("--table", args->table,
                  "With --object-only: support plane n.p + d = 0 in the cloud's frame, with n "
                  "pointing up, towards the camera's side (need not be unit length; negative "
                  "values are fine). Enables the table-aligned pose and the rest-on-table "
                  "constraint.")
      ->expected(4)
      ->allow_extra_args(false)
      ->delimiter(',')
      ->type_name("NX NY NZ D");
  fit->add_option("--mirror", args->mirror,
                  "How the unseen back of the object is filled: none (complete scans), bbox "
                  "(the original's reflection through the visible points' box centre; for "
                  "comparison), estimated (reflection through an estimated true centre).")
      ->type_name("none|bbox|estimated")
      ->capture_default_str();
  fit->add_option("--mode", args->mode,
                  "Parameters optimised: shape (a1 a2 a3 e1 e2 with the initial pose fixed) or "
                  "full (all 11, pose included).")
      ->type_name("shape|full")
      ->capture_default_str();
  fit->add_option("--residual", args->residual,
                  "Least-squares residual: radial (radial distance, metres) or solina (Solina's "
                  "volume-weighted sqrt(a1 a2 a3)(F^e1 - 1)).")
      ->type_name("radial|solina")
      ->capture_default_str();
  fit->add_option("--viewpoint", args->viewpoint,
                  "Sensor origin in the cloud's frame, metres (default: the PCD VIEWPOINT "
                  "translation, or 0 0 0).")
      ->expected(3)
      ->allow_extra_args(false)
      ->delimiter(',')
      ->type_name("X Y Z");
  fit->add_option("-o,--output", args->output,
                  "Write the JSON result to FILE (atomically: no partial file on failure) "
                  "instead of stdout.")
      ->type_name("FILE");
  fit->footer(
      "Examples:\n"
      "  sqgrasp fit scene.pcd -o scene.json\n"
      "  sqgrasp fit mug.pcd --object-only --table 0 -0.7 -0.71 0.52 -o mug.json\n"
      "Exit codes: 0 success, 2 bad input or usage, 1 internal error.");
}

void AddSegmentCommand(CLI::App& app, SegmentArgs* args) {
  CLI::App* segment = app.add_subcommand(
      "segment",
      "Find the table and split the objects on it; write the table plane and hull and each "
      "object's point count and bounds as JSON, and optionally a labelled copy of the cloud.");
  segment
      ->add_option("INPUT", args->input,
                   "Scene in the camera frame, metres: .pcd, .ply, or a 16-bit depth .png with "
                   "--intrinsics. A `label` field in INPUT is never read.")
      ->required()
      ->type_name("FILE");
  AddSceneOptions(segment, &args->scene, "--mode");
  segment
      ->add_option("--labels-out", args->labels_out,
                   "Write INPUT again (same points, order and width x height) with a uint32 "
                   "`label` field: 0 invalid or background, 1 table, 2, 3, ... objects (the ids "
                   "of the JSON). Binary PCD, written atomically.")
      ->type_name("LABELS.pcd");
  segment
      ->add_option("-o,--output", args->output,
                   "Write the JSON result to FILE (atomically) instead of stdout.")
      ->type_name("FILE");
  segment->footer(
      "Example:\n"
      "  sqgrasp segment scene.pcd --labels-out labels.pcd -o segments.json\n"
      "Exit codes: 0 success (also when no table or object is found), 2 bad input or usage, "
      "1 internal error.");
}

RobotModel LoadRobotArg(const std::string& name_or_path, const char* option) {
  try {
    return RobotModel::Load(name_or_path);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string(option) + ": " + e.what());
  }
}

int RunReachBuild(const ReachArgs& args) {
  const RobotModel robot = LoadRobotArg(args.robot, "--robot");
  ReachMapOptions options;
  options.resolution_m = args.resolution;
  options.radius_m = args.radius;
  options.num_threads = args.threads;
  if (args.poses_per_sphere < 5 || args.poses_per_sphere % 5 != 0) {
    throw UsageError("--poses-per-sphere is " + std::to_string(args.poses_per_sphere) +
                     ", pass a multiple of 5 (5 elevations x N/5 azimuths; Reuleaux: 50)");
  }
  options.azimuth_samples = args.poses_per_sphere / 5;
  options.elevation_samples = 5;
  options.roll_samples = args.rolls;
  try {
    options.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  CheckOutputPath(args.output);
  if (!args.hdf5.empty()) CheckOutputPath(args.hdf5);
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  const Clock::time_point start = Clock::now();
  const ReachabilityMap map = ReachabilityMap::Build(
      robot.MapArm(!args.no_self_collision), options, [&](std::size_t done, std::size_t total) {
        if (!terminal) return;
        const double seconds = MillisecondsSince(start) / 1000.0;
        const double eta = done > 0 ? seconds * (total - done) / done : 0.0;
        std::fprintf(stderr, "\rsqgrasp reach build: %5.1f %% of %zu spheres, ETA %.0f s   ",
                     100.0 * done / total, total, eta);
      });
  const double build_s = MillisecondsSince(start) / 1000.0;
  if (terminal) std::fprintf(stderr, "\n");
  // The HDF5 copy first; if the map then fails, the copy goes too.
  if (!args.hdf5.empty()) WriteReuleauxHdf5(map, args.hdf5);
  try {
    WriteFileAtomically(args.output, map.Serialize());
  } catch (...) {
    if (!args.hdf5.empty()) std::remove(args.hdf5.c_str());
    throw;
  }
  std::fprintf(stderr,
               "sqgrasp reach build: %s, %zu spheres x %d poses in %.2f s, %zu reachable poses; "
               "wrote %s (joint limits%s)\n",
               map.robot().c_str(), map.num_voxels(), options.poses_per_sphere(), build_s,
               map.num_reachable_poses(), args.output.c_str(),
               map.self_collision_checked() ? ", self-collision and floor checked"
                                            : " checked, collisions not");
  return kExitSuccess;
}

Json ReachInfo(const ReachabilityMap& map) {
  Json info;
  info["schema"] = "sqgrasp-reach-info/1";
  info["robot"] = map.robot();
  info["resolution_m"] = map.options().resolution_m;
  info["radius_m"] = map.options().radius_m;
  info["poses_per_sphere"] = map.options().poses_per_sphere();
  info["cells_per_axis"] = map.cells_per_axis();
  info["spheres"] = map.num_voxels();
  const std::vector<std::size_t> histogram = map.Histogram();
  info["reachable_poses"] = map.num_reachable_poses();
  info["joints"] = map.dof();
  info["self_collision_checked"] = map.self_collision_checked();
  Json bins = Json::array();
  for (std::size_t i = 0; i < histogram.size(); ++i) {
    bins.push_back({{"ri_from", 10 * i}, {"ri_to", 10 * (i + 1)}, {"spheres", histogram[i]}});
  }
  info["ri_histogram"] = bins;
  return info;
}

int RunReachInfo(const ReachArgs& args) {
  if (!args.output.empty()) CheckOutputPath(args.output);
  EmitDocument(ReachInfo(ReachabilityMap::Load(args.map)), args.output);
  return kExitSuccess;
}

int RunReachQuery(const ReachArgs& args) {
  if (!args.output.empty()) CheckOutputPath(args.output);
  const Eigen::Isometry3d X_B6 = ParsePose(args.pose, "the pose");
  const ReachabilityMap map = ReachabilityMap::Load(args.map);
  Json result;
  result["schema"] = "sqgrasp-reach-query/1";
  result["robot"] = map.robot();
  result["reachability"] = map.Reachability(X_B6.translation());
  const std::optional<ReachabilityMap::Seed> seed = map.NearestSeed(X_B6);
  if (seed) {
    Json joints = Json::array();
    for (int j = 0; j < seed->q.size(); ++j) joints.push_back(seed->q[j]);
    result["seed"] = {{"pose_index", seed->pose}, {"joints_rad", joints}};
  } else {
    result["seed"] = nullptr;
  }
  EmitDocument(result, args.output);
  return kExitSuccess;
}

// Task poses for `reach base`, as tool poses X_WT: an sqgrasp/1 plan (its
// grasps, through the gripper's TCP offset) or {"poses": [{position_m,
// orientation_wxyz}, ...]} of tool poses. Both must be in a world frame
// with z up (the floor is z = --floor-z).
std::vector<Eigen::Isometry3d> ReadTaskPoses(const std::string& path,
                                             const std::string& gripper_arg) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError("--tasks '" + path + "' cannot be opened, check the path");
  Json doc;
  try {
    doc = Json::parse(in);
  } catch (const std::exception& e) {
    throw UsageError("--tasks '" + path + "' is not valid JSON (" + e.what() + ")");
  }
  auto bad = [&path](const std::string& problem) {
    return UsageError("--tasks '" + path + "': " + problem);
  };
  auto pose_of = [&](const Json& item, const std::string& what) {
    try {
      const Json& p = item.at("position_m");
      const Json& q = item.at("orientation_wxyz");
      if (!p.is_array() || p.size() != 3 || !q.is_array() || q.size() != 4) throw 0;
      std::vector<double> values;
      for (const Json& v : p) values.push_back(v.get<double>());
      for (const Json& v : q) values.push_back(v.get<double>());
      return ParsePose(values, what);
    } catch (const UsageError&) {
      throw;
    } catch (...) {
      throw bad(what + " needs position_m [x, y, z] and orientation_wxyz [w, x, y, z] numbers");
    }
  };
  std::vector<Eigen::Isometry3d> X_WT;
  if (!doc.is_object()) throw bad("expected a JSON object");
  if (doc.contains("grasps")) {
    if (doc.value("frame", "") != "world") {
      throw bad("the grasps are in the " + doc.value("frame", std::string("unnamed")) +
                " frame; plan with --camera-pose so they are in a world frame with z up");
    }
    std::string gripper_name = gripper_arg;
    if (gripper_name.empty() && doc.contains("gripper") && doc["gripper"].is_object()) {
      gripper_name = doc["gripper"].value("name", "");
    }
    GripperSpec gripper;
    try {
      gripper = LoadGripper(gripper_name);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--tasks: the grasps' gripper: ") + e.what() +
                       "; pass --gripper NAME|FILE.yaml");
    }
    const Eigen::Isometry3d X_GT = gripper.X_FG.inverse();
    if (!doc["grasps"].is_array()) throw bad("'grasps' must be a list");
    for (std::size_t i = 0; i < doc["grasps"].size(); ++i) {
      X_WT.push_back(pose_of(doc["grasps"][i], "grasps[" + std::to_string(i) + "]") * X_GT);
    }
  } else if (doc.contains("poses")) {
    if (!doc["poses"].is_array()) throw bad("'poses' must be a list");
    for (std::size_t i = 0; i < doc["poses"].size(); ++i) {
      X_WT.push_back(pose_of(doc["poses"][i], "poses[" + std::to_string(i) + "]"));
    }
  } else {
    throw bad("expected an sqgrasp plan (with 'grasps') or a list of tool poses under 'poses'");
  }
  if (X_WT.empty()) throw bad("no task poses; nothing to place the base for");
  return X_WT;
}

int RunReachBase(const ReachArgs& args) {
  if (!args.output.empty()) CheckOutputPath(args.output);
  const ReachabilityMap map = ReachabilityMap::Load(args.map);
  const std::string robot_name = args.base_robot.empty() ? map.robot() : args.base_robot;
  const RobotModel robot = LoadRobotArg(robot_name, "--robot");
  if (robot.name() != map.robot() || robot.dof() != map.dof()) {
    throw UsageError("map '" + args.map + "' is for " + map.robot() + ", not --robot " +
                     robot.name() + "; build it for the same arm");
  }
  const std::vector<Eigen::Isometry3d> X_WT = ReadTaskPoses(args.tasks, args.gripper);
  BasePlacementOptions options;
  options.floor_z_m = args.floor_z;
  options.resolution_m = args.base_resolution;
  options.yaw_samples = args.yaw_samples;
  options.top = args.top;
  options.num_threads = args.threads;
  try {
    options.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  const Clock::time_point start = Clock::now();
  const std::vector<BasePlacement> placements = RankBasePlacements(map, robot, X_WT, options);
  const double elapsed_ms = MillisecondsSince(start);
  Json result;
  result["schema"] = "sqgrasp-reach-base/1";
  result["robot"] = robot.name();
  result["floor_z_m"] = options.floor_z_m;
  result["tasks"] = X_WT.size();
  Json list = Json::array();
  for (std::size_t r = 0; r < placements.size(); ++r) {
    const BasePlacement& p = placements[r];
    Json item;
    item["rank"] = r + 1;
    item["position_m"] = ToJson(Eigen::Vector3d(p.X_WB.translation()));
    item["orientation_wxyz"] = QuaternionWxyz(p.X_WB.linear());
    item["yaw_rad"] = p.yaw_rad;
    item["ik_reachable"] = p.ik_reachable >= 0 ? Json(p.ik_reachable) : Json(nullptr);
    item["map_reachable"] = p.map_reachable;
    item["mean_ri"] = p.mean_ri;
    item["task_ri"] = p.task_ri;
    item["task_reached"] = p.ik_reachable >= 0 ? Json(p.task_reached) : Json(nullptr);
    list.push_back(item);
  }
  result["placements"] = list;
  result["timing_ms"] = {{"total", elapsed_ms}};
  EmitDocument(result, args.output);
  if (!placements.empty()) {
    const BasePlacement& best = placements.front();
    std::fprintf(stderr,
                 "sqgrasp reach base: best base at (%.3f, %.3f, %.3f) yaw %.1f deg reaches %d of "
                 "%zu tasks (IK), mean RI %.1f; %.0f ms\n",
                 best.X_WB.translation().x(), best.X_WB.translation().y(),
                 best.X_WB.translation().z(), best.yaw_rad * 180.0 / kPi, best.ik_reachable,
                 X_WT.size(), best.mean_ri, elapsed_ms);
  }
  return kExitSuccess;
}

void AddReachCommand(CLI::App& app, ReachArgs* args) {
  CLI::App* reach = app.add_subcommand(
      "reach", "Reachability maps of a robot arm (thesis ch. 4.3, Reuleaux): build, query, info.");
  reach->require_subcommand(1);
  CLI::App* build = reach->add_subcommand(
      "build",
      "Build a reachability map: a sphere per voxel of a cube around the base, poses on it "
      "pointing at its centre, IK with joint limits, self-collision and the floor per pose, "
      "RI = 100 R/N.");
  build
      ->add_option("--robot", args->robot,
                   "A bundled arm (ur5, ur5e, panda: DH base frame, flange tip) or a robot YAML "
                   "with its URDF (docs/robots.md).")
      ->capture_default_str();
  build->add_option("--resolution", args->resolution, "Voxel size, metres.")->capture_default_str();
  build->add_option("--radius", args->radius, "Half-side of the cube around the base, metres.")
      ->capture_default_str();
  build
      ->add_option("--poses-per-sphere", args->poses_per_sphere,
                   "Poses per sphere: 5 elevations x N/5 azimuths.")
      ->capture_default_str();
  build
      ->add_option("--rolls", args->rolls,
                   "Rolls about the approach per sphere direction (the poses per sphere are "
                   "multiplied by it; Reuleaux: 1).")
      ->capture_default_str();
  build->add_option("--threads", args->threads, "Threads (0: all cores).")->capture_default_str();
  build->add_flag("--no-self-collision", args->no_self_collision,
                  "Skip the self-collision and floor checks (capsules per link; on by default).");
  build->add_option("-o,--output", args->output, "Where to write the map (sqgrasp format).")
      ->required()
      ->type_name("MAP");
  build
      ->add_option("--hdf5", args->hdf5,
                   "Also write the map in Reuleaux's HDF5 layout (/Spheres/sphere_dataset, "
                   "/Poses/poses_dataset).")
      ->type_name("MAP.h5");
  CLI::App* query = reach->add_subcommand(
      "query",
      "RI of the voxel holding a position (whatever the orientation; 0 outside the map) "
      "and the nearest stored pose's joint solution, as JSON.");
  query->add_option("MAP", args->map, "A map from `sqgrasp reach build`.")->required();
  query
      ->add_option("POSE", args->pose,
                   "Tool pose (the flange for the bundled arms) in the base frame: X Y Z QW QX "
                   "QY QZ.")
      ->expected(7)
      ->required()
      ->type_name("X Y Z QW QX QY QZ");
  query->add_option("-o,--output", args->output, "Write the JSON to FILE instead of stdout.");
  CLI::App* base = reach->add_subcommand(
      "base",
      "Inverse reachability: rank upright base poses on the floor by how many task poses they "
      "reach (the map's pose set, then exact IK with self-collision and floor for the best) "
      "and how well (mean RI).");
  base->add_option("MAP", args->map, "A map from `sqgrasp reach build`.")->required();
  base->add_option("--tasks", args->tasks,
                   "Task poses: an sqgrasp plan made with --camera-pose (its grasps) or "
                   "{\"poses\": [{\"position_m\", \"orientation_wxyz\"}, ...]} tool poses, "
                   "world frame, z up.")
      ->required()
      ->type_name("GRASPS.json");
  base->add_option("--robot", args->base_robot,
                   "The map's arm: a bundled name or a robot YAML (default: the map's robot).");
  base->add_option("--gripper", args->gripper,
                   "The plan's gripper (default: the one the plan names).");
  base->add_option("--floor-z", args->floor_z, "Height of the floor the base stands on, metres.")
      ->capture_default_str();
  base->add_option("--resolution", args->base_resolution, "Grid step of base positions, metres.")
      ->capture_default_str();
  base->add_option("--yaw-samples", args->yaw_samples, "Base headings tried.")
      ->capture_default_str();
  base->add_option("--top", args->top, "Placements listed.")->capture_default_str();
  base->add_option("--threads", args->threads, "Threads (0: all cores).")->capture_default_str();
  base->add_option("-o,--output", args->output, "Write the JSON to FILE instead of stdout.");
  CLI::App* info = reach->add_subcommand("info",
                                         "The map's robot, sampling, counts and RI "
                                         "histogram, as JSON.");
  info->add_option("MAP", args->map, "A map from `sqgrasp reach build`.")->required();
  info->add_option("-o,--output", args->output, "Write the JSON to FILE instead of stdout.");
}

void AddDemoCommand(CLI::App& app, DemoArgs* args) {
  CLI::App* demo = app.add_subcommand(
      "demo",
      "Render the built-in synthetic scene (a table and five objects: box, cylinder, ball, "
      "a lying rounded box, a pinched shape; one 640x480 depth view with noise), plan grasps "
      "for the Franka hand, print the objects and best grasps on stderr, and write the JSON "
      "result and the HTML viewer.");
  demo->add_option("-o,--output", args->output, "Where to write the sqgrasp/1 JSON result.")
      ->type_name("FILE")
      ->capture_default_str();
  demo->add_option("--html", args->html, "Where to write the viewer page (empty: none).")
      ->type_name("FILE")
      ->capture_default_str();
}

void AddPlanCommand(CLI::App& app, PlanArgs* args) {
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
}

// The arguments in CLI11's reversed order. CLI11 takes "-0.5" for a value but
// "-.5" for an option, so a leading "-." becomes "-0.".
std::vector<std::string> ReversedArguments(int argc, char** argv) {
  std::vector<std::string> args;
  for (int i = argc - 1; i >= 1; --i) {
    std::string arg = argv[i];
    if (arg.size() > 2 && arg[0] == '-' && arg[1] == '.' &&
        std::isdigit(static_cast<unsigned char>(arg[2]))) {
      arg.insert(1, "0");
    }
    args.push_back(arg);
  }
  return args;
}

// "sqgrasp fit: " for the subcommand named on the command line, else "sqgrasp: ".
std::string MessagePrefix(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "fit" || arg == "segment" || arg == "demo" || arg == "plan" || arg == "reach") {
      return "sqgrasp " + arg + ": ";
    }
  }
  return "sqgrasp: ";
}

int Main(int argc, char** argv) {
  CLI::App app{
      "sqgrasp: tables, objects, superquadric models and parallel-jaw grasps for unknown "
      "objects seen in one depth view.",
      "sqgrasp"};
  app.set_version_flag("--version", std::string("sqgrasp ") + SQGRASP_VERSION);
  app.require_subcommand(1);
  app.footer(
      "Results go to -o FILE or, without it, to stdout as JSON; logs go to stderr.\n"
      "Exit codes: 0 success, 2 bad input or usage, 1 internal error.\n"
      "Run 'sqgrasp COMMAND --help' for a command's options.");
  FitArgs fit_args;
  SegmentArgs segment_args;
  DemoArgs demo_args;
  PlanArgs plan_args;
  AddPlanCommand(app, &plan_args);
  AddFitCommand(app, &fit_args);
  AddSegmentCommand(app, &segment_args);
  AddDemoCommand(app, &demo_args);
  ReachArgs reach_args;
  AddReachCommand(app, &reach_args);

  const std::string prefix = MessagePrefix(argc, argv);
  try {
    app.parse(ReversedArguments(argc, argv));
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) {
      return app.exit(e);  // --help or --version, on stdout.
    }
    std::cerr << prefix << OneLine(e.what()) << ", run with --help for the options" << std::endl;
    return kExitUsage;
  }

  try {
    if (app.got_subcommand("plan")) return RunPlan(plan_args);
    if (app.got_subcommand("fit")) return RunFit(fit_args);
    if (app.got_subcommand("segment")) return RunSegment(segment_args);
    if (app.got_subcommand("demo")) return RunDemo(demo_args);
    if (app.got_subcommand("reach")) {
      CLI::App* reach = app.get_subcommand("reach");
      if (reach->got_subcommand("build")) return RunReachBuild(reach_args);
      if (reach->got_subcommand("query")) return RunReachQuery(reach_args);
      if (reach->got_subcommand("info")) return RunReachInfo(reach_args);
      if (reach->got_subcommand("base")) return RunReachBase(reach_args);
    }
    std::cerr << prefix << "no command given, run with --help" << std::endl;
    return kExitUsage;
  } catch (const UsageError& e) {
    std::cerr << prefix << OneLine(e.what()) << std::endl;
    return kExitUsage;
  } catch (const std::invalid_argument& e) {
    // The library's bad-input errors name the function, the value and a fix.
    std::cerr << prefix << OneLine(e.what()) << std::endl;
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << prefix << "internal error: " << OneLine(e.what()) << std::endl;
    return kExitInternalError;
  } catch (...) {
    std::cerr << prefix << "internal error of unknown type" << std::endl;
    return kExitInternalError;
  }
}

}  // namespace
}  // namespace sqgrasp::cli

int main(int argc, char** argv) {
  // Keep freed memory in the heap instead of returning it to the kernel: the
  // loader's buffers (a 640x480 PCD is several MB) are then reused by the
  // segmentation, which saves thousands of first-touch page faults in the
  // timed part of a run (costly on virtual machines: segmentation of the
  // mOSD scenes learn36 and learn38 in a fresh process took 41-60 ms
  // before, 27-37 ms after).
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  return sqgrasp::cli::Main(argc, argv);
}
