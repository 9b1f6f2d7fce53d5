#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/geometry/superquadric.h"
#include "sqgrasp/grasp/contacts.h"
#include "sqgrasp/grasp/gripper.h"

namespace sqgrasp {

/// How a grasp's score is formed (DESIGN.md §5).
enum class ScoreFormula {
  /// Every term mapped to [0, 1] and averaged with GraspScoreWeights; the
  /// score is in [0, 1].
  kNormalized,
  /// Thesis eq. 5.11 as printed, G = (RI/100 + c·t − d)·s, with t the travel
  /// from `home` to the pre-grasp (m), d the TCP's distance from the centre
  /// (m), s the TCP's height above the table (m) and RI = 0 without a map.
  /// Mixed units; kept for comparison.
  kThesis,
};

/// Weights of the normalised score's terms (each term is in [0, 1]; a weight
/// of 0 drops the term). See GraspQuality for the terms.
struct GraspScoreWeights {
  double reachability = 1.0;  ///< RI/100, only when a reachability function is set
  double approach = 0.5;      ///< approach from the robot's side (the thesis's t)
  double vertical = 1.0;      ///< approach along the preferred direction
  double centre = 1.0;        ///< TCP close to the superquadric's centre (the thesis's d)
  double clearance = 0.5;     ///< TCP high above the table (the thesis's s)
  double antipodal = 1.0;     ///< contact normals well inside the friction cone
  double width = 0.5;         ///< room to spare in the opening
};

/// Reachability index (0–100, thesis ch. 4) of a grasp pose X_WG, or
/// std::nullopt when the pose lies outside the map (scored as 0). X_WG is in
/// the planner's frame, the input cloud's (compose with X_WC for a world
/// map). Called concurrently from several threads: it must be thread-safe.
/// Supplied by the robot module (issue 5); without it the term is left out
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
  double tilt_step_rad = 0.2617993877991494;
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

/// The terms of one grasp's score (each normalised term in [0, 1]) and the
/// raw quantities they come from.
struct GraspQuality {
  double antipodal = 0.0;  ///< 1 − worst contact angle / atan(μ)
  double approach = 0.0;   ///< (1 + a·u)/2, u from home towards the object
  double vertical = 0.0;   ///< (1 + a·p)/2, p the preferred direction
  double centre = 0.0;     ///< 1 − min(1, d / largest semi-axis)
  double clearance = 0.0;  ///< min(1, s / clearance_cap_m)
  double width = 0.0;      ///< 1 − opening / max opening
  /// RI (0–100; 0 outside the map); std::nullopt without a reachability function.
  std::optional<double> reachability;
  double worst_contact_angle_rad = 0.0;
  double distance_to_centre_m = 0.0;
  double height_above_table_m = 0.0;
  double travel_m = 0.0;
  double angle_from_preferred_rad = 0.0;
};

/// One grasp (DESIGN.md §2): the gripper pose X_WG (TCP; +z the approach,
/// ±y the closing direction), the opening, the pre-grasp and the contacts.
struct Grasp {
  int object_index = -1;
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  double width_m = 0.0;
  Eigen::Vector3d pregrasp_W = Eigen::Vector3d::Zero();
  /// Contacts on the model: first the one on the −y finger's side.
  Eigen::Vector3d contact_W[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  ClosingKind kind = ClosingKind::kAxis;
  double tilt_rad = 0.0;
  /// How far the TCP was moved back from the centre along the approach so
  /// that the palm or the fingers clear the object or the table, metres.
  double shift_m = 0.0;
  /// How far ahead of the TCP along the approach the closing line (and the
  /// contacts) lie: 0 unless the object is too low (GraspOptions::
  /// fingertip_contact_margin_m), metres.
  double closing_offset_m = 0.0;
  double score = 0.0;
  GraspQuality quality;

  Eigen::Vector3d approach_W() const { return X_WG.linear().col(2); }
  Eigen::Vector3d closing_W() const { return X_WG.linear().col(1); }
};

/// Why hypotheses were dropped, in the order the checks run.
struct GraspRejections {
  int too_wide = 0;     ///< extent across the line + margin above the opening
  int too_narrow = 0;   ///< extent below the minimum opening
  int from_below = 0;   ///< approach beyond max_approach_angle_rad, or from below
  int table = 0;        ///< a body would come within table_clearance_m of the table
  int shallow = 0;      ///< clear of the table, the fingers would not reach the object
  int contacts = 0;     ///< after a shift, the closing line misses the model or the TCP
                        ///< is not between the contacts
  int friction = 0;     ///< a contact normal outside the friction cone
  int models = 0;       ///< a body hits a superquadric (this object's or another's), or
                        ///< another object's lies between the fingers
  int points = 0;       ///< a body holds more than max_points_in_body observed points
  int unreachable = 0;  ///< the kinematic filter found no IK for the grasp or pre-grasp
};

/// The superquadrics, the table and the observed points of one scene, with a
/// grid over them for collision queries. Built once, then shared read-only
/// (thread-safe const queries) by the per-object planners.
class CollisionWorld {
 public:
  /// `objects` are the fitted models (index = object index), `table` the
  /// support plane (normal up), `observed_points_W` the sensor's points that
  /// are obstacles (the objects' own points and anything else above the
  /// table; not the table itself), `sensor_origin_W` the camera centre. The
  /// models are sampled in parallel on `num_threads` threads (0: all cores).
  /// @throws std::invalid_argument for non-finite points or points more than
  /// 10 km from the origin, or a bad spacing.
  CollisionWorld(std::vector<Superquadric> objects, const Plane& table,
                 const std::vector<Eigen::Vector3d>& observed_points_W,
                 const Eigen::Vector3d& sensor_origin_W, double model_sample_spacing_m = 0.005,
                 int num_threads = 0);

