#include "sqgrasp/grasp/internal/synthesis.h"

#include <algorithm>
#include <cmath>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/geometry/raycast.h"

namespace sqgrasp::internal {
namespace {

double Clamp01(double x) { return std::min(1.0, std::max(0.0, x)); }

}  // namespace

SynthesisContext MakeSynthesisContext(const CollisionWorld& world, int object_index,
                                      const GripperSpec& gripper, const GraspOptions& options) {
  const Superquadric& sq = world.objects()[object_index];
  const Eigen::Vector3d n_W = world.table().normal();
  const Eigen::Vector3d preferred_W = options.preferred_approach_W
                                          ? options.preferred_approach_W->normalized()
                                          : Eigen::Vector3d(-n_W);
  const Eigen::Vector3d home_W = options.home_W.value_or(world.sensor_origin_W());
  const Eigen::Vector3d p_WO = sq.center_W();
  Eigen::Vector3d toward_object_W = p_WO - home_W;
  toward_object_W =
      toward_object_W.norm() > 1e-9 ? Eigen::Vector3d(toward_object_W.normalized()) : preferred_W;
  return SynthesisContext{world, object_index, sq, gripper, options, n_W, preferred_W, home_W,
                          toward_object_W, p_WO, sq.X_WO().linear(),
                          std::atan(options.friction_coefficient), sq.semi_axes().maxCoeff(),
                          gripper.finger_depth_m - gripper.tcp_from_fingertip_m,
                          // The bottom's height: the lowest point along n is −Support(−n).
                          world.table().offset() - sq.Support(-n_W) > options.raised_object_min_m};
}

std::vector<ClosingLine> CandidateClosingLines(const SynthesisContext& context) {
  const Superquadric& sq = context.sq;
  const Eigen::Vector3d& n_W = context.n_W;
  std::vector<ClosingLine> lines = ClosingLines(sq, context.options.contacts);
  const std::size_t num_exact_lines = lines.size();
  for (std::size_t k = 0; k < num_exact_lines; ++k) {
    const Eigen::Vector3d u_W = context.R_WO * lines[k].direction_O;
    const double rise = std::abs(u_W.dot(n_W));
    if (rise < 1e-6 || rise > std::sin(context.options.level_lines_within_rad)) continue;
    const Eigen::Vector3d level_O =
        context.R_WO.transpose() * (u_W - u_W.dot(n_W) * n_W).normalized();
    ClosingLine level = lines[k];
    level.direction_O = level_O;
    // Along a ray from the centre F scales as t^(2/e1): the surface is at
    // t = F(u)^(−e1/2).
    level.contact_O = std::pow(sq.InsideOutsideO(level_O), -0.5 * sq.e1()) * level_O;
    lines.push_back(level);
  }
  return lines;
}

std::vector<ClosingLine> SampledClosingLines(const SynthesisContext& context,
                                             const std::vector<ClosingLine>& tried) {
  const int n = context.options.sampled_headings;
  std::vector<ClosingLine> lines;
  if (n <= 0) return lines;
  const Eigen::Vector3d e1_W = context.n_W.unitOrthogonal();
  const Eigen::Vector3d e2_W = context.n_W.cross(e1_W);
  const double step = kPi / n;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d u_W = std::cos(k * step) * e1_W + std::sin(k * step) * e2_W;
    const Eigen::Vector3d u_O = context.R_WO.transpose() * u_W;
    const bool near_tried = std::any_of(tried.begin(), tried.end(), [&](const ClosingLine& line) {
      return std::abs(line.direction_O.dot(u_O)) > std::cos(0.5 * step);
    });
    if (near_tried) continue;
    ClosingLine line;
    line.kind = ClosingKind::kSampled;
    line.direction_O = u_O;
    // Along a ray from the centre F scales as t^(2/e1).
    line.contact_O = std::pow(context.sq.InsideOutsideO(u_O), -0.5 * context.sq.e1()) * u_O;
    lines.push_back(line);
  }
  return lines;
}

