#pragma once

// Not installed: the fixed layout of a round's world (DESIGN.md §7), shared
// by its MJCF text (mjcf.cc), its simulation (physics.cc) and its scenes
// (scene_generation.cc).

#include <Eigen/Core>

namespace sqgrasp::sim::internal {

/// Gravity along −z of W, m/s².
inline constexpr double kGravity_m_s2 = 9.81;

/// The table's top is z = 0 of W, the workspace a 0.3 m square around the
/// origin. The table is a MuJoCo plane (drawn 1 m square, colliding
/// everywhere): against a box every convex part of every object is a
/// narrow-phase candidate at every step (the box's bounding sphere holds them
/// all), while a plane is tested per geom in O(1) and gives several contact
/// points per part. Objects leave the workspace, and are removed, long before
/// the plane's edge. Metres.
inline constexpr double kTableHalfSize_m = 0.5;
inline constexpr double kWorkspaceHalf_m = 0.15;
/// An object whose origin ends below this height fell off the table, m.
inline constexpr double kFallenHeight_m = -0.02;

/// Where the hand waits between attempts (the origin of G in W), m.
inline const Eigen::Vector3d kHandParking_W(0.0, 0.0, 1.0);

/// Where removed objects are kept (no collisions, pinned every step), m in W.
inline Eigen::Vector3d ParkingSpot(int object) { return {100.0 + 1.0 * object, 100.0, 10.0}; }

}  // namespace sqgrasp::sim::internal
