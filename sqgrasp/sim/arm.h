#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/robot/robot_model.h"
#include "sqgrasp/sim/physics.h"

namespace sqgrasp::sim {

/// Points the arm must keep clear of (the planner's world: the observed
/// points above the table, in W), bucketed on a grid for capsule and box
/// queries.
class ObstaclePoints {
 public:
  ObstaclePoints() = default;
  /// Keeps the points higher than `min_height_m` above the table (z of W),
  /// one per `voxel_m` cube.
  ObstaclePoints(const std::vector<Eigen::Vector3d>& points_W, double min_height_m = 0.005,
                 double voxel_m = 0.01);
  bool empty() const { return points_.empty(); }
  std::size_t size() const { return points_.size(); }
  /// True when a point lies within `margin_m` of the capsule (segment a–b of
  /// `radius`), all in W.
  bool NearCapsule(const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W, double radius,
                   double margin_m) const;
  /// True when a point lies inside the box of half sizes `half` at X_WB_box,
  /// grown by margin_m.
  bool InBox(const Eigen::Isometry3d& X_W_box, const Eigen::Vector3d& half, double margin_m) const;

 private:
  using Key = long long;
  Key KeyOf(int i, int j, int k) const;
  template <typename Visit>
  bool AnyIn(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Visit& visit) const;

  double cell_m_ = 0.04;
  std::vector<Eigen::Vector3d> points_;
  std::unordered_map<Key, std::vector<int>> cells_;
};

/// The geometry of the simulator's hand the arm planner checks (palm and
/// fingers as boxes in G, the PhysicsOptions hand).
struct HandBoxes {
  Eigen::Vector3d palm_center_G = Eigen::Vector3d::Zero();
  Eigen::Vector3d palm_half = Eigen::Vector3d::Zero();
  double finger_depth_m = 0.05;
  double finger_width_m = 0.02;
  double finger_thickness_m = 0.012;
  double tcp_from_fingertip_m = 0.01;
  double max_opening_m = 0.08;
};

/// The hand of `options` as HandBoxes.
HandBoxes HandBoxesOf(const PhysicsOptions& options);

/// An arm in the simulator's world (docs/sim.md "An arm in the loop"): a
/// robot standing on the table's plane beside the workspace, the hand
/// mounted on its tool frame with the Franka hand's TCP offset, a home
/// configuration, and the kinematic planning of an attempt (IK nearest the
/// current configuration, a checked joint-space move, Cartesian lines).
/// Immutable; shared by the worlds of a run.
class SimArm {
 public:
  /// `robot`: a bundled name (ur5, ur5e, panda) or a robot YAML; `X_WB` the
  /// base in W (DefaultBase() when empty).
  /// @throws std::invalid_argument for an unknown robot, a base that is not
  /// a rigid transform or stands below the table, or a robot with no
  /// collision-free home configuration from that base.
  static std::shared_ptr<const SimArm> Load(const std::string& robot,
                                            const std::optional<Eigen::Isometry3d>& X_WB,
                                            const HandBoxes& hand);
  /// The default base: on the table's plane 0.5 m from the workspace's
  /// centre along −x of W, facing +x (identity rotation).
  static Eigen::Isometry3d DefaultBase();

  const std::string& spec() const { return spec_; }
  const RobotModel& robot() const { return robot_; }
  int dof() const { return robot_.dof(); }
  const Eigen::Isometry3d& X_WB() const { return X_WB_; }
  /// The hand's frame G in the robot's tool frame T (Franka hand's offset).
  const Eigen::Isometry3d& X_TG() const { return X_TG_; }
  const Eigen::VectorXd& home() const { return home_; }
  const HandBoxes& hand() const { return hand_; }
  /// The table's plane in B (the arm's links stay above it).
  const std::vector<Plane>& table_B() const { return table_B_; }

  /// X_WG of the hand for joint angles q.
  Eigen::Isometry3d HandPose(const Eigen::VectorXd& q) const;
  /// The IK solution for the hand at X_WG nearest `q_ref` (joints that turn
  /// more than a full turn moved by 2π towards it), free of self- and table
  /// collision; empty when there is none.
  std::optional<Eigen::VectorXd> NearestIk(const Eigen::Isometry3d& X_WG,
                                           const Eigen::VectorXd& q_ref) const;
  /// Every such solution, nearest `q_ref` first (near-copies, closer than
  /// 0.05 rad in every joint, dropped).
  std::vector<Eigen::VectorXd> FreeIk(const Eigen::Isometry3d& X_WG,
                                      const Eigen::VectorXd& q_ref) const;
  /// The arm's moving links (capsules) near an obstacle point (margin m).
  bool LinksHitPoints(const Eigen::VectorXd& q, const ObstaclePoints& points,
                      double margin_m) const;
  /// The hand's palm or fingers (open `opening_m`) on an obstacle point or
  /// within margin_m of the table.
  bool HandHitsPoints(const Eigen::VectorXd& q, double opening_m, const ObstaclePoints& points,
                      double margin_m) const;
  /// The robot's capsules in the frames of the simulator's arm bodies: body
  /// j is the frame after joint j (−1: the fixed base, in B).
  struct BodyCapsule {
    int joint = -1;
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    double radius = 0.0;
    bool plane_checked = false;  ///< RobotModel checks it against the table
  };
  const std::vector<BodyCapsule>& body_capsules() const { return body_capsules_; }
  /// The hand's frame G in the frame after the last joint.
  Eigen::Isometry3d X_JlastG() const {
    return robot_.chain().tip_offset() * robot_.X_tip_tool() * X_TG_;
  }
  /// Self- or table collision (RobotModel's capsule test).
  bool InCollision(const Eigen::VectorXd& q) const { return robot_.InCollision(q, table_B_); }

