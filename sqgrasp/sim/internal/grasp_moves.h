#pragma once

// Not installed: the moves of a grasp attempt (VGN's protocol), shared by
// the hand that executes them (hand.cc) and the planner that checks an
// arm's motion for them before proposing a grasp (clutter_removal.cc).

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "sqgrasp/common/angles.h"

namespace sqgrasp::sim::internal {

/// How far back along the approach the session's attempts start, m.
inline constexpr double kPregrasp_m = 0.05;

/// The lift: 0.1 m, vertically when the approach is more than 60° from
/// straight down, else back along the approach.
inline constexpr double kLift_m = 0.1;
inline constexpr double kSideGraspAngle_rad = kPi / 3.0;

/// The moves of an attempt at X_WG: the pre-grasp X_WP (`pregrasp_m` back
/// along the approach) and the lift.
struct GraspMoves {
  Eigen::Vector3d approach_W;
  Eigen::Isometry3d X_WP;
  Eigen::Vector3d lift_W;
};

inline GraspMoves PlanMoves(const Eigen::Isometry3d& X_WG, double pregrasp_m) {
  GraspMoves moves;
  moves.approach_W = X_WG.linear().col(2);
  moves.X_WP = X_WG;
  moves.X_WP.translation() -= pregrasp_m * moves.approach_W;
  const double angle_from_down = std::acos(std::clamp(-moves.approach_W.z(), -1.0, 1.0));
  moves.lift_W = angle_from_down > kSideGraspAngle_rad ? Eigen::Vector3d(0.0, 0.0, kLift_m)
                                                       : -kLift_m * moves.approach_W;
  return moves;
}

}  // namespace sqgrasp::sim::internal
