#pragma once

#include <Eigen/Core>
#include <vector>

#include "sqgrasp/geometry/superquadric.h"

namespace sqgrasp {

/// How a closing line was chosen (thesis table 5.4.1, DESIGN.md §9).
enum class ClosingKind {
  kAxis,      ///< along a semi-axis: flat or smooth contacts (exponents <= 1)
  kDiagonal,  ///< eq. 5.9: the normal line through the centre, off the axes (exponent > 1)
  kCircle,    ///< a round cross-section (exponent 1, equal semi-axes): any angle
  kSampled,   ///< a level line at a sampled heading, tried when the lines above give no
              ///< grasp (GraspOptions::sampled_headings); antipodal within the friction cone
};

const char* ToString(ClosingKind kind);

/// A closing line through the superquadric's centre, in its frame O: the
/// contacts are ±contact_O, both on the surface, and the line's direction is
/// the unit vector direction_O = contact_O / |contact_O|. At both contacts the
/// surface normal is parallel to the line (an antipodal pair), except where
/// the table's tolerances treat a near-round shape as round.
struct ClosingLine {
  Eigen::Vector3d direction_O = Eigen::Vector3d::UnitX();
  Eigen::Vector3d contact_O = Eigen::Vector3d::Zero();
  ClosingKind kind = ClosingKind::kAxis;
  /// The principal plane the line lies in, and its angle there (the
  /// superellipse parameter of the contact, radians, in [−pi/2, pi/2]).
  PrincipalPlane plane = PrincipalPlane::kXY;
  double angle_rad = 0.0;
};

/// Tolerances for the cases of thesis table 5.4.1, which are stated for exact
/// values (ε < 1, ε = 1, ε > 1, a1 = a2) that fitted models never hit.
struct ContactOptions {
  /// An exponent within this of 1 counts as 1; above 1 + it, the points on the
  /// axes are corners (infinite curvature) and the eq. 5.9 contacts are used.
  double exponent_tolerance = 0.15;
  /// Semi-axes within this relative difference count as equal.
  double equal_axes_tolerance = 0.1;
  /// Closing lines sampled over half a turn of a round cross-section.
  int circle_samples = 12;

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Every closing line the table admits for this shape, in O:
/// - along x and y when e2 is at most 1 + tolerance (face centres, the
///   minimum-curvature points of a box-like or elliptic section), along z when
///   e1 is; all three are antipodal and pass through the centre (the table's
///   ε is e2 in the xy plane and e1 in the vertical planes, DESIGN.md §9);
/// - for a round xy section (e2 ≈ 1, a1 ≈ a2) instead of x and y, lines at
///   circle_samples angles over half a turn;
/// - in each principal plane whose exponent exceeds 1 + tolerance, the two
///   diagonal lines at ±ClosestNormalAngle (thesis eq. 5.9).
/// Whether a line fits the gripper is decided later, by the planner.
std::vector<ClosingLine> ClosingLines(const Superquadric& sq, const ContactOptions& options = {});

/// Distance from the origin to the normal line of the superellipse
/// x = a cos^e t, y = b sin^e t at t in [0, pi/2], metres.
double NormalLineOffset(double a, double b, double e, double t);

/// The intent of thesis eq. 5.9 (corrected in DESIGN.md §9): the angle t* in
/// (0, pi/2) whose normal line passes closest to the centre. Setting the
/// offset's numerator to zero, (a/b) cos^(2e−2) t = (b/a) sin^(2e−2) t, gives
/// the closed form t* = atan((a/b)^(1/(e−1))): the normal line passes exactly
/// through the centre there (the stationary point of |r(t)| between the two
/// axis corners). For a = b it is pi/4, where r = (a·2^(−e/2), a·2^(−e/2)).
/// @throws std::invalid_argument unless e > 1 and a, b > 0.
double ClosestNormalAngle(double a, double b, double e);

}  // namespace sqgrasp
