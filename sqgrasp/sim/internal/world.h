#pragma once

// Not installed: the state of a SimWorld (its MuJoCo model and data and the
// ids of its parts), shared by the files that implement it: physics.cc (the
// world, stepping and removal), hand.cc (the hand and the grasp protocol)
// and scene_generation.cc (drawing and placing a round's objects).

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <vector>

#include "sqgrasp/sim/arm.h"
#include "sqgrasp/sim/object_set.h"
#include "sqgrasp/sim/physics.h"

namespace sqgrasp::sim {
namespace internal {

/// MuJoCo found bad accelerations and reset its state: the world is lost.
/// SimWorld::Generate draws such a scene again.
class SimulationUnstable : public std::runtime_error {
 public:
  SimulationUnstable()
      : std::runtime_error(
            "SimWorld: the simulation became unstable (MuJoCo reported bad accelerations and "
            "reset its state); a smaller timestep_s may avoid it.") {}
};

/// @throws std::invalid_argument naming object `index` unless it has a
/// positive mass and at least one convex part, each of at least 4 finite
/// vertices.
void CheckObject(const ObjectType& type, int index);

}  // namespace internal

struct SimWorld::Impl {
  /// Model and data indices of object i.
  struct ObjectIds {
    int body = -1;
    int qpos = -1;
    int dof = -1;
  };
  /// The hand's contacts in the current contact list. `object` is the object
  /// touched by the most finger contacts (both fingers first), or by the
  /// palm; -1 when the hand touches no object.
  struct HandContacts {
    bool any = false;
    int object = -1;
  };

  PhysicsOptions options;
  std::vector<ObjectType> objects;
  mjModel* model = nullptr;
  mjData* data = nullptr;

  std::vector<ObjectIds> ids;
  std::vector<char> removed;
  std::vector<char> parked;  // removed, or not yet dropped (pile)
  std::vector<int> object_of_body;
  std::vector<int> wall_geoms;
  int hand_body = -1;
  int finger_body[2] = {-1, -1};
  int hand_qpos = -1;
  int hand_dof = -1;
  int hand_mocap = -1;
  int finger_qpos[2] = {-1, -1};
  int finger_dof[2] = {-1, -1};
  int finger_actuator[2] = {-1, -1};
  // The arm (null without one): its joints' qpos and dof addresses, servos,
  // which geoms are its capsules, and the planner's world.
  std::shared_ptr<const SimArm> arm;
  std::vector<int> arm_qpos, arm_dof, arm_actuator;
  std::vector<char> arm_geom;
  int table_geom = -1;
  ObstaclePoints observed;
  // Each geom's collision bits as compiled (SetCollisions restores them).
  std::vector<int> geom_contype, geom_conaffinity;

  // The world (physics.cc).

  /// Compiles the world (internal::WorldMjcf) with the objects at X_WO, the
  /// hand parked half open.
  /// @throws std::runtime_error when MuJoCo fails.
  Impl(std::vector<ObjectType> objects_in, const std::vector<Eigen::Isometry3d>& X_WO,
       const PhysicsOptions& options_in, bool walls);
  ~Impl();
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  double dt() const { return model->opt.timestep; }
  /// Whole steps in `seconds`, at least one.
  int Steps(double seconds) const {
    return std::max(1, static_cast<int>(std::ceil(seconds / dt())));
  }
  void SetCollisions(int body, bool on);
  /// Object i out of the scene (no collisions, pinned at its ParkingSpot),
  /// and back at X_WO.
  void Park(int i);
  void Unpark(int i, const Eigen::Isometry3d& X_WO);
  /// One mj_step, the parked objects pinned again.
  /// @throws internal::SimulationUnstable when MuJoCo reset its state.
  void Step();
  bool AtRest() const;
  /// Steps until at rest for kRestWindow_s or max_seconds; simulated seconds.
  double StepUntilRest(double max_seconds);
  /// Removes the objects whose origin left the workspace or the table.
  void RemoveFallen();
  void Remove(int i);

  // The scenes (scene_generation.cc).

  /// Drops every (parked) object one by one into the pile's box, each until
  /// at rest or kDropTimeout_s, drawing poses from `rng`.
  void DropPile(std::mt19937_64* rng);
  /// Takes the pile's walls out of the collisions.
  void RemoveWalls();

  // The hand (hand.cc).

  /// Fingers: opening (pad distance) now and as the servo target, m.
  void SetFingers(double opening_m);
  double Opening() const { return data->qpos[finger_qpos[0]] + data->qpos[finger_qpos[1]]; }
  /// Teleports the hand (and its target) to X_WG, no velocity.
  void PlaceHand(const Eigen::Isometry3d& X_WG);
  void ParkHand();
  Eigen::Vector3d HandPosition() const {
    return arm ? Eigen::Vector3d(data->xpos + 3 * hand_body)
               : Eigen::Vector3d(data->qpos + hand_qpos);
  }
  /// Moves the hand's target in a straight line to p_W at hand_speed_m_s
  /// (stopping once the hand touches anything if stop_at_contact).
  void MoveHand(const Eigen::Vector3d& p_W, bool stop_at_contact = false);
  /// Closes the fingers until both stall (at most kCloseTimeout_s).
  void CloseFingers();
  bool IsHandBody(int body) const {
    return body == hand_body || body == finger_body[0] || body == finger_body[1];
  }
  HandContacts CurrentHandContacts() const;

  // The arm (hand.cc).

  Eigen::VectorXd ArmQ() const;
  /// Teleports the arm to q at rest, its servos holding it (construction).
  void SetArm(const Eigen::VectorXd& q);
  /// Servo targets q (and feed-forward of the joint speed qd).
  void CommandArm(const Eigen::VectorXd& q, const Eigen::VectorXd& qd);
  enum class Track { kDone, kHandContact, kArmContact };
  /// Steps through `targets` (one per step); stops at the first contact of
  /// an arm link with an object or the table if `stop_at_arm_contact` (the
  /// touched object or -1 in *touched), or of the hand with anything if
  /// `stop_at_hand_contact`, holding where the arm is.
  Track TrackArm(const std::vector<Eigen::VectorXd>& targets, bool stop_at_hand_contact,
                 bool stop_at_arm_contact, int* touched = nullptr);
  /// An arm capsule touching an object (its index) or the table (-1); -2: none.
  int ArmContact() const;
  /// Opens the hand, retreats and drives the arm home.
  void ReturnArmHome();
  GraspOutcome ExecuteWithArm(const Eigen::Isometry3d& X_WG, double pregrasp_m, double opening_m);

  /// Held: touching an object with the fingers open over 10 % of the
  /// maximum; `object` is the one touched (HandContacts::object).
  bool Held(int* object) const;
};

}  // namespace sqgrasp::sim
