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
#include "sqgrasp/sim/arm.h"
#include "sqgrasp/sim/internal/grasp_moves.h"
#include "sqgrasp/sim/internal/mjcf.h"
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
// Held when touching an object and open more than 10 % of the maximum.
constexpr double kHeldOpeningShare = 0.1;
using internal::GraspMoves;
using internal::kLift_m;
using internal::PlanMoves;

// ... and the held object must have risen by this share of the lift.
constexpr double kLiftedShare = 0.5;
// After a move the weld spring catches up for this long; after the lift the
// object must stay held for kHoldCheck_s.
constexpr double kMoveSettle_s = 0.02;
constexpr double kMaxHandLag_m = 0.003;
constexpr double kBlockedMove_s = 0.1;
constexpr double kHoldCheck_s = 0.1;
// With an arm: after an attempt the hand opens for this long, then
// retreats this far up before the arm goes home.
constexpr double kOpenBeforeRetreat_s = 0.2;
constexpr double kRetreat_m = 0.1;
// After an attempt the other objects settle for at most this long.
constexpr double kAfterGraspSettle_s = 1.0;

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
    case GraspResult::kUnreachable:
      return "unreachable";
    case GraspResult::kArmCollision:
      return "arm_collision";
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

// ---------------------------------------------------------------------------
// The arm

Eigen::VectorXd SimWorld::Impl::ArmQ() const {
  Eigen::VectorXd q(arm->dof());
  for (int j = 0; j < arm->dof(); ++j) q[j] = data->qpos[arm_qpos[j]];
  return q;
}

void SimWorld::Impl::SetArm(const Eigen::VectorXd& q) {
  for (int j = 0; j < arm->dof(); ++j) {
    data->qpos[arm_qpos[j]] = q[j];
    data->qvel[arm_dof[j]] = 0.0;
  }
  CommandArm(q, Eigen::VectorXd::Zero(arm->dof()));
}

// The servo: τ = kp·(ctrl − q) − b·q̇ with the joint's damping b; the target
// shifted by b·q̇*/kp makes it τ = kp·(q* − q) + b·(q̇* − q̇), so the arm
// tracks a moving target without lag.
void SimWorld::Impl::CommandArm(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  for (int j = 0; j < arm->dof(); ++j) {
    const double b = model->dof_damping[arm_dof[j]];
    data->ctrl[arm_actuator[j]] = q[j] + b * qd[j] / internal::kArmKp_n_m_rad;
  }
}

int SimWorld::Impl::ArmContact() const {
  for (int c = 0; c < data->ncon; ++c) {
    const mjContact& contact = data->contact[c];
    const bool arm1 = arm_geom[contact.geom1] != 0;
    const bool arm2 = arm_geom[contact.geom2] != 0;
    if (arm1 == arm2) continue;
    const int other = arm1 ? contact.geom2 : contact.geom1;
    if (other == table_geom) return -1;
    const int object = object_of_body[model->geom_bodyid[other]];
    if (object >= 0) return object;
  }
  return -2;
}

SimWorld::Impl::Track SimWorld::Impl::TrackArm(const std::vector<Eigen::VectorXd>& targets,
                                               bool stop_at_hand_contact, bool stop_at_arm_contact,
                                               int* touched) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(arm->dof());
  const auto hold = [&]() { CommandArm(ArmQ(), zero); };
  for (std::size_t k = 0; k < targets.size(); ++k) {
    const Eigen::VectorXd& next = k + 1 < targets.size() ? targets[k + 1] : targets[k];
    CommandArm(targets[k], (next - targets[k]) / dt());
    Step();
    if (stop_at_arm_contact) {
      const int contact = ArmContact();
      if (contact >= -1) {
        if (touched != nullptr) *touched = contact;
        hold();
        return Track::kArmContact;
      }
    }
    if (stop_at_hand_contact) {
      const HandContacts contacts = CurrentHandContacts();
      if (contacts.any) {
        if (touched != nullptr) *touched = contacts.object;
        hold();
        for (int step = Steps(kMoveSettle_s); step > 0; --step) Step();
        return Track::kHandContact;
      }
    }
  }
  if (!targets.empty()) CommandArm(targets.back(), zero);
  for (int step = Steps(kMoveSettle_s); step > 0; --step) Step();
  return Track::kDone;
}

