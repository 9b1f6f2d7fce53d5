#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <vector>

#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/grasp/grasp_options.h"
#include "sqgrasp/grasp/gripper.h"
#include "sqgrasp/robot/reach_map.h"
#include "sqgrasp/robot/robot_model.h"

namespace sqgrasp {

/// The arm in the planner's loop (thesis ch. 4, DESIGN.md §6): an arm at a
/// base pose, holding a gripper, and optionally its reachability map. It
/// keeps only grasps whose grasp and pre-grasp tool poses have an IK
/// solution within the joint limits, free of self-collision, of the floor
/// and — when the base is not below it — of the scene's table, and scores
/// them by the map's RI. Immutable and cheap to copy (copies share the arm);
/// its queries are thread-safe, as the planner's hooks must be
/// (GraspOptions::kinematic_filter, reachability).
///
/// Frames: P is the planner's frame (the input cloud's, camera C), B the
/// arm's base, G the gripper's TCP, T the arm's tool frame (its flange, with
/// the robot's own tool offset). The gripper's TCP offset X_FG is composed
/// once: X_BT = X_BP · X_PG · X_GT with X_GT = X_FG⁻¹ (DESIGN.md §2).
class RobotFilter {
 public:
  /// The base origin may lie up to this far below the table plane, metres,
  /// and the table is still an obstacle of the arm: an arm mounted on the
  /// table top has its base origin on the surface or, with a mounting plate,
  /// just under it. A base farther below stands beside the table, and the
  /// plane — which is unbounded — would "hit" the arm everywhere.
  static constexpr double kMaxBaseBelowTableM = 0.02;

  /// `X_BP` is the planner frame's pose in the base frame (for a camera at
  /// X_WC and a base at X_WB in a world frame: X_WB⁻¹ · X_WC); `map`, when
  /// given, must be built for the same arm (name and joint count).
  /// @throws std::invalid_argument when X_BP is not a rigid transform, the
  /// gripper is invalid or the map is for another arm.
  RobotFilter(RobotModel robot, const Eigen::Isometry3d& X_BP, const GripperSpec& gripper,
              std::optional<ReachabilityMap> map = std::nullopt);

  const RobotModel& robot() const;
  const std::optional<ReachabilityMap>& map() const;
  const Eigen::Isometry3d& X_BP() const;

  /// The tool pose X_BT, in the base frame, of the gripper pose X_PG.
  Eigen::Isometry3d ToolPose(const Eigen::Isometry3d& X_PG) const;

  /// The scene's table as an obstacle in B: none when the base origin lies
  /// more than kMaxBaseBelowTableM below it.
  std::vector<Plane> TableObstacles(const Plane& table_P) const;

  /// Whether the arm can execute the grasp X_PG and its pre-grasp X_PQ: each
  /// has a collision-free IK solution (seeded from the map when there is one).
  bool CanExecute(const Eigen::Isometry3d& X_PG, const Eigen::Isometry3d& X_PQ,
                  const Plane& table_P) const;

  /// The map's RI (0–100; 0 outside the map) of the voxel holding the tool
  /// of X_PG; std::nullopt without a map.
  std::optional<double> Reachability(const Eigen::Isometry3d& X_PG) const;

  /// Installs CanExecute as options->kinematic_filter and, with a map,
  /// Reachability as options->reachability (without one, it clears that
  /// hook). The hooks share this filter's arm: the filter itself may go out
  /// of scope. Call it before a Planner is made from the options (the
  /// Planner copies them).
  void ApplyTo(GraspOptions* options) const;

 private:
  struct Arm;  // the immutable state, shared by copies and by the hooks
  std::shared_ptr<const Arm> arm_;
};

}  // namespace sqgrasp