LineFrame MakeLineFrame(const SynthesisContext& context, const ClosingLine& line,
                        const Eigen::Vector3d& u_W, double extent_m, double width_m) {
  const GripperSpec& gripper = context.gripper;
  LineFrame frame;
  frame.u_W = u_W;
  frame.extent_m = extent_m;
  frame.width_m = width_m;
  // The base approach: perpendicular to the line, nearest the preferred
  // direction; for a line along it, from the home side.
  const Eigen::Vector3d& preferred_W = context.preferred_W;
  const Eigen::Vector3d& toward_W = context.toward_object_W;
  Eigen::Vector3d a0_W = preferred_W - preferred_W.dot(u_W) * u_W;
  if (a0_W.norm() < 1e-6) a0_W = toward_W - toward_W.dot(u_W) * u_W;
  if (a0_W.norm() < 1e-6) a0_W = u_W.unitOrthogonal();
  a0_W.normalize();
  frame.a0_W = a0_W;
  frame.b_W = u_W.cross(a0_W);
  frame.bodies = GripperBodies(gripper, width_m, context.options.pregrasp_distance_m);
  frame.closing_region.center_G =
      Eigen::Vector3d(0.0, 0.0, gripper.tcp_from_fingertip_m - 0.5 * gripper.finger_depth_m);
  frame.closing_region.half_extents_m =
      Eigen::Vector3d(0.5 * gripper.finger_width_m, 0.5 * width_m, 0.5 * gripper.finger_depth_m);
  frame.contact_plus_W = context.p_WO + context.R_WO * line.contact_O;
  frame.contact_minus_W = context.p_WO - context.R_WO * line.contact_O;
  return frame;
}

std::optional<Approach> TiltedApproach(const SynthesisContext& context, const LineFrame& frame,
                                       double tilt_rad) {
  Approach approach;
  approach.tilt_rad = tilt_rad;
  approach.a_W = std::cos(tilt_rad) * frame.a0_W + std::sin(tilt_rad) * frame.b_W;
  const Eigen::Vector3d& a_W = approach.a_W;
  approach.cos_preferred = std::min(1.0, std::max(-1.0, a_W.dot(context.preferred_W)));
  if (std::acos(approach.cos_preferred) > context.options.max_approach_angle_rad + 1e-9 ||
      a_W.dot(context.n_W) > 1e-9) {
    return std::nullopt;
  }
  approach.R_WG.col(0) = frame.u_W.cross(a_W);
  approach.R_WG.col(1) = frame.u_W;
  approach.R_WG.col(2) = a_W;
  return approach;
}

