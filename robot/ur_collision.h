#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/robot/capsule.h"
#include "sqgrasp/robot/ur_kinematics.h"

namespace sqgrasp {

/// One link's collision capsule, its end points in DH frame `frame` (0 the
/// base, 6 the flange), metres.
struct LinkCapsule {
  std::string name;
  int frame = 0;
  Capsule capsule;
};

/// A UR arm's self-collision model: capsules and the pairs that are checked
/// (the others are allowed to touch: adjacent links, and pairs found in
/// contact in every sampled configuration).
struct UrCollisionModel {
  std::vector<LinkCapsule> links;
  /// Capsules closer than this count as colliding, metres.
  double margin_m = 0.01;
  std::vector<std::pair<int, int>> checked_pairs;
};

/// Capsules of the UR5 / UR5e from their public link offsets (shoulder,
/// elbow and wrist offsets along the joint axes; housing diameters rounded
/// up): approximations, with every pair whose links are not adjacent
/// checked, then pruned by AllowedCollisionMatrix().
UrCollisionModel Ur5CollisionModel();
UrCollisionModel Ur5eCollisionModel();

/// Fills model.checked_pairs: every pair of capsules on frames more than one
/// apart that is apart (by more than the margin) in at least one of
/// `samples` seeded random in-limit configurations.
void ComputeAllowedCollisions(const UrParameters& ur, UrCollisionModel* model, int samples = 2000,
                              unsigned seed = 1);

/// The capsule model of `ur` (by name: "ur5e", else the UR5's) with its
/// allowed collisions computed (2,000 samples, seed 1): the model the CLI's
/// maps and `plan --robot` use.
UrCollisionModel PrunedUrCollisionModel(const UrParameters& ur);

/// True when a checked pair of capsules is closer than the margin.
bool InSelfCollision(const UrParameters& ur, const UrCollisionModel& model, const JointVector6& q);

}  // namespace sqgrasp
