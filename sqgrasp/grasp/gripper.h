#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

namespace sqgrasp {

/// A parallel-jaw gripper (DESIGN.md §2, §5), all lengths in metres, in the
/// gripper frame G: origin at the tool centre point (TCP) midway between the
/// finger pads, +z the approach direction, ±y the closing direction,
/// x = y × z. The fingertips are at z = tcp_from_fingertip_m, each finger
/// reaches finger_depth_m back from its tip to the palm, and the palm is a box
/// of palm_size_m (x, y, z) behind the fingers.
struct GripperSpec {
  std::string name;
  /// Largest and smallest distance between the finger pads.
  double max_opening_m = 0.08;
  double min_opening_m = 0.0;
  /// Length of a finger along z, fingertip to palm.
  double finger_depth_m = 0.05;
  /// Finger extent along x (across the pad).
  double finger_width_m = 0.02;
  /// Finger extent along y (behind the pad).
  double finger_thickness_m = 0.01;
  /// Palm box extent along x, y and z (z: from the finger roots back).
  Eigen::Vector3d palm_size_m{0.063, 0.204, 0.058};
  /// How far the TCP lies behind the fingertips, along −z.
  double tcp_from_fingertip_m = 0.005;
  /// Pose of the TCP frame G in the robot's flange frame F (the gripper's
  /// TCP offset; DESIGN.md §2: composed once with the robot's flange).
  Eigen::Isometry3d X_FG = Eigen::Isometry3d::Identity();

  /// @throws std::invalid_argument naming the first bad field, its value and
  /// the rule (every length finite and positive, min < max opening, the TCP
  /// between the fingertips and the palm, X_FG a finite rigid transform).
  void Validate() const;
};

/// Names of the built-in grippers: "franka", "robotiq-2f85", "pr2".
std::vector<std::string> GripperPresetNames();

/// A built-in gripper. Dimensions from the makers' public data sheets,
/// rounded to millimetres (docs/grasps.md lists them and their sources).
/// @throws std::invalid_argument for an unknown name, listing the known ones.
GripperSpec GripperPreset(const std::string& name);

/// Parses a gripper description (YAML, keys as in GripperSpec; see
/// docs/grasps.md). `source` names the text in messages (a file name).
/// @throws std::invalid_argument for malformed YAML, an unknown or missing
/// key, a value of the wrong kind, or a spec that fails Validate().
GripperSpec ParseGripperYaml(const std::string& text, const std::string& source);

/// A preset name, or else a path to a YAML description.
/// @throws std::invalid_argument for an unknown name that is not a readable
/// file, or a bad file.
GripperSpec LoadGripper(const std::string& name_or_path);

/// One rigid body of the gripper as a box: its centre and axes in G, and its
/// half extents.
struct GripperBox {
  Eigen::Vector3d center_G = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();
};

/// Indices into GripperBodies().
enum GripperBody { kLeftFinger = 0, kRightFinger = 1, kPalm = 2 };

/// The gripper's bodies, axis-aligned in G, with the fingers opened to
/// `opening_m` (pads at y = ±opening_m/2) and every body stretched back along
/// −z by `sweep_back_m`: the volume a body sweeps when the gripper moves
/// straight along its approach from sweep_back_m behind the pose to the pose.
std::array<GripperBox, 3> GripperBodies(const GripperSpec& gripper, double opening_m,
                                        double sweep_back_m = 0.0);

}  // namespace sqgrasp
