#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "sqgrasp/common/angles.h"

namespace sqgrasp {

/// Joint angles of a six-axis arm, radians.
using JointVector6 = Eigen::Matrix<double, 6, 1>;

/// Standard Denavit–Hartenberg parameters of a Universal Robots arm
/// (DESIGN.md §6): a1 = d2 = d3 = a4 = a5 = a6 = 0 and
/// α = (π/2, 0, 0, π/2, −π/2, 0); metres. The base frame B is the DH base
/// frame and the tip is DH frame 6 (the flange).
struct UrParameters {
  std::string name;
  double d1 = 0.0;
  double a2 = 0.0;
  double a3 = 0.0;
  double d4 = 0.0;
  double d5 = 0.0;
  double d6 = 0.0;
  /// Joint limits, radians (UR arms: ±2π on every joint).
  JointVector6 lower = JointVector6::Constant(-2.0 * kPi);
  JointVector6 upper = JointVector6::Constant(2.0 * kPi);

  /// @throws std::invalid_argument for non-finite values, a2 or a3 of zero
  /// length, d4 or d6 zero, or lower > upper.
  void Validate() const;
};

/// UR5 and UR5e from the public DH tables (DESIGN.md §6).
UrParameters Ur5Parameters();
UrParameters Ur5eParameters();

/// The poses X_Bi of DH frames 0–6 in the base frame for joint angles q.
std::array<Eigen::Isometry3d, 7> UrFramePoses(const UrParameters& ur, const JointVector6& q);

/// Pose X_B6 of the flange (DH frame 6) in the base frame for joint angles q.
Eigen::Isometry3d UrForwardKinematics(const UrParameters& ur, const JointVector6& q);

/// Every closed-form solution of X_B6 = FK(q) (Hawkins 2013, "Analytic
/// inverse kinematics for the Universal Robots UR-5/UR-10 arms"; derived in
/// the source): two shoulder angles q1 from the wrist centre's offset d4
/// along the shoulder axis, two wrist angles q5 from the flange's offset
/// along it, q6 from the orientation, and the planar elbow (q2, q3, q4) with
/// its two branches — up to 8. Each angle is reported in (−π, π] when that
/// is inside the joint's limits, else shifted by ±2π into them; solutions
/// outside the limits are dropped. At the wrist singularity (sin q5 = 0)
/// q6 is set to 0 (q4 + q6 is then what is determined).
std::vector<JointVector6> UrInverseKinematics(const UrParameters& ur,
                                              const Eigen::Isometry3d& X_B6);

}  // namespace sqgrasp
