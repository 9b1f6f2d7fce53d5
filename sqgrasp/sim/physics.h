#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sqgrasp/sim/object_set.h"

namespace sqgrasp::sim {

class SimArm;  // sim/arm.h

/// Physics settings (MuJoCo 2.2.2). The hand defaults are the Franka hand's,
/// as in the grasp module's "franka" GripperPreset (docs/grasps.md).
struct PhysicsOptions {
  double timestep_s = 0.002;
  int solver_iterations = 50;
  /// Friction coefficients of every geom (MuJoCo takes the larger of the two
  /// in a contact): sliding (unitless), torsional and rolling (m). Contacts
  /// have condim 6 (sliding, torsional and rolling friction) when
  /// rolling_friction > 0, else condim 4.
  double sliding_friction = 1.0;
  double torsional_friction = 0.01;
  double rolling_friction = 0.0001;
  /// Finger force limit per finger, N (Franka hand: 70 N continuous).
  double finger_force_n = 70.0;
  /// Hand dimensions (the Franka hand's, DESIGN.md §7), m: the pads at
  /// y = ±opening/2 of G, the fingertips tcp_from_fingertip_m ahead of the TCP
  /// along +z, each finger finger_depth_m long back to the palm, a box of
  /// palm_size_m (x, y, z) behind the fingers.
  double max_opening_m = 0.08;
  double finger_depth_m = 0.05;
  double finger_width_m = 0.02;
  double finger_thickness_m = 0.012;
  double tcp_from_fingertip_m = 0.01;
  Eigen::Vector3d palm_size_m{0.063, 0.204, 0.063};
  /// Hand moves: linear speed, m/s.
  double hand_speed_m_s = 0.1;
  /// The approach from the pre-grasp stops at the hand's first contact with
  /// anything, and the fingers close there (VGN's rule). False: the hand
  /// pushes on until blocked (a stiffer protocol that favours grasps whose
  /// fingers brush a neighbour).
  bool stop_approach_at_contact = true;
  /// The arm carrying the hand (docs/sim.md "An arm in the loop"); null: the
  /// free-floating hand.
  std::shared_ptr<const SimArm> arm;

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Scene layouts (VGN/GIGA).
enum class Scenario {
  /// Upright (O's z up, the lowest collision vertex on the table), random
  /// yaw, xy such that the footprint (the oriented xy box of the collision
  /// parts) lies in the workspace at least 4 mm from every other; an object
  /// that finds no free place in 200 tries is left out (fewer objects).
  kPacked,
  /// Dropped one by one with a uniformly random orientation from 0.2 m (or
  /// higher, above the pile) at xy in the middle third of the workspace into
  /// a 0.24 m box, each until at rest or 1 s; the box is then removed.
  kPile,
};

/// The range of the scale factors drawn per object (GIGA): packed 0.7–0.9,
/// pile 0.8–1.0.
struct ScaleRange {
  double min = 0.0;
  double max = 0.0;
};
ScaleRange ScenarioScales(Scenario scenario);

/// The object types whose NarrowestFootprintWidth (standing upright), at
/// the scenario's largest scale, is at most `max_width_m` (a hand's maximum
/// opening), so that every instance drawn fits the hand standing up (GIGA's
/// object sets are chosen to fit the gripper). One criterion for both
/// scenarios: an object lying flat in a pile may still be too wide (a sugar
/// box on its face), which is the hand's limit, not the set's. The names of
/// the others go to `excluded` if given.
/// @throws std::invalid_argument unless max_width_m is finite and positive.
std::vector<ObjectType> ObjectsThatFit(const std::vector<ObjectType>& set, Scenario scenario,
                                       double max_width_m,
                                       std::vector<std::string>* excluded = nullptr);

/// Why a grasp attempt ended.
enum class GraspResult {
  kSuccess,              ///< an object is held after the lift, opening > 10 % of the maximum
  kCollisionAtPregrasp,  ///< the hand touched something at the pre-grasp (attempt aborted)
  kMissed,               ///< closed on nothing (opening ≤ 10 % or no contact)
  kSlipped,              ///< held at closing, lost during the lift
  /// With an arm: no collision-free IK or path was found; nothing moved.
  kUnreachable,
  /// With an arm: an arm link touched an object or the table while moving
  /// (the attempt stops there).
  kArmCollision,
};
/// Every GraspResult, in declaration order.
inline constexpr GraspResult kAllGraspResults[] = {
    GraspResult::kSuccess, GraspResult::kCollisionAtPregrasp, GraspResult::kMissed,
    GraspResult::kSlipped, GraspResult::kUnreachable,         GraspResult::kArmCollision};
const char* GraspResultName(GraspResult result);  // "success", "collision_at_pregrasp", ...

struct GraspOutcome {
  GraspResult result = GraspResult::kMissed;
  int object = -1;  ///< the held object's index (success) or the one touched
  /// Pad distance at the end: after the lift (kSuccess, kSlipped), after
  /// closing (kMissed), fully open or pre-shaped (kCollisionAtPregrasp). Metres.
  double opening_m = 0.0;
  /// How far short of X_WG's position the approach ended (at the first
  /// contact, or blocked), metres; 0 when it got there or was aborted at the
  /// pre-grasp.
  double approach_shortfall_m = 0.0;
  /// With an arm: why it was kUnreachable (ArmPlanFailureName(): e.g.
  /// "no_ik_pregrasp"), empty otherwise; and whether the move to the
  /// pre-grasp needed the raised detour.
  std::string unreachable_reason;
  bool detour = false;
};

/// A round's world: a table whose top is the plane z = 0 of the world frame
/// W (a MuJoCo plane), a 0.3 m × 0.3 m workspace centred on the origin, the
/// round's objects as free bodies (one mesh geom per convex part, mass
/// shared by volume), and a free-floating parallel-jaw hand (gripper frame G
/// of DESIGN.md §2: origin at the TCP between the pads, +z the approach, ±y
/// the closing direction): a gravity-compensated free body welded to a
/// kinematic (mocap) target, so that it pushes objects with a stiff but
/// bounded spring, its fingers on slide joints closed by position servos
/// saturating at finger_force_n. Removed objects are parked far away without
/// collisions. The MJCF is generated and compiled in memory. Not copyable;
/// one per thread. Every simulating member throws std::runtime_error should
/// MuJoCo fail to compile the scene or the simulation become unstable.
class SimWorld {
 public:
  /// Generates a round: `count` objects drawn from `set` (with replacement,
  /// by `seed`), scaled as in GIGA (packed 0.7–0.9, pile 0.8–1.0), placed
  /// per `scenario` and settled. Deterministic for a seed; a scene that
  /// makes MuJoCo unstable (rare, in piles) is drawn again from a seed
  /// derived from `seed` (at most 3 draws).
  /// @throws std::invalid_argument for bad options, an empty set or a
  /// negative count.
  static std::unique_ptr<SimWorld> Generate(Scenario scenario, const std::vector<ObjectType>& set,
                                            int count, std::uint64_t seed,
                                            const PhysicsOptions& options);
  /// A world with the given objects at the given poses X_WO (tests), not
  /// settled.
  /// @throws std::invalid_argument for bad options, a pose count that is
  /// not the object count, a pose that is not rigid, or an object without
  /// positive mass or a convex part of at least 4 vertices.
  static std::unique_ptr<SimWorld> Create(const std::vector<ObjectType>& objects,
                                          const std::vector<Eigen::Isometry3d>& X_WO,
                                          const PhysicsOptions& options);
  ~SimWorld();

