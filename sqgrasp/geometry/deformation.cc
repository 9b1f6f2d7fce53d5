#include "sqgrasp/geometry/deformation.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace sqgrasp {
namespace {

void CheckTapering(const char* function, const Tapering& t, double a3) {
  const bool taper_ok =
      std::isfinite(t.tx) && std::isfinite(t.ty) && std::abs(t.tx) <= 1.0 && std::abs(t.ty) <= 1.0;
  if (taper_ok && std::isfinite(a3) && a3 > 0.0) return;
  std::ostringstream msg;
  msg << function << ": tapering (tx " << t.tx << ", ty " << t.ty << ") with a3 = " << a3
      << " m is invalid; tx and ty must lie in [-1, 1] and a3 must be positive.";
  throw std::invalid_argument(msg.str());
}

void CheckBending(const char* function, const Bending& b) {
  if (std::isfinite(b.k) && b.k > 0.0 && std::isfinite(b.alpha)) return;
  std::ostringstream msg;
  msg << function << ": bending curvature k = " << b.k << " 1/m, alpha = " << b.alpha
      << " rad is invalid; k must be positive and finite (use a tiny k such as 1e-9 for no "
         "bending) and alpha finite.";
  throw std::invalid_argument(msg.str());
}

}  // namespace

Eigen::Vector3d ApplyTapering(const Eigen::Vector3d& p_O, const Tapering& t, double a3) {
  CheckTapering("ApplyTapering()", t, a3);
  const double s = p_O.z() / a3;
  return {(t.tx * s + 1.0) * p_O.x(), (t.ty * s + 1.0) * p_O.y(), p_O.z()};
}

Eigen::Vector3d InvertTapering(const Eigen::Vector3d& p_O, const Tapering& t, double a3) {
  CheckTapering("InvertTapering()", t, a3);
  const double s = p_O.z() / a3;
  const double fx = t.tx * s + 1.0;
  const double fy = t.ty * s + 1.0;
  // Where a factor vanishes the whole line collapsed onto the axis.
  return {fx != 0.0 ? p_O.x() / fx : 0.0, fy != 0.0 ? p_O.y() / fy : 0.0, p_O.z()};
}

// Barr 1984 as corrected in DESIGN.md §9: with u = (cos alpha, sin alpha),
// r = u·(x, y) (= cos(alpha − atan2(y, x)) sqrt(x² + y²)), gamma = k z,
// r_B − r = (1/k − r)(1 − cos gamma), z' = sin(gamma)(1/k − r). The
// half-angle form 1 − cos gamma = 2 sin²(gamma/2) keeps tiny k exact.
Eigen::Vector3d ApplyBending(const Eigen::Vector3d& p_O, const Bending& b) {
  CheckBending("ApplyBending()", b);
  const double ca = std::cos(b.alpha);
  const double sa = std::sin(b.alpha);
  const double r = ca * p_O.x() + sa * p_O.y();
  const double gamma = b.k * p_O.z();
  const double to_axis = 1.0 / b.k - r;
  const double half_sin = std::sin(0.5 * gamma);
  const double shift = to_axis * 2.0 * half_sin * half_sin;
  return {p_O.x() + ca * shift, p_O.y() + sa * shift, to_axis * std::sin(gamma)};
}

// (1/k − r_B, z') = (1/k − r)(cos gamma, sin gamma): the bent point's distance
// to the bending axis gives r, its angle gives z = gamma / k.
Eigen::Vector3d InvertBending(const Eigen::Vector3d& p_O, const Bending& b) {
  CheckBending("InvertBending()", b);
  const double ca = std::cos(b.alpha);
  const double sa = std::sin(b.alpha);
  const double r_b = ca * p_O.x() + sa * p_O.y();
  const double across = 1.0 / b.k - r_b;
  const double zp = p_O.z();
  const double to_axis = std::hypot(across, zp);
  // r = 1/k − hypot(1/k − r_B, z'), rewritten without cancellation for tiny k.
  const double r = r_b - zp * zp / (across + to_axis);
  const double gamma = std::atan2(zp, across);
  const double shift = r_b - r;
  return {p_O.x() - ca * shift, p_O.y() - sa * shift, gamma / b.k};
}

}  // namespace sqgrasp