Placement PlaceAlongApproach(const SynthesisContext& context, const LineFrame& frame,
                             const Approach& approach) {
  const Superquadric& sq = context.sq;
  const GraspOptions& options = context.options;
  const Eigen::Vector3d& a_W = approach.a_W;
  const Eigen::Vector3d& p_WO = context.p_WO;
  Placement placement;
  // The object's extent towards the gripper; the palm clears it.
  const double extent_back = sq.Support(-a_W) + a_W.dot(p_WO);
  placement.extent_back_m = extent_back;
  double s = std::max(0.0, extent_back - context.reach_past_tcp_m + options.palm_clearance_m);
  // Every body corner clears the table (moving back along an approach that
  // points down raises it).
  const double up_a = context.n_W.dot(a_W);
  bool table_ok = true;
  for (const GripperBox& body : frame.bodies) {
    for (int corner = 0; corner < 8 && table_ok; ++corner) {
      const Eigen::Vector3d sign(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
      const Eigen::Vector3d p_G = body.center_G + sign.cwiseProduct(body.half_extents_m);
      const double h0 = context.world.table().SignedDistance(p_WO + approach.R_WG * p_G);
      if (h0 >= options.table_clearance_m) continue;
      if (up_a < -1e-9) {
        s = std::max(s, (options.table_clearance_m - h0) / -up_a);
      } else {
        table_ok = false;
      }
    }
  }
  // The deepest the TCP may sit back: the pads overlap the object by
  // min_pad_overlap_m (half its extent along the approach if thinner).
  const double extent_along = extent_back + sq.Support(a_W) - a_W.dot(p_WO);
  const double pad_overlap = std::min(options.min_pad_overlap_m, 0.5 * extent_along);
  const double s_max = extent_back + context.gripper.tcp_from_fingertip_m - pad_overlap;
  placement.shift_m = s;
  placement.max_shift_m = s_max;
  if (!table_ok) {
    placement.status = Placement::Status::kTable;
  } else if (s > s_max) {
    placement.status = Placement::Status::kShallow;
  }
  return placement;
}

ContactPair ContactsOnClosingLine(const SynthesisContext& context, const LineFrame& frame,
                                  const Approach& approach, const Placement& placement) {
  using Failure = ContactPair::Failure;
  const Superquadric& sq = context.sq;
  const GraspOptions& options = context.options;
  const Eigen::Vector3d& a_W = approach.a_W;
  const Eigen::Vector3d& u_W = frame.u_W;
  const double s = placement.shift_m;
  const double line_max = placement.extent_back_m - options.min_insertion_m;
  const double line_ahead = std::max(
      0.0,
      s - std::max(0.0, context.gripper.tcp_from_fingertip_m - options.fingertip_contact_margin_m));
  const double line_candidates[2] = {s, line_ahead};
  ContactPair pair;
  pair.line_depth_m = s;
  for (int k = 0; k < 2 && pair.failure != Failure::kNone; ++k) {
    if (k == 1 && line_ahead >= s - 1e-12) break;
    pair.line_depth_m = line_candidates[k];
    if (pair.line_depth_m > line_max + 1e-12) continue;
    pair.contact1_W = frame.contact_minus_W;
    pair.contact2_W = frame.contact_plus_W;
    const Eigen::Vector3d p_WL = context.p_WO - pair.line_depth_m * a_W;  // the line's point
    if (pair.line_depth_m > 1e-9) {
      // Where the closing line meets the model.
      const double far = frame.extent_m + 1.0;
      const std::optional<double> t1 = IntersectRay(sq, p_WL - far * u_W, u_W);
      const std::optional<double> t2 = IntersectRay(sq, p_WL + far * u_W, -u_W);
      // The fingers close symmetrically about the line's point: it must lie
      // inside the chord, one contact on each side (off the solid, the chord
      // is on one side of it).
      if (!t1 || !t2) {
        pair.failure = Failure::kContacts;
        continue;
      }
      pair.contact1_W = p_WL - far * u_W + *t1 * u_W;
      pair.contact2_W = p_WL + far * u_W - *t2 * u_W;
      if (!((pair.contact1_W - p_WL).dot(u_W) < 0.0 && (pair.contact2_W - p_WL).dot(u_W) > 0.0)) {
        pair.failure = Failure::kContacts;
        continue;
      }
    }
    const double angle1 =
        std::acos(std::min(1.0, std::max(-1.0, -sq.Normal(pair.contact1_W).dot(u_W))));
    const double angle2 =
        std::acos(std::min(1.0, std::max(-1.0, sq.Normal(pair.contact2_W).dot(u_W))));
    pair.worst_angle_rad = std::max(angle1, angle2);
    pair.failure = pair.worst_angle_rad > context.cone_rad ? Failure::kFriction : Failure::kNone;
  }
  return pair;
}

Collision GripperCollision(const SynthesisContext& context, const LineFrame& frame,
                           const Eigen::Isometry3d& X_WG) {
  const CollisionWorld& world = context.world;
  const GraspOptions& options = context.options;
  for (const GripperBox& body : frame.bodies) {
    Eigen::Isometry3d X_WB = X_WG;
    X_WB.translation() = X_WG * body.center_G;
    if (world.BoxHitsModel(X_WB, body.half_extents_m, -1, false, context.object_index,
                           options.neighbour_clearance_m)) {
      return Collision::kModel;
    }
    const CollisionWorld::BoxCount count =
        world.CountInBox(X_WB, body.half_extents_m, options.point_tolerance_m,
                         options.max_points_in_body, -1, true, false);
    if (count.observed > options.max_points_in_body) return Collision::kPoints;
  }
  // Between the pads only this object may lie.
  Eigen::Isometry3d X_WR = X_WG;
  X_WR.translation() = X_WG * frame.closing_region.center_G;
  const Eigen::Vector3d& half_extents = frame.closing_region.half_extents_m;
  return world.BoxHitsModel(X_WR, half_extents, context.object_index, true) ? Collision::kModel
                                                                            : Collision::kNone;
}

GraspQuality GraspQualityOf(const SynthesisContext& context, const LineFrame& frame,
                            const Approach& approach, const Eigen::Isometry3d& X_WG,
                            const ContactPair& contacts, const Eigen::Vector3d& pregrasp_W) {
  const GraspOptions& options = context.options;
  const Eigen::Vector3d p_WG = X_WG.translation();
  const Eigen::Vector3d p_WL = context.p_WO - contacts.line_depth_m * approach.a_W;
  GraspQuality q;
  q.worst_contact_angle_rad = contacts.worst_angle_rad;
  q.antipodal = Clamp01(1.0 - contacts.worst_angle_rad / context.cone_rad);
  q.approach = Clamp01(0.5 * (1.0 + approach.a_W.dot(context.toward_object_W)));
  q.vertical = Clamp01(0.5 * (1.0 + approach.cos_preferred));
  q.angle_from_preferred_rad = std::acos(approach.cos_preferred);
  q.distance_to_centre_m = (p_WL - context.p_WO).norm();
  q.centre = 1.0 - std::min(1.0, q.distance_to_centre_m / context.largest_axis_m);
  q.height_above_table_m = context.world.table().SignedDistance(p_WG);
  q.clearance = Clamp01(q.height_above_table_m / options.clearance_cap_m);
  q.width = Clamp01(1.0 - frame.width_m / context.gripper.max_opening_m);
  q.travel_m = (pregrasp_W - context.home_W).norm();
  if (options.reachability) q.reachability = options.reachability(X_WG).value_or(0.0);
  return q;
}

}  // namespace sqgrasp::internal