  /// Objects of the round, removed ones included (indices stay valid).
  int num_objects() const;
  /// The (scaled) type of object i. @throws std::out_of_range for a bad index.
  const ObjectType& object(int i) const;
  /// X_WO of object i now (far away once removed).
  Eigen::Isometry3d ObjectPose(int i) const;
  /// Removed objects (grasped, or fallen off the table) are out of the scene.
  bool removed(int i) const;
  /// Objects still on the table inside the workspace (not removed).
  std::vector<int> RemainingObjects() const;
  /// Steps until every object is at rest (speeds below 1 mm/s, 0.01 rad/s,
  /// for 0.1 s) or `max_seconds` of simulated time pass; then removes the
  /// objects whose origin left the workspace (|x| or |y| over 0.15 m) or fell
  /// below the table. Returns the simulated time taken.
  /// @throws std::invalid_argument for a negative or non-finite duration.
  double Settle(double max_seconds = 2.0);
  /// Steps the physics for `seconds` of simulated time as it is (no rest
  /// test, nothing removed).
  /// @throws std::invalid_argument for a negative or non-finite duration.
  void Advance(double seconds);
  /// Moves object i out of the scene (parked far away, no collisions).
  /// @throws std::out_of_range for a bad index.
  void RemoveObject(int i);

