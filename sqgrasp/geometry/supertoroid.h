#pragma once

#include <Eigen/Core>

namespace sqgrasp {

/// Supertoroid in its canonical frame (thesis eq. 3.30 and eq. 3.31 with the
/// corrected inner exponent e2/2 of DESIGN.md §9):
///   F = | (|x/a1|^(2/e2) + |y/a2|^(2/e2))^(e2/2) − a4 |^(2/e1) + |z/a3|^(2/e1),
/// F = 1 on the surface. a4 > 1 gives a hole; metres for a1..a3, a4 unitless.
class Supertoroid {
 public:
  /// @throws std::invalid_argument for non-finite, non-positive semi-axes,
  /// a4 <= 0, or exponents outside [0.1, 2].
  Supertoroid(const Eigen::Vector3d& semi_axes, double a4, double e1, double e2);

  const Eigen::Vector3d& semi_axes() const { return semi_axes_; }
  double a4() const { return a4_; }
  double e1() const { return e1_; }
  double e2() const { return e2_; }

  /// Inside-outside function at a canonical point, evaluated in log space.
  double InsideOutsideO(const Eigen::Vector3d& p_O) const;
  /// Surface point (thesis eq. 3.30, signed powers), eta, omega in [−pi, pi].
  /// It satisfies F = 1 for a4 >= 1; for a4 < 1 the inner half of the
  /// parametric tube crosses the z axis and leaves the implicit surface.
  Eigen::Vector3d SurfacePointO(double eta, double omega) const;

 private:
  Eigen::Vector3d semi_axes_;
  double a4_;
  double e1_;
  double e2_;
};

}  // namespace sqgrasp
