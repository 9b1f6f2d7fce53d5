#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <optional>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/grasp/contacts.h"
#include "sqgrasp/grasp/gripper.h"
#include "sqgrasp/grasp/score.h"

namespace sqgrasp {

/// Reachability index (0–100, thesis ch. 4) of a grasp pose X_WG, or
/// std::nullopt when the pose lies outside the map (scored as 0). X_WG is in
/// the planner's frame, the input cloud's (compose with X_WC for a world
/// map). Called concurrently from several threads: it must be thread-safe.
/// Supplied by pipeline/robot_filter.h (RobotFilter); without it the term is left out
/// and reported as null.
using ReachabilityFunction = std::function<std::optional<double>(const Eigen::Isometry3d& X_WG)>;

/// Whether the arm can execute a grasp: true when both the grasp pose X_WG
/// and the pre-grasp pose X_WP (planner frame) have an IK solution (the robot
/// module's IK with limits, self-collision and, if the arm stands above it,
/// the scene's table `table_W`). Must be thread-safe.
using KinematicFilter = std::function<bool(const Eigen::Isometry3d& X_WG,
                                           const Eigen::Isometry3d& X_WP, const Plane& table_W)>;

/// Options of grasp synthesis on one superquadric (thesis ch. 5.4–5.5). All
/// vectors and poses are in the frame W of the scene (the input cloud's).
struct GraspOptions {
  ContactOptions contacts;
  /// Coulomb friction coefficient μ: a contact normal must lie within
  /// atan(μ) of the closing line.
  double friction_coefficient = 0.5;
  /// Closing lines within this angle of the table plane (but not in it) are
  /// also tried levelled (contacts where the level line meets the model,
  /// subject to the friction test); 0 disables it. Radians.
  double level_lines_within_rad = DegreesToRadians(25.0);
  /// Tilt samples ±λ about the closing line (thesis 5.4.2), from the base
  /// approach (the one closest to the preferred direction), radians.
  double tilt_range_rad = kHalfPi;
  double tilt_step_rad = DegreesToRadians(15.0);
  /// Approaches farther than this from the preferred direction (straight
  /// down onto the table by default) are not generated; at most pi/2, so an
  /// approach never comes from below the table.
  double max_approach_angle_rad = kHalfPi;
  /// The pre-grasp is this far back along the approach; the gripper's
  /// bodies are checked over the whole straight path from it to the grasp.
  double pregrasp_distance_m = 0.05;
  /// The opening is the object's extent across the closing line plus this
  /// margin (capped at the gripper's maximum opening) ...
  double opening_margin_m = 0.01;
  /// ... and a closing line is admissible only if the extent plus this
  /// smallest margin fits the maximum opening.
  double min_opening_margin_m = 0.004;
  /// Every gripper body stays this far above the table plane.
  double table_clearance_m = 0.005;
  /// The palm stays this far from the object's extent along the approach.
  double palm_clearance_m = 0.005;
  /// The TCP (the closing line) lies at least this deep inside the object's
  /// extent along the approach, so that the line meets the object ...
  double min_insertion_m = 0.003;
  /// ... and the finger pads overlap the object by at least this much,
  /// measured from the fingertips back (or by half the object's extent along
  /// the approach, for an object thinner than twice this).
  double min_pad_overlap_m = 0.01;
  /// The closing line runs through the TCP where it can. For an object too
  /// low for that (a marker or a die lying on the table, whose top the TCP
  /// cannot reach while the fingertips clear the table), or whose contacts
  /// on that line leave the friction cone, it may lie ahead of the TCP,
  /// towards the fingertips, as near the object's centre as the pads allow
  /// but at least this far behind the fingertips.
  double fingertip_contact_margin_m = 0.002;
  /// Observed points: bodies are shrunk by this for the test (sensor noise);
  /// a body may hold up to max_points_in_body of them. Isolated noise is
  /// removed once, when the obstacle points are made (PlannerOptions), so
  /// that a thin obstacle (a rod, a handle) of a few points still counts.
  double point_tolerance_m = 0.002;
  int max_points_in_body = 0;
  /// Spacing of the surface samples of every superquadric that stand in for
  /// its unseen side in the collision test. The Planner uses at most 0.4 ×
  /// the gripper's thinnest body dimension, so that a body cannot cross a
  /// surface between samples.
  double model_sample_spacing_m = 0.005;

  ScoreFormula formula = ScoreFormula::kNormalized;
  GraspScoreWeights weights;
  /// The preferred approach direction (unit); empty: straight down, −n of
  /// the table.
  std::optional<Eigen::Vector3d> preferred_approach_W;
  /// Where the arm comes from, for the travel term; empty: the sensor origin.
  std::optional<Eigen::Vector3d> home_W;
  /// The clearance term saturates at this TCP height above the table.
  double clearance_cap_m = 0.03;
  /// The thesis's normalising factor c (kThesis only), 1/m.
  double thesis_c = 1.0;
  /// Optional reachability index of a grasp pose (see ReachabilityFunction).
  ReachabilityFunction reachability;
  /// Optional: grasps it rejects are dropped (see KinematicFilter).
  KinematicFilter kinematic_filter;

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Checks that the gripper's fingers reach far enough past its TCP for the
/// options' min_insertion_m and min_pad_overlap_m with the palm clearance.
/// @throws std::invalid_argument naming the gripper and the lengths.
void CheckGripperReach(const GripperSpec& gripper, const GraspOptions& options);

}  // namespace sqgrasp
