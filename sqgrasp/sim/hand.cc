// The free-floating hand (placing, moving, closing, its contacts) and the
// grasp protocol built on it (VGN): SimWorld::ExecuteGrasp and its outcome
// rules.

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/geometry/pose.h"
#include "sqgrasp/sim/internal/mujoco_pose.h"
#include "sqgrasp/sim/internal/world.h"
#include "sqgrasp/sim/internal/world_layout.h"
#include "sqgrasp/sim/physics.h"

namespace sqgrasp::sim {
namespace {

// Stall: both fingers slower than this for kStallWindow_s (at most kCloseTimeout_s).
constexpr double kStallSpeed_m_s = 2e-3;
constexpr double kStallWindow_s = 0.02;
constexpr double kCloseTimeout_s = 1.0;
// Grasp protocol (VGN): lift 0.1 m, vertically when the approach is more
// than 60° from straight down; held when touching an object and open more
// than 10 % of the maximum.
constexpr double kLift_m = 0.1;
constexpr double kSideGraspAngle_rad = kPi / 3.0;
constexpr double kHeldOpeningShare = 0.1;
// ... and the held object must have risen by this share of the lift.
constexpr double kLiftedShare = 0.5;
// After a move the weld spring catches up for this long; after the lift the
// object must stay held for kHoldCheck_s.
constexpr double kMoveSettle_s = 0.02;
constexpr double kMaxHandLag_m = 0.003;
constexpr double kBlockedMove_s = 0.1;
constexpr double kHoldCheck_s = 0.1;
// After an attempt the other objects settle for at most this long.
constexpr double kAfterGraspSettle_s = 1.0;

// The moves of an attempt at X_WG: the pre-grasp X_WP (`pregrasp_m` back
// along the approach) and the lift.
struct GraspMoves {
  Eigen::Vector3d approach_W;
  Eigen::Isometry3d X_WP;
  Eigen::Vector3d lift_W;
};

GraspMoves PlanMoves(const Eigen::Isometry3d& X_WG, double pregrasp_m) {
  GraspMoves moves;
  moves.approach_W = X_WG.linear().col(2);
  moves.X_WP = X_WG;
  moves.X_WP.translation() -= pregrasp_m * moves.approach_W;
  const double angle_from_down = std::acos(std::clamp(-moves.approach_W.z(), -1.0, 1.0));
  moves.lift_W = angle_from_down > kSideGraspAngle_rad ? Eigen::Vector3d(0.0, 0.0, kLift_m)
                                                       : -kLift_m * moves.approach_W;
  return moves;
}

}  // namespace

const char* GraspResultName(GraspResult result) {
  switch (result) {
    case GraspResult::kSuccess:
      return "success";
    case GraspResult::kCollisionAtPregrasp:
      return "collision_at_pregrasp";
    case GraspResult::kMissed:
      return "missed";
    case GraspResult::kSlipped:
      return "slipped";
  }
  return "unknown";
}

void SimWorld::Impl::SetFingers(double opening_m) {
  for (int side = 0; side < 2; ++side) {
    data->qpos[finger_qpos[side]] = 0.5 * opening_m;
    data->qvel[finger_dof[side]] = 0.0;
    data->ctrl[finger_actuator[side]] = 0.5 * opening_m;
  }
}

void SimWorld::Impl::PlaceHand(const Eigen::Isometry3d& X_WG) {
  internal::SetFreePose(X_WG, data->qpos + hand_qpos);
  std::fill_n(data->qvel + hand_dof, 6, 0.0);
  const std::array<double, 4> q = internal::ToMjQuat(X_WG.linear());
  for (int k = 0; k < 3; ++k) data->mocap_pos[3 * hand_mocap + k] = X_WG.translation()[k];
  for (int k = 0; k < 4; ++k) data->mocap_quat[4 * hand_mocap + k] = q[k];
}

void SimWorld::Impl::ParkHand() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = internal::kHandParking_W;
  PlaceHand(X);
  SetFingers(options.max_opening_m);
}

// The target waits while the hand trails it by kMaxHandLag_m (the weld's
// pull is then about kMaxHandLag_m·k ≈ 100 N): a hand pressing an object
// into the table stalls instead of crushing it. A move blocked for
// kBlockedMove_s ends where the hand is; so does, with stop_at_contact, a
// move once the hand touches anything.
void SimWorld::Impl::MoveHand(const Eigen::Vector3d& p_W, bool stop_at_contact) {
  Eigen::Vector3d target(data->mocap_pos + 3 * hand_mocap);
  const double step_length = options.hand_speed_m_s * dt();
  const int blocked_limit = Steps(kBlockedMove_s);
  int blocked = 0;
  const Eigen::Vector3d direction = (p_W - target).normalized();
  while ((p_W - target).norm() > 1e-12 && blocked < blocked_limit) {
    // Lag: how far the hand trails the target along the move.
    if ((target - HandPosition()).dot(direction) < kMaxHandLag_m) {
      const Eigen::Vector3d remaining = p_W - target;
      target =
          remaining.norm() <= step_length ? p_W : target + step_length * remaining.normalized();
      blocked = 0;
    } else {
      ++blocked;
    }
    for (int k = 0; k < 3; ++k) data->mocap_pos[3 * hand_mocap + k] = target[k];
    Step();
    if (stop_at_contact && CurrentHandContacts().any) {
      blocked = blocked_limit;
      break;
    }
  }
  if (blocked >= blocked_limit) {
    // Stop where the hand is, so that it does not keep pushing.
    const Eigen::Vector3d p = HandPosition();
    for (int k = 0; k < 3; ++k) data->mocap_pos[3 * hand_mocap + k] = p[k];
  }
  for (int step = Steps(kMoveSettle_s); step > 0; --step) Step();
}

