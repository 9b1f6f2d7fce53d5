#pragma once

// Not installed: the stages of antipodal grasp synthesis on one superquadric
// (PlanObjectGrasps in grasp.cc; thesis ch. 5.4–5.5, docs/grasps.md). All
// vectors and poses are in the scene frame W. The stages, in the order a
// hypothesis meets them:
//   1. closing lines     CandidateClosingLines
//   2. approaches, tilts MakeLineFrame, TiltedApproach
//   3. placement         PlaceAlongApproach (the TCP's shift back, the table)
//   4. contacts/friction ContactsOnClosingLine
//   5. collision         GripperCollision
//   6. score             GraspQualityOf (and GraspScore, score.h)

#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <vector>

#include "sqgrasp/geometry/superquadric.h"
#include "sqgrasp/grasp/collision_world.h"
#include "sqgrasp/grasp/contacts.h"
#include "sqgrasp/grasp/grasp_options.h"
#include "sqgrasp/grasp/gripper.h"
#include "sqgrasp/grasp/score.h"

namespace sqgrasp::internal {

/// What every stage reads about the object being grasped (built once).
struct SynthesisContext {
  const CollisionWorld& world;
  int object_index;
  const Superquadric& sq;
  const GripperSpec& gripper;
  const GraspOptions& options;
  Eigen::Vector3d n_W;              ///< the table's up normal
  Eigen::Vector3d preferred_W;      ///< the preferred approach, unit
  Eigen::Vector3d home_W;           ///< where the arm comes from (the travel term)
  Eigen::Vector3d toward_object_W;  ///< unit, from home to the object's centre
  Eigen::Vector3d p_WO;             ///< the object's centre
  Eigen::Matrix3d R_WO;             ///< the object's orientation
  double cone_rad;                  ///< the friction cone's half angle, atan(μ)
  double largest_axis_m;            ///< the largest semi-axis
  double reach_past_tcp_m;          ///< how far the fingers reach past the TCP
  bool raised;                      ///< the bottom is above raised_object_min_m
};

/// The context of object `object_index` of the world (options validated).
SynthesisContext MakeSynthesisContext(const CollisionWorld& world, int object_index,
                                      const GripperSpec& gripper, const GraspOptions& options);

/// Stage 1. The antipodal lines of thesis table 5.4.1 (ClosingLines), and a
/// levelled copy of each line that runs within level_lines_within_rad of the
/// table but not along it: a fitted model of an object lying on the table is
/// often tilted a little, and its tilted lines would put the lower fingertip
/// into the table. A levelled line is not exactly antipodal on the model; the
/// friction test of stage 4 decides.
std::vector<ClosingLine> CandidateClosingLines(const SynthesisContext& context);

/// Stage 1, fallback: level lines through the centre at
/// options.sampled_headings headings about the table normal, skipping those
/// within half a step of a line in `tried` (kind kSampled; contacts where the
/// line meets the model).
std::vector<ClosingLine> SampledClosingLines(const SynthesisContext& context,
                                             const std::vector<ClosingLine>& tried);

/// Stage 2, per closing line: what every approach about it shares.
struct LineFrame {
  Eigen::Vector3d u_W;   ///< the closing direction (unit)
  double extent_m = 0;   ///< the object's extent across the line
  double width_m = 0;    ///< the opening: extent plus margin, capped at the maximum
  Eigen::Vector3d a0_W;  ///< the base approach: perpendicular to u, nearest the preferred
  Eigen::Vector3d b_W;   ///< u × a0: a tilt t gives cos t · a0 + sin t · b
  /// The gripper's bodies opened to width_m, swept back from the pre-grasp.
  std::array<GripperBox, 3> bodies;
  /// The region between the pads, fingertips to palm.
  GripperBox closing_region;
  /// The contacts of the line through the centre: c ± R_WO · contact_O.
  Eigen::Vector3d contact_plus_W, contact_minus_W;
};
LineFrame MakeLineFrame(const SynthesisContext& context, const ClosingLine& line,
                        const Eigen::Vector3d& u_W, double extent_m, double width_m);

/// Stage 2, per tilt: the approach a = cos t · a0 + sin t · b and the gripper
/// frame (x = u × a, y = u, z = a); std::nullopt when the approach lies
/// beyond max_approach_angle_rad of the preferred direction or comes from
/// below the table.
struct Approach {
  Eigen::Vector3d a_W;
  Eigen::Matrix3d R_WG;
  double tilt_rad = 0.0;
  double cos_preferred = 1.0;  ///< a · preferred, clamped to [−1, 1]
};
std::optional<Approach> TiltedApproach(const SynthesisContext& context, const LineFrame& frame,
                                       double tilt_rad);

/// Stage 3: the TCP's shift s back along the approach (TCP = c − s·a): the
/// palm clears the object and every body corner the table, and the pads
/// still overlap the object by min_pad_overlap_m (half its extent along the
/// approach if it is thinner).
struct Placement {
  enum class Status { kOk, kTable, kShallow };
  Status status = Status::kOk;
  double shift_m = 0.0;
  /// The largest shift at which the pads still overlap the object by
  /// min_pad_overlap_m (>= shift_m when the status is kOk).
  double max_shift_m = 0.0;
  /// The object's extent along the approach, towards the gripper, from the
  /// centre's projection.
  double extent_back_m = 0.0;
};
Placement PlaceAlongApproach(const SynthesisContext& context, const LineFrame& frame,
                             const Approach& approach);

/// Stage 4: the closing line at c − depth·a, at least min_insertion_m inside
/// the object's extent: through the TCP (depth = s) if it can, else ahead of
/// it, as near the centre as the fingertips allow; its contacts where it
/// meets the model, one on each side of the line's point, their normals
/// within the friction cone.
struct ContactPair {
  enum class Failure { kShallow, kContacts, kFriction, kNone };
  Failure failure = Failure::kShallow;
  Eigen::Vector3d contact1_W, contact2_W;  ///< on the −y and +y fingers' sides
  double worst_angle_rad = 0.0;
  double line_depth_m = 0.0;  ///< the line's shift back from the centre
};
ContactPair ContactsOnClosingLine(const SynthesisContext& context, const LineFrame& frame,
                                  const Approach& approach, const Placement& placement);

/// Stage 5: the gripper's bodies, swept from the pre-grasp, against every
/// model and the observed points, and the closing region against the other
/// objects' models (a neighbour would be squeezed along).
enum class Collision { kNone, kModel, kPoints };
Collision GripperCollision(const SynthesisContext& context, const LineFrame& frame,
                           const Eigen::Isometry3d& X_WG);

/// Stage 6: the quality terms of an admissible grasp (GraspQuality; the
/// reachability from options.reachability when set).
GraspQuality GraspQualityOf(const SynthesisContext& context, const LineFrame& frame,
                            const Approach& approach, const Eigen::Isometry3d& X_WG,
                            const ContactPair& contacts, const Eigen::Vector3d& pregrasp_W);

}  // namespace sqgrasp::internal
