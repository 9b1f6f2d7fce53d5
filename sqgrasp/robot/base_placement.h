#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "sqgrasp/robot/reach_map.h"
#include "sqgrasp/robot/robot_model.h"

namespace sqgrasp {

/// Where base placements are searched (inverse reachability, Reuleaux's
/// second half; thesis ch. 4): upright bases on the floor plane z =
/// floor_z_m of the task frame W, at grid positions around the tasks and
/// yaw_samples headings.
struct BasePlacementOptions {
  double floor_z_m = 0.0;
  /// Grid step of base positions, metres.
  double resolution_m = 0.05;
  int yaw_samples = 36;
  /// The best this many by the map are checked exactly (IK, self-collision
  /// and floor) with the robot model.
  int verify_candidates = 64;
  /// Placements returned.
  int top = 10;
  int num_threads = 0;  ///< 0: all cores

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// One candidate base pose X_WB and how well it serves the tasks.
struct BasePlacement {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  double yaw_rad = 0.0;
  /// Tasks whose tool pose, quantised to the map's pose set, is a stored
  /// reachable pose (ReachabilityMap::PoseReachable()).
  int map_reachable = 0;
  /// Tasks with a collision-free IK solution from this base (−1 when not
  /// verified: outside the best verify_candidates).
  int ik_reachable = -1;
  /// Mean RI over the tasks of the voxels holding their tool positions.
  double mean_ri = 0.0;
  /// Per task: that RI, and (when verified) whether IK reached it.
  std::vector<double> task_ri;
  std::vector<bool> task_reached;
};

/// Ranks upright base poses on the floor for the tool poses X_WT: every
/// grid position within the arm's reach of some task and every heading is
/// scored with the map (reachable task count, then mean RI), the best
/// verify_candidates are checked with `robot`'s IK and collision model, and
/// the top placements are returned best first (IK count, map count, mean RI;
/// ties by grid order, so the result is deterministic).
/// @throws std::invalid_argument for bad options, no tasks, or a map built
/// for another robot.
std::vector<BasePlacement> RankBasePlacements(const ReachabilityMap& map, const RobotModel& robot,
                                              const std::vector<Eigen::Isometry3d>& X_WT,
                                              const BasePlacementOptions& options);

}  // namespace sqgrasp
