#include "sqgrasp/robot/ur_collision.h"

#include <random>

namespace sqgrasp {
namespace {

// Capsules from the arm's offsets along the joint axes (all on the +z side
// of the DH frames 1-3): shoulder, elbow and wrist-1 offsets, and the
// housing radii.
UrCollisionModel Model(const UrParameters& ur, double shoulder_offset, double elbow_offset,
                       double r_base, double r_upper, double r_fore, double r_wrist) {
  const double forearm_offset = shoulder_offset - elbow_offset;
  UrCollisionModel model;
  auto add = [&](const char* name, int frame, Eigen::Vector3d a, Eigen::Vector3d b, double r) {
    model.links.push_back({name, frame, Capsule{a, b, r}});
  };
  add("base", 0, {0, 0, 0}, {0, 0, ur.d1}, r_base);
  add("shoulder", 1, {0, 0, 0}, {0, 0, shoulder_offset}, r_upper);
  add("upper_arm", 2, {-ur.a2, 0, shoulder_offset}, {0, 0, shoulder_offset}, r_upper);
  add("elbow", 2, {0, 0, shoulder_offset}, {0, 0, forearm_offset}, r_fore);
  add("forearm", 3, {-ur.a3, 0, forearm_offset}, {0, 0, forearm_offset}, r_fore);
  add("wrist_1", 3, {0, 0, forearm_offset}, {0, 0, ur.d4}, r_wrist);
  add("wrist_2", 4, {0, 0, 0}, {0, 0, ur.d5}, r_wrist);
  add("wrist_3", 5, {0, 0, 0}, {0, 0, ur.d6}, r_wrist);
  for (int i = 0; i < static_cast<int>(model.links.size()); ++i) {
    for (int j = i + 1; j < static_cast<int>(model.links.size()); ++j) {
      if (std::abs(model.links[i].frame - model.links[j].frame) > 1)
        model.checked_pairs.push_back({i, j});
    }
  }
  return model;
}

}  // namespace

UrCollisionModel Ur5CollisionModel() {
  return Model(Ur5Parameters(), 0.13585, 0.1197, 0.075, 0.06, 0.05, 0.045);
}

UrCollisionModel Ur5eCollisionModel() {
  return Model(Ur5eParameters(), 0.138, 0.131, 0.075, 0.065, 0.05, 0.045);
}

UrCollisionModel PrunedUrCollisionModel(const UrParameters& ur) {
  UrCollisionModel model = ur.name == "ur5e" ? Ur5eCollisionModel() : Ur5CollisionModel();
  ComputeAllowedCollisions(ur, &model);
  return model;
}

namespace {

std::vector<Capsule> PosedCapsules(const UrParameters& ur, const UrCollisionModel& model,
                                   const JointVector6& q) {
  // A capsule on frame i moves with joint i: it is fixed in DH frame i.
  const std::array<Eigen::Isometry3d, 7> X = UrFramePoses(ur, q);
  std::vector<Capsule> posed;
  posed.reserve(model.links.size());
  for (const LinkCapsule& link : model.links) {
    const Eigen::Isometry3d& X_BF = X[link.frame];
    posed.push_back({X_BF * link.capsule.a, X_BF * link.capsule.b, link.capsule.radius});
  }
  return posed;
}

}  // namespace

void ComputeAllowedCollisions(const UrParameters& ur, UrCollisionModel* model, int samples,
                              unsigned seed) {
  std::vector<std::pair<int, int>> candidates;
  for (int i = 0; i < static_cast<int>(model->links.size()); ++i) {
    for (int j = i + 1; j < static_cast<int>(model->links.size()); ++j) {
      if (std::abs(model->links[i].frame - model->links[j].frame) > 1) candidates.push_back({i, j});
    }
  }
  std::vector<bool> seen_apart(candidates.size(), false);
  std::mt19937_64 rng(seed);
  for (int s = 0; s < samples; ++s) {
    JointVector6 q;
    for (int j = 0; j < 6; ++j) {
      q[j] = std::uniform_real_distribution<double>(ur.lower[j], ur.upper[j])(rng);
    }
    const std::vector<Capsule> posed = PosedCapsules(ur, *model, q);
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      if (!seen_apart[c] && CapsuleDistance(posed[candidates[c].first],
                                            posed[candidates[c].second]) > model->margin_m) {
        seen_apart[c] = true;
      }
    }
  }
  model->checked_pairs.clear();
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    if (seen_apart[c]) model->checked_pairs.push_back(candidates[c]);
  }
}

bool InSelfCollision(const UrParameters& ur, const UrCollisionModel& model, const JointVector6& q) {
  const std::vector<Capsule> posed = PosedCapsules(ur, model, q);
  for (const auto& [i, j] : model.checked_pairs) {
    if (CapsuleDistance(posed[i], posed[j]) < model.margin_m) return true;
  }
  return false;
}

}  // namespace sqgrasp