  const std::vector<Superquadric>& objects() const { return objects_; }
  const Plane& table() const { return table_; }
  const Eigen::Vector3d& sensor_origin_W() const { return sensor_origin_W_; }
  int num_observed_points() const { return num_observed_; }
  int num_model_points() const { return num_model_; }

  /// Counts the model samples and observed points inside the box (centre and
  /// axes X_WB, half extents; observed points against the box shrunk by
  /// `point_tolerance_m`). Samples of model `ignore_model` (if >= 0) and,
  /// with `count_observed` false, observed points are not counted. Stops
  /// counting once models > 0 or observed > limit.
  struct BoxCount {
    int models = 0;
    int observed = 0;
  };
  BoxCount CountInBox(const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& half_extents,
                      double point_tolerance_m, int observed_limit, int ignore_model = -1,
                      bool count_observed = true) const;
  /// True when a corner or the centre of the box lies inside a superquadric
  /// other than `ignore_model`.
  bool BoxCornerInsideModel(const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& half_extents,
                            int ignore_model = -1) const;

 private:
  std::vector<Superquadric> objects_;
  std::vector<double> object_radius_;
  Plane table_;
  Eigen::Vector3d sensor_origin_W_;
  // A dense grid in compressed rows: the points of cell i are
  // [cell_start_[i], cell_start_[i + 1]) in points_ / owner_ (-1 observed,
  // else the model's index).
  Eigen::Vector3d grid_min_ = Eigen::Vector3d::Zero();
  double cell_ = 0.02;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<int> cell_start_;
  std::vector<Eigen::Vector3f> points_;
  std::vector<int> owner_;
  int num_observed_ = 0;
  int num_model_ = 0;
};

/// Grasps of one object, best first, and what was rejected.
struct ObjectGrasps {
  std::vector<Grasp> grasps;
  int num_hypotheses = 0;
  GraspRejections rejected;
  /// Empty when there are grasps; otherwise one line saying why not.
  std::string no_grasp_reason;
  double time_ms = 0.0;
};

/// Antipodal grasp synthesis on object `object_index` of the world (thesis
/// ch. 5.4–5.5, DESIGN.md §5): closing lines from thesis table 5.4.1 /
/// eq. 5.9 (ClosingLines), kept when the object's extent across the line
/// (plus margin) fits the opening; for each, approaches perpendicular to the
/// line, tilted by ±λ about it from the one nearest the preferred direction,
/// never from below; the TCP on the line through the centre, moved back
/// along the approach just far enough that the palm clears the object and
/// every body clears the table (and never so far that the fingers would not
/// reach the object); contacts where the closing line meets the model, their
/// normals within the friction cone; the gripper's boxes, swept from the
/// pre-grasp, free of every model and of observed points, and no other
/// object's model between the fingers; then scored.
/// @throws std::invalid_argument for bad options or an index out of range.
ObjectGrasps PlanObjectGrasps(const CollisionWorld& world, int object_index,
                              const GripperSpec& gripper, const GraspOptions& options = {});

}  // namespace sqgrasp
