// sqgrasp reach: reachability maps of a robot arm (thesis ch. 4, Reuleaux):
// build (whole or a shard), merge (shards into the map), query, info, and base
// placement (inverse reachability).

#include <unistd.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sqgrasp/apps/cli_io.h"
#include "sqgrasp/apps/commands.h"
#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/stopwatch.h"
#include "sqgrasp/grasp/gripper.h"
#include "sqgrasp/robot/base_placement.h"
#include "sqgrasp/robot/reach_hdf5.h"
#include "sqgrasp/robot/reach_map.h"
#include "sqgrasp/robot/robot_model.h"

namespace sqgrasp::cli {
namespace {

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
  std::string shard;               // reach build: I/N; empty: the whole map
  std::vector<std::string> parts;  // reach merge
};

// Writes the map (atomically) and, when `hdf5` is not empty, its HDF5 copy:
// the copy first, and if the map then fails, the copy goes too.
void WriteMapFiles(const ReachabilityMap& map, const std::string& output, const std::string& hdf5) {
  if (!hdf5.empty()) WriteReuleauxHdf5(map, hdf5);
  try {
    WriteFileAtomically(output, map.Serialize());
  } catch (...) {
    if (!hdf5.empty()) std::remove(hdf5.c_str());
    throw;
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
  const Shard shard = args.shard.empty() ? Shard{} : ParseShard(args.shard, "--shard");
  if (!shard.whole() && !args.hdf5.empty()) {
    throw UsageError("--hdf5 is for whole maps, not --shard " + args.shard +
                     "; pass --hdf5 to `sqgrasp reach merge` instead");
  }
  CheckOutputPath(args.output);
  if (!args.hdf5.empty()) CheckOutputPath(args.hdf5);
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  const Stopwatch start;
  const ReachabilityMap map = ReachabilityMap::Build(
      robot.MapArm(!args.no_self_collision), options,
      [&](std::size_t done, std::size_t total) {
        if (!terminal) return;
        const double seconds = start.ElapsedSeconds();
        const double eta = done > 0 ? seconds * (total - done) / done : 0.0;
        std::fprintf(stderr, "\rsqgrasp reach build: %5.1f %% of %zu spheres, ETA %.0f s   ",
                     100.0 * done / total, total, eta);
      },
      shard);
  const double build_s = start.ElapsedSeconds();
  if (terminal) std::fprintf(stderr, "\n");
  WriteMapFiles(map, args.output, args.hdf5);
  const std::string shard_note =
      shard.whole() ? "" : ", shard " + shard.Name() + " of the map for `sqgrasp reach merge`";
  std::fprintf(stderr,
               "sqgrasp reach build: %s, %zu spheres x %d poses in %.2f s, %zu reachable poses; "
               "wrote %s%s (joint limits%s)\n",
               map.robot().c_str(), shard.Size(map.num_voxels()), options.poses_per_sphere(),
               build_s, map.num_reachable_poses(), args.output.c_str(), shard_note.c_str(),
               map.self_collision_checked() ? ", self-collision and floor checked"
                                            : " checked, collisions not");
  return kExitSuccess;
}

int RunReachMerge(const ReachArgs& args) {
  CheckOutputPath(args.output);
  if (!args.hdf5.empty()) CheckOutputPath(args.hdf5);
  std::vector<ReachabilityMap> parts;
  for (const std::string& path : args.parts) parts.push_back(ReachabilityMap::LoadShard(path));
  const ReachabilityMap map = ReachabilityMap::Merge(parts, args.parts);
  WriteMapFiles(map, args.output, args.hdf5);
  std::fprintf(stderr,
               "sqgrasp reach merge: %s, %zu shards, %zu spheres, %zu reachable poses; wrote %s\n",
               map.robot().c_str(), parts.size(), map.num_voxels(), map.num_reachable_poses(),
               args.output.c_str());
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
  const Stopwatch start;
  const std::vector<BasePlacement> placements = RankBasePlacements(map, robot, X_WT, options);
  const double elapsed_ms = start.ElapsedMs();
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
    item["orientation_wxyz"] = WxyzJson(p.X_WB.linear());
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
                 best.X_WB.translation().z(), RadiansToDegrees(best.yaw_rad), best.ik_reachable,
                 X_WT.size(), best.mean_ri, elapsed_ms);
  }
  return kExitSuccess;
}

}  // namespace

Command AddReachCommand(CLI::App& app) {
  auto args = std::make_shared<ReachArgs>();
  CLI::App* reach = app.add_subcommand(
      "reach",
      "Reachability maps of a robot arm (thesis ch. 4.3, Reuleaux): build, merge, query, info, "
      "base.");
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
  build
      ->add_option("--shard", args->shard,
                   "Build only shard I of N: the voxels v with v % N == I (v = (k n + j) n + i), "
                   "into a shard file (not a map: `reach merge` puts the N shards together, "
                   "byte for byte the map one build writes; docs/robots.md).")
      ->type_name("I/N");
  CLI::App* merge = reach->add_subcommand(
      "merge",
      "Merge the shards of one `reach build --shard I/N` (all N, any order) into the map: "
      "the same bytes as one `reach build` with the same options.");
  merge->add_option("PART", args->parts, "The shard files, one per shard.")
      ->required()
      ->type_name("PART");
  merge->add_option("-o,--output", args->output, "Where to write the map (sqgrasp format).")
      ->required()
      ->type_name("MAP");
  merge->add_option("--hdf5", args->hdf5, "Also write the map in Reuleaux's HDF5 layout.")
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
  return {reach, [args, build, merge, query, info, base] {
            if (build->parsed()) return RunReachBuild(*args);
            if (merge->parsed()) return RunReachMerge(*args);
            if (query->parsed()) return RunReachQuery(*args);
            if (info->parsed()) return RunReachInfo(*args);
            if (base->parsed()) return RunReachBase(*args);
            throw UsageError("reach needs a command, run with --help");
          }};
}

}  // namespace sqgrasp::cli