void SimWorld::Impl::CloseFingers() {
  for (int side = 0; side < 2; ++side) data->ctrl[finger_actuator[side]] = 0.0;
  const int window = Steps(kStallWindow_s);
  int stalled = 0;
  for (int step = Steps(kCloseTimeout_s); step > 0 && stalled < window; --step) {
    Step();
    const bool still = std::abs(data->qvel[finger_dof[0]]) < kStallSpeed_m_s &&
                       std::abs(data->qvel[finger_dof[1]]) < kStallSpeed_m_s;
    stalled = still ? stalled + 1 : 0;
  }
}

SimWorld::Impl::HandContacts SimWorld::Impl::CurrentHandContacts() const {
  HandContacts result;
  std::vector<std::array<int, 3>> touches(objects.size(), {0, 0, 0});  // left, right, palm
  for (int c = 0; c < data->ncon; ++c) {
    const mjContact& contact = data->contact[c];
    const int b1 = model->geom_bodyid[contact.geom1];
    const int b2 = model->geom_bodyid[contact.geom2];
    const bool hand1 = IsHandBody(b1);
    const bool hand2 = IsHandBody(b2);
    if (hand1 == hand2) continue;
    result.any = true;
    const int hand = hand1 ? b1 : b2;
    const int object = object_of_body[hand1 ? b2 : b1];
    if (object < 0) continue;
    const int slot = hand == finger_body[0] ? 0 : hand == finger_body[1] ? 1 : 2;
    ++touches[object][slot];
  }
  long best = 0;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const std::array<int, 3>& t = touches[i];
    // Both fingers outrank one finger, which outranks the palm alone.
    const long rank = (t[0] > 0 && t[1] > 0 ? 1000000L : 0L) + 1000L * (t[0] + t[1]) + t[2];
    if (rank > best) {
      best = rank;
      result.object = static_cast<int>(i);
    }
  }
  return result;
}

bool SimWorld::Impl::Held(int* object) const {
  const HandContacts contacts = CurrentHandContacts();
  *object = contacts.object;
  return contacts.object >= 0 && Opening() > kHeldOpeningShare * options.max_opening_m;
}

GraspOutcome SimWorld::ExecuteGrasp(const Eigen::Isometry3d& X_WG, double pregrasp_m,
                                    double pre_shape_width_m) {
  if (!IsRigidTransform(X_WG)) {
    throw std::invalid_argument("SimWorld::ExecuteGrasp(): X_WG is not a finite rigid transform.");
  }
  if (!std::isfinite(pregrasp_m) || pregrasp_m < 0.0) {
    throw std::invalid_argument("SimWorld::ExecuteGrasp(): pregrasp_m is " +
                                std::to_string(pregrasp_m) + "; it must be >= 0.");
  }
  if (!std::isfinite(pre_shape_width_m) || pre_shape_width_m < 0.0) {
    throw std::invalid_argument("SimWorld::ExecuteGrasp(): pre_shape_width_m is " +
                                std::to_string(pre_shape_width_m) +
                                "; it must be >= 0 (0: open fully).");
  }
  Impl& w = *impl_;
  const double opening_m = pre_shape_width_m > 0.0 ? std::min(w.options.max_opening_m,
                                                              pre_shape_width_m + kPreShapeMargin_m)
                                                   : w.options.max_opening_m;
  const GraspMoves moves = PlanMoves(X_WG, pregrasp_m);

  // Every attempt ends alike: the opening noted, the hand parked, the rest settled.
  GraspOutcome outcome;
  const auto finish = [&](GraspResult result, int object) {
    outcome.result = result;
    outcome.object = object;
    outcome.opening_m = w.Opening();
    w.ParkHand();
    w.StepUntilRest(kAfterGraspSettle_s);
    w.RemoveFallen();
    mj_forward(w.model, w.data);
    return outcome;
  };

  // Open (or pre-shaped) at the pre-grasp; abort when anything touches the
  // hand there.
  w.SetFingers(opening_m);
  w.PlaceHand(moves.X_WP);
  mj_forward(w.model, w.data);
  const Impl::HandContacts at_pregrasp = w.CurrentHandContacts();
  if (at_pregrasp.any) return finish(GraspResult::kCollisionAtPregrasp, at_pregrasp.object);

  // Approach (to the first contact, or pushing), close until the fingers stall.
  w.MoveHand(X_WG.translation(), w.options.stop_approach_at_contact);
  outcome.approach_shortfall_m =
      std::max(0.0, (X_WG.translation() - w.HandPosition()).dot(moves.approach_W));
  w.CloseFingers();
  int object = -1;
  if (!w.Held(&object)) return finish(GraspResult::kMissed, object);

  // Lift, hold, check: the held object must also have come up with the
  // hand (a lift blocked by a neighbour leaves it touching on the table).
  std::vector<Eigen::Vector3d> before_lift;
  for (int i = 0; i < num_objects(); ++i) before_lift.push_back(ObjectPose(i).translation());
  w.MoveHand(X_WG.translation() + moves.lift_W);
  for (int step = w.Steps(kHoldCheck_s); step > 0; --step) w.Step();
  int held = -1;
  if (!w.Held(&held) || (ObjectPose(held).translation() - before_lift[held]).dot(moves.lift_W) <
                            kLiftedShare * kLift_m * kLift_m) {
    return finish(GraspResult::kSlipped, object);
  }
  w.Remove(held);
  return finish(GraspResult::kSuccess, held);
}

}  // namespace sqgrasp::sim
