#pragma once

#include <Eigen/Geometry>
#include <chrono>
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
  /// When the closing lines of thesis table 5.4.1 (and their levelled
  /// copies) give no admissible grasp — a neighbour blocks them, say — level
  /// closing lines through the centre at this many headings over half a turn
  /// about the table normal are tried as well (those within half a step of a
  /// line already tried are skipped); the friction test decides whether the
  /// contacts are antipodal enough. 0: none.
  int sampled_headings = 12;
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
  /// Every gripper body stays this far from the other objects' models (the
  /// same 5 mm as from the table and the grasped object's extent: a fitted
  /// surface is known to a few millimetres). Exact collision test only.
  double neighbour_clearance_m = 0.005;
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
  /// For an object standing on another — its model's bottom more than
  /// raised_object_min_m above the table — the gripper is tried at this many
  /// further heights when at its lowest admissible height (the TCP as deep as
  /// the palm and table clearances allow) it collides or its closing line
  /// misses the model: spread evenly up to the highest one at which the pads
  /// still overlap the object by min_pad_overlap_m, so that the fingers stay
  /// clear of the object below. 0: the lowest height only.
  int extra_heights = 3;
  /// Above this the object stands on something other than the table (the
  /// 1.5 cm of issue 18's diagnosis of the uncovered objects).
  double raised_object_min_m = 0.015;
  /// Observed points: bodies are shrunk by this for the test (sensor noise);
  /// a body may hold up to max_points_in_body of them. Isolated noise is
  /// removed once, when the obstacle points are made (PlannerOptions), so
  /// that a thin obstacle (a rod, a handle) of a few points still counts.
  double point_tolerance_m = 0.002;
  int max_points_in_body = 0;
  /// The gripper's bodies against the models: exactly (MPR, libccd, on the
  /// superquadrics' closed-form support points; CollisionWorldOptions), or,
  /// false, by the older surface-sampling test, kept for comparison.
  bool exact_collision = true;
  /// With exact_collision false: spacing of the surface samples of every
  /// superquadric that stand in for it in the collision test. The Planner
  /// uses at most 0.4 × the gripper's thinnest body dimension, so that a
  /// body cannot cross a surface between samples.
  double model_sample_spacing_m = 0.005;
  /// A model's unseen side is an estimate: where it reaches more than this
  /// in front of what the sensor saw along the same ray (into space the view
  /// shows empty), it is no obstacle (CollisionWorld). 1 cm is three times
  /// the axial noise of a Kinect-class sensor at 1.5 m (Nguyen et al. 2012:
  /// σ(z) = 1.2 mm + 1.9 mm · (z − 0.4 m)², z in metres) and covers the fit's
  /// residual. Negative: every model is solid throughout. The Planner takes
  /// its input cloud as the one view; give −1 for a cloud merged from
  /// several views.
  double free_space_margin_m = 0.01;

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
  /// Optional wall-clock deadline. Hypotheses are tried best first (every
  /// line's base approach, then all lines tilted by ±1 step, ±2 steps, ...);
  /// once the deadline has passed, those not yet started are skipped
  /// (ObjectGrasps::num_skipped), except the base approaches of the thesis
  /// table's lines, which are always tried. The Planner sets it from
  /// PlannerOptions::grasp_budget_ms.
  std::optional<std::chrono::steady_clock::time_point> deadline;

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Checks that the gripper's fingers reach far enough past its TCP for the
/// options' min_insertion_m and min_pad_overlap_m with the palm clearance.
/// @throws std::invalid_argument naming the gripper and the lengths.
void CheckGripperReach(const GripperSpec& gripper, const GraspOptions& options);

}  // namespace sqgrasp
