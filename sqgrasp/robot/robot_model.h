#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/robot/capsule.h"
#include "sqgrasp/robot/kinematic_chain.h"
#include "sqgrasp/robot/reach_map.h"

namespace sqgrasp {

/// How a robot's inverse kinematics is solved.
enum class IkSolverKind {
  kUr,     ///< closed form for UR arms from DH parameters (all up to 8 solutions)
  kPanda,  ///< closed form for the Franka Panda for a given q7 (He & Liu 2021), q7 swept
  kKdl,    ///< KDL's Levenberg–Marquardt solver with restarts (any chain)
};

/// One collision capsule, its end points in the frame of chain link `link`
/// (an index into KinematicChain::link_names()).
struct RobotCapsule {
  std::string name;
  int link = 0;
  Capsule capsule;
};

/// An arm described by a robot YAML (docs/robots.md) and its URDF: the
/// base→tip chain with joint limits, a tool frame on the tip, an IK solver,
/// and a capsule model for self-collision and the floor. Built once and
/// shared read-only by threads (every method is const and thread-safe).
///
/// Frames: B the chain's base link, the tip link (the flange), T the tool
/// frame (`tcp_offset` on the tip; the flange when it is the identity). A
/// gripper's TCP offset is applied on top of T, once.
class RobotModel {
 public:
  /// A bundled robot by name (`BundledRobotNames()`: ur5, ur5e, panda) or a
  /// robot YAML file, its `urdf` path relative to the YAML's folder.
  /// @throws std::invalid_argument naming the file, the key and the fix.
  static RobotModel Load(const std::string& name_or_path);
  /// A robot from YAML text; `source` names it in messages, and
  /// `read_urdf(path)` returns the text of the URDF the YAML names.
  static RobotModel FromYaml(const std::string& yaml, const std::string& source,
                             const std::function<std::string(const std::string&)>& read_urdf);
  static std::vector<std::string> BundledRobotNames();
  /// The YAML and URDF text of a bundled robot (for `sqgrasp robot export`
  /// style use and tests). @throws std::invalid_argument for an unknown name.
  static std::pair<std::string, std::string> BundledRobotFiles(const std::string& name);

  const std::string& name() const { return name_; }
  int dof() const { return chain_->dof(); }
  const KinematicChain& chain() const { return *chain_; }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  IkSolverKind ik_solver() const { return solver_; }
  /// Pose of the tool frame T in the tip frame.
  const Eigen::Isometry3d& X_tip_tool() const { return X_tip_tool_; }

  /// X_BT, the tool pose for joint angles q (dof() of them).
  Eigen::Isometry3d ToolPose(const Eigen::VectorXd& q) const;
  /// Solutions of ToolPose(q) = X_BT within the joint limits: every closed-form
  /// solution (the Panda: over the q7 sweep), or the KDL solver's (from
  /// `seed` first when given). Not checked for collision.
  std::vector<Eigen::VectorXd> InverseKinematics(const Eigen::Isometry3d& X_BT,
                                                 const Eigen::VectorXd* seed = nullptr) const;
  /// The first solution of InverseKinematics() that is free of self-collision,
  /// of the floor and of `obstacles` (planes in B the arm's moving links must
  /// stay above, e.g. a table); empty when there is none.
  std::optional<Eigen::VectorXd> CollisionFreeSolution(const Eigen::Isometry3d& X_BT,
                                                       const std::vector<Plane>& obstacles = {},
                                                       const Eigen::VectorXd* seed = nullptr) const;

  /// The capsule model: capsules, the pairs checked against each other (the
  /// rest are allowed to touch: capsules on the same or adjacent moving
  /// bodies, and pairs never apart in 2,000 seeded random configurations)
  /// and the capsules checked against the floor and obstacles (those that
  /// move with a joint and are clear of the floor in some configuration).
  const std::vector<RobotCapsule>& capsules() const { return capsules_; }
  const std::vector<std::pair<int, int>>& checked_pairs() const { return checked_pairs_; }
  const std::vector<int>& plane_checked_capsules() const { return plane_checked_; }
  /// Capsules closer than this count as colliding, metres.
  double collision_margin_m() const { return margin_m_; }
  /// The floor (z = floor_z in B, free side up), when the YAML has one.
  const std::optional<Plane>& floor() const { return floor_; }
  /// True when a checked pair is closer than the margin.
  bool InSelfCollision(const Eigen::VectorXd& q) const;
  /// True when a plane-checked capsule comes within the margin of the floor
  /// or of one of `obstacles` (or below it).
  bool InPlaneCollision(const Eigen::VectorXd& q, const std::vector<Plane>& obstacles) const;
  /// InSelfCollision() or InPlaneCollision(), posing the capsules once.
  bool InCollision(const Eigen::VectorXd& q, const std::vector<Plane>& obstacles) const;

  /// A sphere around B's point `reach_center_B()` outside which no tool
  /// position is reachable: the chain's bound plus the tool offset.
  Eigen::Vector3d reach_center_B() const { return chain_->ReachCenter(); }
  double max_reach_m() const { return max_reach_m_; }

  /// The description a reachability map build needs: the pose test is
  /// CollisionFreeSolution() (with `check_collision`; else any IK solution).
  ReachabilityMap::Arm MapArm(bool check_collision) const;

 private:
  struct Solvers;  // closed-form parameters or the KDL solver
  RobotModel() = default;
  void PosedCapsules(const Eigen::VectorXd& q, std::vector<Capsule>* posed) const;
  bool SelfCollides(const std::vector<Capsule>& posed) const;
  bool PlaneCollides(const std::vector<Capsule>& posed, const std::vector<Plane>& obstacles) const;

  std::string name_;
  std::shared_ptr<const KinematicChain> chain_;
  Eigen::VectorXd lower_, upper_;
  Eigen::Isometry3d X_tip_tool_ = Eigen::Isometry3d::Identity();
  IkSolverKind solver_ = IkSolverKind::kKdl;
  std::shared_ptr<const Solvers> solvers_;
  std::vector<RobotCapsule> capsules_;
  std::vector<std::pair<int, int>> checked_pairs_;
  std::vector<int> plane_checked_;
  double margin_m_ = 0.01;
  std::optional<Plane> floor_;
  double max_reach_m_ = 0.0;
};

}  // namespace sqgrasp
