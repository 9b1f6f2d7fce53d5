#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

namespace sqgrasp {

/// Joint angles of a seven-axis arm, radians.
using JointVector7 = Eigen::Matrix<double, 7, 1>;

/// Modified (Craig) Denavit–Hartenberg parameters of a Franka Emika Panda
/// (DESIGN.md §6); metres. Joint i's link is
/// T_{i−1,i} = RotX(α(i−1)) TransX(a(i−1)) RotZ(q_i) TransZ(d_i) with
/// α = (0, −π/2, π/2, π/2, −π/2, π/2, π/2); the fields are the non-zero a and
/// d (a3 and a4 are a(3), a(4): the offsets in joint 4's and joint 5's rows).
/// The flange F is TransZ(d_flange) after frame 7. The base frame B is DH
/// frame 0.
struct PandaParameters {
  std::string name;
  double d1 = 0.0;
  double d3 = 0.0;
  double a3 = 0.0;
  double a4 = 0.0;
  double d5 = 0.0;
  double a6 = 0.0;
  double d_flange = 0.0;
  /// Joint limits, radians.
  JointVector7 lower = JointVector7::Zero();
  JointVector7 upper = JointVector7::Zero();

  /// Checks what PandaInverseKinematics() relies on.
  /// @throws std::invalid_argument for non-finite values, lower > upper, a
  /// zero-length elbow link (hypot(a3, d3) or hypot(a4, d5)), d5 not above
  /// hypot(a3, d3), or a q4 range in which a4 + a3 cos q4 + d3 sin q4
  /// (the shoulder–wrist distance across joint 5's axis) vanishes.
  void Validate() const;
};

/// The Panda from the public DH table and joint limits (DESIGN.md §6).
PandaParameters PandaDefaultParameters();

/// The poses X_Bi of DH frames 0–7 (index 0–7) and of the flange F (index 8)
/// in the base frame for joint angles q.
std::array<Eigen::Isometry3d, 9> PandaFramePoses(const PandaParameters& panda,
                                                 const JointVector7& q);

/// Pose X_BF of the flange in the base frame for joint angles q.
Eigen::Isometry3d PandaForwardKinematics(const PandaParameters& panda, const JointVector7& q);

/// Every closed-form solution q of X_BF = FK(q) with q[6] = q7, after He &
/// Liu 2021 ("Analytical Inverse Kinematics for Franka Emika Panda – a
/// Geometrical Solver for 7-DOF Manipulators with Unconventional Design",
/// ICCMA 2021), derived in the source: with q7 fixed, frame 6 is known; the
/// shoulder–wrist distance gives q4 (up to 2 in the Panda's limits, near
/// full extension), the wrist geometry q6 (up to 2), the spherical shoulder
/// (q1, q2, q3) has 2 branches and q5 follows: up to 8 solutions. Each angle
/// is reported in the one representative (mod 2π) nearest the middle of its
/// limits; solutions outside the limits are dropped. Empty when q7 is outside
/// its limits or not finite, X_BF is not finite, or the pose is out of reach.
/// At the shoulder singularity (sin q2 = 0, only q1 ± q3 determined) q2 is
/// set to 0 or π and q1 and q3 share the determined sum (or difference)
/// evenly; see the source for the other (double-root) degeneracies.
/// `panda` must pass Validate(). No allocation but the returned vector.
std::vector<JointVector7> PandaInverseKinematics(const PandaParameters& panda,
                                                 const Eigen::Isometry3d& X_BF, double q7);

/// The k-th of q7_samples evenly spaced values of q7 from its lower to its
/// upper limit (k = 0 and k = q7_samples − 1 are the limits exactly).
double PandaSweepQ7(const PandaParameters& panda, int q7_samples, int k);

/// PandaInverseKinematics() at q7 = PandaSweepQ7(panda, q7_samples, k) for
/// k = 0 … q7_samples − 1, solutions concatenated in increasing q7.
/// @throws std::invalid_argument if q7_samples < 2.
std::vector<JointVector7> PandaInverseKinematicsSweep(const PandaParameters& panda,
                                                      const Eigen::Isometry3d& X_BF,
                                                      int q7_samples);

}  // namespace sqgrasp