 private:
  explicit SimArm(RobotModel robot) : robot_(std::move(robot)) {}
  std::string spec_;
  RobotModel robot_;
  Eigen::Isometry3d X_WB_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_TG_ = Eigen::Isometry3d::Identity();
  Eigen::VectorXd home_;
  HandBoxes hand_;
  std::vector<Plane> table_B_;
  std::vector<BodyCapsule> body_capsules_;
};

/// Why an attempt could not be planned (ArmPlan::failure).
enum class ArmPlanFailure {
  kNone,
  kNoIkPregrasp,  ///< no collision-free IK solution for the pre-grasp
  kNoPath,        ///< the joint move to the pre-grasp collides, and so do the detours
  kNoIkApproach,  ///< the approach line leaves the arm's reach or jumps between branches
  kNoIkLift,      ///< the same for the lift
};
const char* ArmPlanFailureName(ArmPlanFailure failure);

/// An attempt planned before anything moves: joint targets per physics
/// step for the move to the pre-grasp, the approach and the lift.
struct ArmPlan {
  ArmPlanFailure failure = ArmPlanFailure::kNone;
  bool detour = false;  ///< the move to the pre-grasp went through a raised waypoint
  std::vector<Eigen::VectorXd> transfer;
  std::vector<Eigen::VectorXd> approach;
  std::vector<Eigen::VectorXd> lift;
};

/// The motion limits of planning: joint speed of the joint-space moves,
/// hand speed along the Cartesian lines, check and IK spacing.
struct ArmMotionOptions {
  double joint_speed_rad_s = 1.0;
  double hand_speed_m_s = 0.1;
  double check_step_rad = 0.02;     ///< joint moves checked at least this densely
  double line_step_m = 0.005;       ///< IK along the Cartesian lines every this much
  double max_line_jump_rad = 0.15;  ///< a larger joint change between line steps: a branch jump
  double link_margin_m = 0.01;      ///< links kept this far from the observed points
  double detour_height_m = 0.35;    ///< the raised waypoint's height above the table (z of W)
  double detour_back_m = 0.1;       ///< the backed-off waypoint's distance along the approach
  std::size_t max_pregrasp_solutions = 4;  ///< IK solutions of the pre-grasp tried
  double timestep_s = 0.002;
};

/// Plans the attempt from q_now: the hand at the pre-grasp X_WP (fingers
/// open `opening_m`), along the approach to X_WG, then lifted by `lift_W`.
ArmPlan PlanArmAttempt(const SimArm& arm, const Eigen::VectorXd& q_now,
                       const Eigen::Isometry3d& X_WP, const Eigen::Isometry3d& X_WG,
                       const Eigen::Vector3d& lift_W, double opening_m,
                       const ObstaclePoints& points, const ArmMotionOptions& options);

/// The hand along the straight line from X_WA to X_WA + d_W (orientation
/// kept) from q_start: IK nearest the previous step's every line_step_m,
/// appended to `targets` one per physics step at the hand speed. False when
/// a step has no collision-free solution, jumps more than
/// max_line_jump_rad (a change of branch) or brings a link near `points`.
bool PlanArmLine(const SimArm& arm, const Eigen::VectorXd& q_start, const Eigen::Isometry3d& X_WA,
                 const Eigen::Vector3d& d_W, const ObstaclePoints& points,
                 const ArmMotionOptions& options, std::vector<Eigen::VectorXd>* targets);

/// The way home after an attempt: up by `retreat_m` along +z of W where the
/// IK allows it, then a straight joint move to home(); per physics step.
std::vector<Eigen::VectorXd> PlanArmReturn(const SimArm& arm, const Eigen::VectorXd& q_now,
                                           double retreat_m, const ArmMotionOptions& options);

/// A straight joint move a → b at the joint speed, one target per step
/// (the last is b).
std::vector<Eigen::VectorXd> JointMove(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                                       const ArmMotionOptions& options);

}  // namespace sqgrasp::sim
