#pragma once

#include <Eigen/Geometry>

namespace sqgrasp {

/// Smallest and largest exponent a Superquadric accepts. The default fitting
/// bounds are narrower ([0.1, 1.9], the convex family); 2.0 is the flat limit.
inline constexpr double kMinExponent = 0.1;
inline constexpr double kMaxExponent = 2.0;
/// Smallest and largest semi-axis a Superquadric accepts, in metres.
inline constexpr double kMinSemiAxis = 1e-4;
inline constexpr double kMaxSemiAxis = 10.0;

/// A superellipsoid (thesis eq. 3.5/3.6, DESIGN.md §2): semi-axes a1, a2, a3 > 0
/// along the canonical x, y, z axes of frame O, exponents e1 (latitude, z
/// profile) and e2 (xy cross-section), and the pose X_WO of O in world W.
/// Inside-outside function in O:
///   F(x,y,z) = (|x/a1|^(2/e2) + |y/a2|^(2/e2))^(e2/e1) + |z/a3|^(2/e1),
/// F < 1 inside, F = 1 on the surface. Every power is evaluated in log space,
/// so F never computes 0^negative and does not overflow for far points or
/// exponents near kMinExponent. Immutable value type.
class Superquadric {
 public:
  /// @throws std::invalid_argument when a semi-axis is not finite or outside
  /// [kMinSemiAxis, kMaxSemiAxis], an exponent is not finite or outside
  /// [kMinExponent, kMaxExponent], or X_WO is not a finite rigid transform.
  Superquadric(const Eigen::Vector3d& semi_axes, double e1, double e2,
               const Eigen::Isometry3d& X_WO = Eigen::Isometry3d::Identity());

  /// Semi-axes (a1, a2, a3) in metres.
  const Eigen::Vector3d& semi_axes() const { return semi_axes_; }
  double a1() const { return semi_axes_.x(); }
  double a2() const { return semi_axes_.y(); }
  double a3() const { return semi_axes_.z(); }
  double e1() const { return e1_; }
  double e2() const { return e2_; }
  /// Pose of the canonical frame O in world W.
  const Eigen::Isometry3d& X_WO() const { return X_WO_; }
  /// Centre of the superquadric in W, metres.
  Eigen::Vector3d center_W() const { return X_WO_.translation(); }

  /// The same shape at another pose.
  Superquadric WithPose(const Eigen::Isometry3d& X_WO) const;

  /// log F at a point in O; -infinity at the centre.
  double LogInsideOutsideO(const Eigen::Vector3d& p_O) const;
  /// F at a point in O (may be +infinity only if log F exceeds ~709).
  double InsideOutsideO(const Eigen::Vector3d& p_O) const;
  /// F at a point in W.
  double InsideOutside(const Eigen::Vector3d& p_W) const;

  /// Signed radial distance (corrected thesis eq. 3.26/3.27, DESIGN.md §9):
  /// |p|·(1 − F(p)^(−e1/2)) with p measured from the centre in O; positive
  /// outside, negative inside, metres. At the centre it is −min(a1, a2, a3)
  /// (the ray is undefined there; this is the nearest radial surface point).
  double SignedRadialDistanceO(const Eigen::Vector3d& p_O) const;
  double SignedRadialDistance(const Eigen::Vector3d& p_W) const;
  /// |SignedRadialDistance|, metres.
  double RadialDistance(const Eigen::Vector3d& p_W) const;

  /// Unit outward normal of the level set of F through p (the normalised
  /// gradient of F), in O. At the centre it returns +z.
  Eigen::Vector3d NormalO(const Eigen::Vector3d& p_O) const;
  /// The same in W.
  Eigen::Vector3d Normal(const Eigen::Vector3d& p_W) const;

  /// Surface point r(eta, omega) in O (thesis eq. 3.5, signed powers),
  /// eta in [−pi/2, pi/2] (latitude), omega in [−pi, pi] (longitude).
  Eigen::Vector3d SurfacePointO(double eta, double omega) const;
  /// Surface point r(eta, omega) in W.
  Eigen::Vector3d SurfacePoint(double eta, double omega) const;
  /// Unit outward surface normal at r(eta, omega), in O (Barr 1981: the
  /// normal is the spherical product with exponents 2 − e).
  Eigen::Vector3d SurfaceNormalO(double eta, double omega) const;

  /// Support function in O: max over the solid of u·p_O, for a direction u_O
  /// (need not be unit; the result scales with |u|). Closed form via the dual
  /// superellipsoid with exponents 2 − e1, 2 − e2. Metres.
  double SupportO(const Eigen::Vector3d& u_O) const;
  /// Support function in W: max over the solid of u·p_W.
  double Support(const Eigen::Vector3d& u_W) const;
  /// A point of the solid where the support is attained (u·p = SupportO(u)):
  /// the gradient of the support function, in closed form (for e = 2 a
  /// vertex; on a flat face of a box-like shape, e near 0.1, its centre's
  /// neighbourhood). What GJK-type collision tests need. Metres, in O.
  Eigen::Vector3d SupportPointO(const Eigen::Vector3d& u_O) const;
  /// The same in W.
  Eigen::Vector3d SupportPoint(const Eigen::Vector3d& u_W) const;

  /// Closed-form volume, m^3: 2 a1 a2 a3 e1 e2 B(e1/2 + 1, e1) B(e2/2, e2/2)
  /// (Jaklič, Leonardis & Solina 2000, eq. 2.60).
  double Volume() const;

 private:
  Eigen::Vector3d semi_axes_;
  double e1_;
  double e2_;
  Eigen::Isometry3d X_WO_;
  Eigen::Isometry3d X_OW_;
};

/// Support function of the canonical superellipsoid (semi-axes, e1, e2) in
/// direction u_O without building (and validating) a Superquadric — for
/// solvers that evaluate it in a loop. Same result as Superquadric::SupportO.
double SuperellipsoidSupportO(const Eigen::Vector3d& semi_axes, double e1, double e2,
                              const Eigen::Vector3d& u_O);

/// Signed power sign(x)·|x|^p used by the parametric forms; 0 for x = 0.
double SignedPow(double x, double p);

/// The three principal planes through the canonical axes.
enum class PrincipalPlane {
  kXY,  ///< z = 0: superellipse (a1, a2) with exponent e2, parameter omega.
  kXZ,  ///< y = 0: superellipse (a1, a3) with exponent e1, parameter eta.
  kYZ,  ///< x = 0: superellipse (a2, a3) with exponent e1, parameter eta.
};

/// Curvature (1/m, positive for the convex family e < 2) of the superellipse
/// cut by a principal plane, at angular parameter t in [0, pi/2]: the
/// corrected thesis eq. 3.13 (DESIGN.md §9), derived from the parametric form
///   k(t) = a b (2 − e) |cos t sin t|^(e−1) /
///          (e (a² cos^(2e−2) t sin² t + b² sin^(2e−2) t cos² t)^(3/2)),
/// with (a, b, e) the plane's semi-axes and exponent. Returns +infinity where
/// the curve has a corner (t = 0 or pi/2 with e > 1).
/// @throws std::invalid_argument for t outside [0, pi/2].
double PrincipalCurvature(const Superquadric& sq, PrincipalPlane plane, double t);

/// The same curvature for a bare superellipse x = a cos^e t, y = b sin^e t.
double SuperellipseCurvature(double a, double b, double e, double t);

}  // namespace sqgrasp