namespace {

ArmMotionOptions ArmMotion(const PhysicsOptions& options) {
  ArmMotionOptions motion;
  motion.hand_speed_m_s = options.hand_speed_m_s;
  motion.timestep_s = options.timestep_s;
  return motion;
}

}  // namespace

void SimWorld::Impl::ReturnArmHome() {
  for (int side = 0; side < 2; ++side)
    data->ctrl[finger_actuator[side]] = 0.5 * options.max_opening_m;
  for (int step = Steps(kOpenBeforeRetreat_s); step > 0; --step) Step();
  TrackArm(PlanArmReturn(*arm, ArmQ(), kRetreat_m, ArmMotion(options)), false, false);
}

GraspOutcome SimWorld::Impl::ExecuteWithArm(const Eigen::Isometry3d& X_WG, double pregrasp_m,
                                            double opening_m) {
  const GraspMoves moves = PlanMoves(X_WG, pregrasp_m);
  const ArmMotionOptions motion = ArmMotion(options);
  GraspOutcome outcome;
  const auto finish = [&](GraspResult result, int object, bool moved) {
    outcome.result = result;
    outcome.object = object;
    outcome.opening_m = Opening();
    if (moved) ReturnArmHome();
    StepUntilRest(kAfterGraspSettle_s);
    RemoveFallen();
    mj_forward(model, data);
    return outcome;
  };
  const ArmPlan plan =
      PlanArmAttempt(*arm, ArmQ(), moves.X_WP, X_WG, moves.lift_W, opening_m, observed, motion);
  if (plan.failure != ArmPlanFailure::kNone) {
    outcome.unreachable_reason = ArmPlanFailureName(plan.failure);
    return finish(GraspResult::kUnreachable, -1, false);
  }
  outcome.detour = plan.detour;

  // To the pre-grasp, open: anything the hand touches on the way aborts.
  SetFingers(opening_m);
  int touched = -1;
  Track track = TrackArm(plan.transfer, true, true, &touched);
  if (track == Track::kArmContact) return finish(GraspResult::kArmCollision, touched, true);
  if (track == Track::kHandContact) return finish(GraspResult::kCollisionAtPregrasp, touched, true);

  // The approach (to the first contact if stop_approach_at_contact).
  track = TrackArm(plan.approach, options.stop_approach_at_contact, true, &touched);
  if (track == Track::kArmContact) return finish(GraspResult::kArmCollision, touched, true);
  const bool stopped_short = track == Track::kHandContact;
  outcome.approach_shortfall_m =
      std::max(0.0, (X_WG.translation() - HandPosition()).dot(moves.approach_W));
  CloseFingers();
  int object = -1;
  if (!Held(&object)) return finish(GraspResult::kMissed, object, true);

  // The lift: from where the approach stopped short at a contact (planned
  // again there), else the planned one.
  std::vector<Eigen::VectorXd> lift;
  const Eigen::Isometry3d X_WH = arm->HandPose(ArmQ());
  if (!stopped_short) {
    lift = plan.lift;
  } else if (!PlanArmLine(*arm, ArmQ(), X_WH, moves.lift_W, ObstaclePoints(), motion, &lift)) {
    // (Rare: the line from here leaves the reach.) The planned lift, moved
    // in joint space to start where the arm is.
    const Eigen::VectorXd offset =
        ArmQ() - (plan.approach.empty() ? plan.transfer.back() : plan.approach.back());
    lift = plan.lift;
    for (Eigen::VectorXd& q : lift) q += offset;
  }
  std::vector<Eigen::Vector3d> before_lift;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    before_lift.push_back(Eigen::Vector3d(data->qpos + ids[i].qpos));
  }
  track = TrackArm(lift, false, true, &touched);
  if (track == Track::kArmContact) return finish(GraspResult::kArmCollision, touched, true);
  for (int step = Steps(kHoldCheck_s); step > 0; --step) Step();
  int held = -1;
  if (!Held(&held) ||
      (Eigen::Vector3d(data->qpos + ids[held].qpos) - before_lift[held]).dot(moves.lift_W) <
          kLiftedShare * kLift_m * kLift_m) {
    return finish(GraspResult::kSlipped, object, true);
  }
  Remove(held);
  return finish(GraspResult::kSuccess, held, true);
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
  if (w.arm) return w.ExecuteWithArm(X_WG, pregrasp_m, opening_m);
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
