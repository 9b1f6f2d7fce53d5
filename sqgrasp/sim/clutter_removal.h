#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/shard.h"
#include "sqgrasp/robot/reach_map.h"
#include "sqgrasp/sim/arm.h"
#include "sqgrasp/sim/depth_renderer.h"
#include "sqgrasp/sim/object_set.h"
#include "sqgrasp/sim/physics.h"

namespace sqgrasp::sim {

/// A grasp a planner proposes, in the world frame W of the simulator (gripper
/// frame G of DESIGN.md §2).
struct GraspProposal {
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  double width_m = 0.0;
  double score = 0.0;
  /// The hand opens to width_m plus a margin before the approach
  /// (SimWorld::ExecuteGrasp's pre-shape) instead of fully (the protocol's
  /// rule, which the built-in planners keep).
  bool pre_shape = false;
};

/// What a planner sees: the view, and the PCD it was written to (empty when
/// not written).
struct PlannerInput {
  const DepthView* view = nullptr;
  std::string pcd_path;
};

/// A planner: proposals best first (empty: no grasp found). Called once per
/// view, from one thread.
using SimPlanner = std::function<std::vector<GraspProposal>(const PlannerInput& input)>;

/// sqgrasp's own planner (pipeline/planner.h), in process, with the Franka
/// hand and the default options; the view's camera pose puts the output in W.
/// With `ik_filter` it keeps only grasps the arm can execute (collision-free
/// IK for the grasp and the pre-grasp from the arm's base, as `sqgrasp plan
/// --robot`); with `reach` too, the map's reachability index joins the
/// score (`plan --reach`).
SimPlanner SqgraspPlanner(std::shared_ptr<const SimArm> ik_filter = nullptr,
                          std::shared_ptr<const ReachabilityMap> reach = nullptr);
/// The naive baseline, for scale: segment the view, take the largest
/// cluster, and grasp it straight down at its centroid, closing across its
/// narrower horizontal extent.
SimPlanner BaselinePlanner();
/// An external program: `command` with {pcd}, {camera_pose} (X Y Z QW QX QY
/// QZ, the camera's pose in W) and {out_json} replaced; it reads the PCD
/// (camera frame) and writes sqgrasp/1 JSON whose `grasps` (best first,
/// `frame` camera or world) are executed. A failing command or unreadable
/// JSON is an error (std::invalid_argument naming the command and the file;
/// the CLI exits with 2).
SimPlanner ExternalPlanner(const std::string& command, const std::string& work_dir);

/// The clutter-removal protocol (VGN/GIGA, DESIGN.md §7).
struct ClutterOptions {
  Scenario scenario = Scenario::kPacked;
  int rounds = 100;
  int objects_per_round = 5;
  std::uint64_t seed = 1;
  /// A round also ends after this many attempts (a guard; VGN's rules end it
  /// earlier in practice).
  int max_attempts_per_round = 15;
  /// Failures in a row that end a round.
  int max_consecutive_failures = 2;
  PhysicsOptions physics;
  CameraModel camera;
  DepthNoise noise;
  /// The camera: `camera_distance_m` from the workspace centre, at
  /// `camera_elevation_rad` above the table, azimuth drawn per view.
  double camera_distance_m = 0.6;
  double camera_elevation_rad = DegreesToRadians(60.0);  // GIGA's θ = π/6 from vertical
  /// Where views are written as PCD (+ camera pose JSON); empty: not kept.
  std::string views_dir;
  /// The rounds this run plays: those r with r % shard.count == shard.index
  /// (docs/sim.md, "Sweeps on a cluster"). Round r is the same whichever
  /// shard plays it, so the shards of a run together are the whole run.
  Shard shard;
  /// @throws std::invalid_argument naming the first bad field (a shard that
  /// does not exist, or more shards than rounds, is one).
  void Validate() const;
};

/// One grasp attempt of a round.
struct AttemptRecord {
  GraspProposal grasp;
  GraspOutcome outcome;
  std::string target;  ///< the object type the grasp aimed at (nearest to the TCP)
  double planning_ms = 0.0;
};

/// One round.
struct RoundRecord {
  /// The round's index in the run (0 to rounds - 1); -1 (a record made by
  /// hand): its position in the list ResultsJson() gets.
  int index = -1;
  std::uint64_t seed = 0;
  std::vector<std::string> objects;  ///< the types placed (after settling)
  std::vector<double> scales;        ///< their scales (GIGA's 0.7–0.9 or 0.8–1.0)
  std::vector<AttemptRecord> attempts;
  int removed = 0;  ///< objects grasped and removed
  /// "cleared", "no_grasp", "consecutive_failures", "attempt_limit", or
  /// "simulation_unstable" (MuJoCo diverged during an attempt, which is not
  /// counted).
  std::string end_reason;
  double planning_ms_no_grasp = 0.0;  ///< the last planning call when it found nothing
};

/// Totals over rounds. GSR = successes / attempts, DR = removed / placed,
/// each with a 95 % Wilson score interval.
struct ClutterSummary {
  int rounds = 0;
  int attempts = 0;
  int successes = 0;
  int placed = 0;
  int removed = 0;
  double gsr = 0.0;
  double dr = 0.0;
  double gsr_ci95[2] = {0.0, 0.0};
  double dr_ci95[2] = {0.0, 0.0};
};
ClutterSummary Summarize(const std::vector<RoundRecord>& rounds);

/// Wilson score interval of k successes in n trials at 95 % (z = 1.96);
/// [0, 1] for n = 0.
void WilsonInterval(int k, int n, double out[2]);

/// Runs the rounds of options.shard (every round by default), in order, each
/// a ClutterSession round (clutter_session.h: round r seeded
/// RoundSeed(options.seed, r) whatever the shard) with one view and one
/// planner call per attempt, the planner's first proposal executed;
/// `progress(done, total)` after each round, `total` the shard's rounds.
/// Deterministic for options and a deterministic planner.
std::vector<RoundRecord> RunClutterRemoval(const std::vector<ObjectType>& object_set,
                                           const SimPlanner& planner, const ClutterOptions& options,
                                           const std::function<void(int, int)>& progress = {});

}  // namespace sqgrasp::sim
