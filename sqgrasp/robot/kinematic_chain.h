#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace sqgrasp {

/// The kind of a moving joint of a KinematicChain.
enum class JointType {
  kRevolute,    ///< rotation about the axis, radians, within [lower, upper]
  kContinuous,  ///< unlimited rotation; reported with the range [−π, π]
  kPrismatic,   ///< translation along the axis, metres, within [lower, upper]
};

/// One moving joint of a chain, in URDF terms; fixed joints between moving
/// ones are folded into X_PJ.
struct ChainJoint {
  std::string name;
  JointType type = JointType::kRevolute;
  /// Pose of the joint frame J (at q = 0) in the parent frame P: the frame of
  /// the link right after the previous moving joint, or the base frame B for
  /// the first joint. Per URDF, the child link frame is J moved by q.
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();
  /// Unit joint axis in J.
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitZ();
  /// Limits, radians or metres.
  double lower = 0.0;
  double upper = 0.0;
};

/// A serial chain from a base link B to a tip link of a URDF robot, with fast
/// forward kinematics. Immutable after construction and safe to share
/// between threads.
///
/// Joints: revolute, continuous and prismatic joints move; fixed joints are
/// folded into the neighbouring transforms; floating and planar joints are
/// refused. A continuous joint has no limits; its range is reported as
/// [−π, π], which covers every orientation once (IK and sampling use it), but
/// the forward kinematics accept any angle.
class KinematicChain {
 public:
  /// The chain from `base_link` to `tip_link` of the URDF text `urdf_xml`;
  /// `source` names the text in error messages (a file name, or e.g.
  /// "<string>").
  /// @throws std::invalid_argument when the text is not well-formed XML or not
  /// a valid URDF, the joints do not form a tree (a link with two parent
  /// joints, or a loop), a link is missing, the tip is not below the base,
  /// the chain has no moving joint, or a joint on it is unsupported
  /// (floating, planar, mimic), has a zero axis, no limits (revolute,
  /// prismatic), or lower > upper.
  static KinematicChain FromUrdf(const std::string& urdf_xml, const std::string& source,
                                 const std::string& base_link, const std::string& tip_link);

  /// FromUrdf() of the file at `path`.
  /// @throws std::invalid_argument also when the file cannot be read.
  static KinematicChain LoadUrdf(const std::string& path, const std::string& base_link,
                                 const std::string& tip_link);

  /// Number of moving joints.
  int dof() const { return static_cast<int>(joints_.size()); }
  const std::vector<ChainJoint>& joints() const { return joints_; }
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  /// Joint limits, radians or metres (continuous joints: ±π).
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  /// Pose of the tip link in the frame of the link right after the last
  /// moving joint (fixed joints after it folded in).
  const Eigen::Isometry3d& tip_offset() const { return X_CT_; }

  /// The base link, then every link after a joint of the chain (those after
  /// fixed joints too), ending with the tip.
  const std::vector<std::string>& link_names() const { return link_names_; }
  /// Index of `link` in link_names(), or −1 when it is not on the chain.
  int LinkIndex(const std::string& link) const;

  /// Pose X_BT of the tip link in the base frame for joint values q.
  /// @throws std::invalid_argument when q.size() != dof().
  Eigen::Isometry3d TipPose(const Eigen::VectorXd& q) const;

  /// The pose X_BL of every link of link_names(), in that order, for joint
  /// values q. `X_BL` is resized when needed; no allocation when it already
  /// has the right size.
  /// @throws std::invalid_argument when q.size() != dof().
  void LinkPoses(const Eigen::VectorXd& q, std::vector<Eigen::Isometry3d>* X_BL) const;

  /// An upper bound, metres, of the distance from ReachCenter() to the tip
  /// origin over all joint values: the lengths of the fixed translations from
  /// the first joint to the tip, plus the largest travel of each prismatic
  /// joint. No pose farther than this from ReachCenter() is reachable.
  double MaxReach() const { return max_reach_; }
  /// The origin of the first moving joint in B, metres; it stays put for
  /// every q when that joint is revolute.
  Eigen::Vector3d ReachCenter() const { return joints_.front().X_PJ.translation(); }

 private:
  // One step of the fast forward kinematics: the frame J' of a joint,
  // re-oriented so that its axis is +z, is at X_prev_J' in the previous
  // joint's moved frame (or B); the motion is RotZ(q) or TransZ(q).
  struct Step {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    bool prismatic = false;
  };
  // A link: the pose X_J'L of its frame in the moved re-oriented frame of
  // joint `joint` (B when −1).
  struct LinkFrame {
    int joint = -1;
    Eigen::Isometry3d X_JL = Eigen::Isometry3d::Identity();
    bool identity = true;
  };

  KinematicChain() = default;
  void CheckSize(const Eigen::VectorXd& q, const char* function) const;

  std::vector<ChainJoint> joints_;
  std::vector<std::string> joint_names_;
  Eigen::VectorXd lower_, upper_;
  Eigen::Isometry3d X_CT_ = Eigen::Isometry3d::Identity();
  std::vector<std::string> link_names_;
  std::vector<Step> steps_;
  Eigen::Isometry3d X_JT_ = Eigen::Isometry3d::Identity();  // tip in the last J'
  std::vector<LinkFrame> links_;
  double max_reach_ = 0.0;
};

}  // namespace sqgrasp
