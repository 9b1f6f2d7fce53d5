#pragma once

// Antipodal grasp synthesis on superquadrics (thesis ch. 5.4–5.5). The
// options are in grasp_options.h, the collision world in collision_world.h,
// the score in score.h; the stages of PlanObjectGrasps are in
// internal/synthesis.h (docs/grasps.md).

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "sqgrasp/grasp/collision_world.h"
#include "sqgrasp/grasp/contacts.h"
#include "sqgrasp/grasp/grasp_options.h"
#include "sqgrasp/grasp/gripper.h"
#include "sqgrasp/grasp/score.h"

namespace sqgrasp {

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

/// Grasps of one object, best first, and what was rejected.
struct ObjectGrasps {
  std::vector<Grasp> grasps;
  int num_hypotheses = 0;
  /// Hypotheses not tried because options.deadline had passed.
  int num_skipped = 0;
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