  /// Executes a grasp per VGN: the hand is placed, open to the maximum, at
  /// the pre-grasp (`pregrasp_m` back along the approach; abort when any
  /// hand geom touches anything there), moves in a straight line to X_WG at
  /// hand_speed_m_s (stopping at the first contact with anything if
  /// stop_approach_at_contact, else pushing objects until blocked by
  /// something it cannot push, e.g. an object on the table), closes until the
  /// fingers stall (at most 1 s), and lifts 0.1 m (vertically when the
  /// approach is more than 60° from straight down, else back along the
  /// approach), then holds 0.1 s. Held: the hand touches an object (the one
  /// both fingers touch first, then the most finger contacts) and the
  /// opening is over 10 % of the maximum. Not held after closing: kMissed
  /// (no lift). Held after the lift, and that object rose by at least half
  /// the lift: kSuccess, and the object is removed; otherwise kSlipped. The
  /// hand is then parked out of the scene and the other objects settle (at
  /// most 1 s; objects pushed out of the workspace are removed).
  ///
  /// With an arm (PhysicsOptions::arm) the hand is never placed: the attempt
  /// is planned first from the arm's configuration (home after every
  /// attempt) — IK for the pre-grasp nearest it, a straight joint move
  /// checked against the arm's capsules, the table and the observed points
  /// (SetObservedPoints), else one through the hand raised to 0.35 m, and the
  /// approach and the lift as Cartesian lines through IK — and kUnreachable
  /// when any part fails. Then the position-controlled joints execute it;
  /// the hand touching anything before the pre-grasp is
  /// kCollisionAtPregrasp, an arm link touching an object or the table is
  /// kArmCollision. Afterwards the hand opens, retreats 0.1 m up and the arm
  /// goes home.
  ///
  /// `pre_shape_width_m` > 0 pre-shapes the hand: it opens to
  /// min(max_opening_m, pre_shape_width_m + kPreShapeMargin_m) instead of
  /// fully, at the pre-grasp and through the approach (a planner that knows
  /// the object's width keeps the fingers off its neighbours); 0 opens fully.
  /// @throws std::invalid_argument unless X_WG is a finite rigid transform,
  /// pregrasp_m >= 0 and pre_shape_width_m is finite and >= 0.
  GraspOutcome ExecuteGrasp(const Eigen::Isometry3d& X_WG, double pregrasp_m = 0.05,
                            double pre_shape_width_m = 0.0);
  /// What a pre-shaped hand opens beyond the width asked for (5 mm a side), m.
  static constexpr double kPreShapeMargin_m = 0.01;

  /// With an arm: the planner's world its motions are checked against (the
  /// observed points, W), replaced by each call; ignored without an arm.
  void SetObservedPoints(const std::vector<Eigen::Vector3d>& points_W);
  /// X_WG of the hand now (MuJoCo's pose of the hand's body).
  Eigen::Isometry3d HandPose() const;
  /// With an arm: its joint angles now (empty without one).
  Eigen::VectorXd ArmConfiguration() const;

  /// Simulated seconds so far.
  double time_s() const;

 private:
  struct Impl;
  explicit SimWorld(std::unique_ptr<Impl> impl);
  static std::unique_ptr<SimWorld> GenerateOnce(Scenario scenario,
                                                const std::vector<ObjectType>& set, int count,
                                                std::uint64_t seed, const PhysicsOptions& options);
  std::unique_ptr<Impl> impl_;
};

}  // namespace sqgrasp::sim
