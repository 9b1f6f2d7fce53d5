#include "sqgrasp/geometry/supertoroid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "sqgrasp/geometry/log_space.h"
#include "sqgrasp/geometry/superquadric.h"

namespace sqgrasp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMinToroidExponent = 0.1;
constexpr double kMaxToroidExponent = 2.0;

/// log|exp(a) − exp(b)|; -infinity when equal.
double LogAbsDiffExp(double a, double b) {
  if (a == b) return -kInf;
  const double hi = std::max(a, b);
  const double lo = std::min(a, b);
  return hi + std::log1p(-std::exp(lo - hi));
}

}  // namespace

Supertoroid::Supertoroid(const Eigen::Vector3d& semi_axes, double a4, double e1, double e2)
    : semi_axes_(semi_axes), a4_(a4), e1_(e1), e2_(e2) {
  const bool axes_ok = semi_axes.allFinite() && (semi_axes.array() > 0.0).all();
  const bool a4_ok = std::isfinite(a4) && a4 > 0.0;
  const auto exponent_ok = [](double e) {
    return std::isfinite(e) && e >= kMinToroidExponent && e <= kMaxToroidExponent;
  };
  if (!axes_ok || !a4_ok || !exponent_ok(e1) || !exponent_ok(e2)) {
    std::ostringstream msg;
    msg << "Supertoroid(): semi-axes (" << semi_axes.x() << ", " << semi_axes.y() << ", "
        << semi_axes.z() << ") m, a4 = " << a4 << ", e1 = " << e1 << ", e2 = " << e2
        << " are invalid; semi-axes and a4 must be positive and finite, exponents in ["
        << kMinToroidExponent << ", " << kMaxToroidExponent << "].";
    throw std::invalid_argument(msg.str());
  }
}

double Supertoroid::InsideOutsideO(const Eigen::Vector3d& p_O) const {
  // R = (|x/a1|^(2/e2) + |y/a2|^(2/e2))^(e2/2) is the scaled radius in the xy
  // plane (R = 1 at (a1, 0, 0)); the tube's cross-section is the superellipse
  // |R − a4|^(2/e1) + |z/a3|^(2/e1) = 1 (DESIGN.md §9).
  const double lx = (2.0 / e2_) * std::log(std::abs(p_O.x()) / semi_axes_.x());
  const double ly = (2.0 / e2_) * std::log(std::abs(p_O.y()) / semi_axes_.y());
  const double lxy = LogSumExp(lx, ly);
  const double log_radius = lxy == -kInf ? -kInf : 0.5 * e2_ * lxy;
  const double log_tube = LogAbsDiffExp(log_radius, std::log(a4_));
  const double lr = log_tube == -kInf ? -kInf : (2.0 / e1_) * log_tube;
  const double lz = (2.0 / e1_) * std::log(std::abs(p_O.z()) / semi_axes_.z());
  return std::exp(LogSumExp(lr, lz));
}

Eigen::Vector3d Supertoroid::SurfacePointO(double eta, double omega) const {
  const double ring = a4_ + SignedPow(std::cos(eta), e1_);
  return {semi_axes_.x() * ring * SignedPow(std::cos(omega), e2_),
          semi_axes_.y() * ring * SignedPow(std::sin(omega), e2_),
          semi_axes_.z() * SignedPow(std::sin(eta), e1_)};
}

}  // namespace sqgrasp
