#pragma once

// Not installed: the MJCF text of a round's world and its compilation in
// memory (mjcf.cc), and the names through which the simulation (physics.cc)
// finds the world's parts in the compiled model.

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <vector>

#include "sqgrasp/sim/object_set.h"
#include "sqgrasp/sim/physics.h"

namespace sqgrasp::sim::internal {

/// Names in the MJCF: object i is body "o<i>" (one free joint), the pile's
/// walls are geoms "wall0" to "wall3", the hand is body "hand" (free joint)
/// welded to the mocap body "hand_target", and each finger is a body, a
/// slide joint and a position actuator named "finger_l" or "finger_r".
inline constexpr int kNumWalls = 4;
inline constexpr const char* kHandBody = "hand";
inline constexpr const char* kHandTargetBody = "hand_target";
inline constexpr const char* kFingerNames[2] = {"finger_l", "finger_r"};
inline std::string ObjectBodyName(std::size_t i) { return "o" + std::to_string(i); }
inline std::string WallGeomName(int w) { return "wall" + std::to_string(w); }
/// With an arm: the body, hinge and position servo of joint j are "arm<j>",
/// capsule c of the robot is geom "arm_g<c>", and the hand (no free joint)
/// is body "hand" inside the last joint's body.
inline std::string ArmBodyName(int j) { return "arm" + std::to_string(j); }
inline std::string ArmGeomName(int c) { return "arm_g" + std::to_string(c); }
/// Arm servo stiffness, N·m/rad (the feed-forward of SimWorld's TrackArm
/// needs it with the joint damping).
inline constexpr double kArmKp_n_m_rad = 5000.0;

/// The MJCF text of a world: the table, the pile's walls if `walls`, the
/// objects as free bodies at X_WO (each convex part a mesh geom whose hull
/// MuJoCo computes, the mass shared by volume) and the hand, parked at
/// kHandParking_W. Numbers carry 10 significant digits.
std::string WorldMjcf(const std::vector<ObjectType>& objects,
                      const std::vector<Eigen::Isometry3d>& X_WO, const PhysicsOptions& options,
                      bool walls);

/// Compiles MJCF text from memory (MuJoCo's virtual file system; nothing is
/// written to disk). The caller owns the model (mj_deleteModel).
/// @throws std::runtime_error with MuJoCo's message when it fails.
mjModel* CompileMjcf(const std::string& text);

}  // namespace sqgrasp::sim::internal
