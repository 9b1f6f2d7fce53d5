#include "sqgrasp/geometry/superquadric.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/geometry/log_space.h"
#include "sqgrasp/geometry/pose.h"

namespace sqgrasp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// log|x|, -infinity for 0.
double LogAbs(double x) { return std::log(std::abs(x)); }

// Lq norm of (x, y) in log space for q >= 1; q = +infinity is the max norm.
double LogLqNorm(double log_x, double log_y, double q) {
  if (!std::isfinite(q)) return std::max(log_x, log_y);
  return LogSumExp(q * log_x, q * log_y) / q;
}

// Dual exponent q = p / (p − 1) of p = 2/e, i.e. 2 / (2 − e); +infinity at e = 2.
double DualExponent(double e) {
  const double gap = 2.0 - e;
  return gap < 1e-12 ? kInf : 2.0 / gap;
}

double LogBeta(double x, double y) { return std::lgamma(x) + std::lgamma(y) - std::lgamma(x + y); }

void CheckRange(const char* name, double value, double lo, double hi, const char* unit,
                const char* fix) {
  if (std::isfinite(value) && value >= lo && value <= hi) return;
  std::ostringstream msg;
  msg << "Superquadric(): " << name << " = " << value << unit << " is outside [" << lo << ", " << hi
      << "]" << unit << "; " << fix;
  throw std::invalid_argument(msg.str());
}

// cos and sin that are exactly 0 at ±pi/2 and ±pi (std::cos(pi/2) is 6e-17,
// which a small exponent would blow up to a visible offset).
double Cos(double t) { return std::sin(kPi / 2 - std::abs(t)); }
double Sin(double t) {
  if (t > kPi / 2) return std::sin(kPi - t);
  if (t < -kPi / 2) return -std::sin(kPi + t);
  return std::sin(t);
}

}  // namespace

double SignedPow(double x, double p) {
  if (x == 0.0) return 0.0;
  const double magnitude = std::pow(std::abs(x), p);
  return x < 0.0 ? -magnitude : magnitude;
}

Superquadric::Superquadric(const Eigen::Vector3d& semi_axes, double e1, double e2,
                           const Eigen::Isometry3d& X_WO)
    : semi_axes_(semi_axes), e1_(e1), e2_(e2), X_WO_(X_WO) {
  const char* kAxisFix = "semi-axes are in metres and must be positive.";
  CheckRange("semi-axis a1", semi_axes.x(), kMinSemiAxis, kMaxSemiAxis, " m", kAxisFix);
  CheckRange("semi-axis a2", semi_axes.y(), kMinSemiAxis, kMaxSemiAxis, " m", kAxisFix);
  CheckRange("semi-axis a3", semi_axes.z(), kMinSemiAxis, kMaxSemiAxis, " m", kAxisFix);
  const char* kExponentFix = "exponents of the convex family lie in this range.";
  CheckRange("exponent e1", e1, kMinExponent, kMaxExponent, "", kExponentFix);
  CheckRange("exponent e2", e2, kMinExponent, kMaxExponent, "", kExponentFix);
  const Eigen::Matrix3d R = X_WO.linear();
  const double orthogonality_error = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (!IsRigidTransform(X_WO)) {
    std::ostringstream msg;
    msg << "Superquadric(): pose X_WO is not a finite rigid transform (rotation orthogonality "
           "error "
        << orthogonality_error << ", determinant " << R.determinant()
        << "); pass a proper rotation and a finite translation.";
    throw std::invalid_argument(msg.str());
  }
  X_OW_ = X_WO_.inverse(Eigen::Isometry);
}

Superquadric Superquadric::WithPose(const Eigen::Isometry3d& X_WO) const {
  return Superquadric(semi_axes_, e1_, e2_, X_WO);
}

double Superquadric::LogInsideOutsideO(const Eigen::Vector3d& p_O) const {
  const double lx = (2.0 / e2_) * (LogAbs(p_O.x()) - std::log(a1()));
  const double ly = (2.0 / e2_) * (LogAbs(p_O.y()) - std::log(a2()));
  const double lz = (2.0 / e1_) * (LogAbs(p_O.z()) - std::log(a3()));
  const double lxy = LogSumExp(lx, ly);
  const double t1 = lxy == -kInf ? -kInf : (e2_ / e1_) * lxy;
  return LogSumExp(t1, lz);
}

double Superquadric::InsideOutsideO(const Eigen::Vector3d& p_O) const {
  return std::exp(LogInsideOutsideO(p_O));
}

double Superquadric::InsideOutside(const Eigen::Vector3d& p_W) const {
  return InsideOutsideO(X_OW_ * p_W);
}

double Superquadric::SignedRadialDistanceO(const Eigen::Vector3d& p_O) const {
  const double norm = p_O.norm();
  if (norm == 0.0) return -semi_axes_.minCoeff();
  // The surface point on the ray is p·F^(−e1/2); its distance from the centre
  // is computed in log space so it stays finite arbitrarily close to the centre.
  const double surface_norm = std::exp(std::log(norm) - 0.5 * e1_ * LogInsideOutsideO(p_O));
  return norm - surface_norm;
}

double Superquadric::SignedRadialDistance(const Eigen::Vector3d& p_W) const {
  return SignedRadialDistanceO(X_OW_ * p_W);
}

double Superquadric::RadialDistance(const Eigen::Vector3d& p_W) const {
  return std::abs(SignedRadialDistance(p_W));
}

Eigen::Vector3d Superquadric::NormalO(const Eigen::Vector3d& p_O) const {
  // dF/dx = (2/e1) S^(e2/e1 − 1) |x/a1|^(2/e2) / x with S = |x/a1|^(2/e2) + |y/a2|^(2/e2),
  // dF/dz = (2/e1) |z/a3|^(2/e1) / z; magnitudes in log space, then normalised.
  const double x = p_O.x(), y = p_O.y(), z = p_O.z();
  const double lx = (2.0 / e2_) * (LogAbs(x) - std::log(a1()));
  const double ly = (2.0 / e2_) * (LogAbs(y) - std::log(a2()));
  const double lz = (2.0 / e1_) * (LogAbs(z) - std::log(a3()));
  const double log_s = LogSumExp(lx, ly);
  Eigen::Vector3d log_g = Eigen::Vector3d::Constant(-kInf);
  if (x != 0.0) log_g.x() = (e2_ / e1_ - 1.0) * log_s + lx - LogAbs(x);
  if (y != 0.0) log_g.y() = (e2_ / e1_ - 1.0) * log_s + ly - LogAbs(y);
  if (z != 0.0) log_g.z() = lz - LogAbs(z);
  const double log_max = log_g.maxCoeff();
  if (log_max == -kInf) return Eigen::Vector3d::UnitZ();
  Eigen::Vector3d g((x < 0 ? -1.0 : 1.0) * std::exp(log_g.x() - log_max),
                    (y < 0 ? -1.0 : 1.0) * std::exp(log_g.y() - log_max),
                    (z < 0 ? -1.0 : 1.0) * std::exp(log_g.z() - log_max));
  return g.normalized();
}

Eigen::Vector3d Superquadric::Normal(const Eigen::Vector3d& p_W) const {
  return X_WO_.linear() * NormalO(X_OW_ * p_W);
}

Eigen::Vector3d Superquadric::SurfacePointO(double eta, double omega) const {
  const double ce = SignedPow(Cos(eta), e1_);
  return Eigen::Vector3d(a1() * ce * SignedPow(Cos(omega), e2_),
                         a2() * ce * SignedPow(Sin(omega), e2_), a3() * SignedPow(Sin(eta), e1_));
}

Eigen::Vector3d Superquadric::SurfacePoint(double eta, double omega) const {
  return X_WO_ * SurfacePointO(eta, omega);
}

Eigen::Vector3d Superquadric::SurfaceNormalO(double eta, double omega) const {
  const double ce = SignedPow(Cos(eta), 2.0 - e1_);
  Eigen::Vector3d n(ce * SignedPow(Cos(omega), 2.0 - e2_) / a1(),
                    ce * SignedPow(Sin(omega), 2.0 - e2_) / a2(),
                    SignedPow(Sin(eta), 2.0 - e1_) / a3());
  const double norm = n.norm();
  return norm > 0.0 ? Eigen::Vector3d(n / norm) : Eigen::Vector3d(Eigen::Vector3d::UnitZ());
}

double SuperellipsoidSupportO(const Eigen::Vector3d& a, double e1, double e2,
                              const Eigen::Vector3d& u_O) {
  // The solid is the unit ball of the nested norm ||(||(x/a1, y/a2)||_{2/e2}, z/a3)||_{2/e1};
  // its support function is the dual norm with exponents 2/(2 − e) on (a ∘ u).
  const double log_xy =
      LogLqNorm(LogAbs(a.x() * u_O.x()), LogAbs(a.y() * u_O.y()), DualExponent(e2));
  return std::exp(LogLqNorm(log_xy, LogAbs(a.z() * u_O.z()), DualExponent(e1)));
}

double Superquadric::SupportO(const Eigen::Vector3d& u_O) const {
  return SuperellipsoidSupportO(semi_axes_, e1_, e2_, u_O);
}

Eigen::Vector3d Superquadric::SupportPointO(const Eigen::Vector3d& u_O) const {
  // h(u) = N1(N2(a1 u1, a2 u2), a3 u3) with Lq norms N of the dual exponents;
  // the support point is grad h. For N = (sum |v_i|^q)^(1/q), dN/dv_i =
  // sign(v_i) (|v_i| / N)^(q − 1); in log space, as the support function.
  const Eigen::Vector3d& a = semi_axes_;
  const double q2 = DualExponent(e2_), q1 = DualExponent(e1_);
  const double lx = LogAbs(a.x() * u_O.x()), ly = LogAbs(a.y() * u_O.y());
  const double lz = LogAbs(a.z() * u_O.z());
  const double lw = LogLqNorm(lx, ly, q2);
  const double lh = LogLqNorm(lw, lz, q1);
  // (|v| / N)^(q − 1), 0 for v = 0; for q = infinity 1 on the largest part.
  const auto weight = [](double log_v, double log_norm, double q) {
    if (!std::isfinite(log_v)) return 0.0;
    if (!std::isfinite(q)) return log_v >= log_norm - 1e-12 ? 1.0 : 0.0;
    return std::exp((q - 1.0) * (log_v - log_norm));
  };
  const auto sign = [](double x) { return x < 0.0 ? -1.0 : 1.0; };
  const double dh_dw = weight(lw, lh, q1);
  return Eigen::Vector3d(a.x() * sign(u_O.x()) * dh_dw * weight(lx, lw, q2),
                         a.y() * sign(u_O.y()) * dh_dw * weight(ly, lw, q2),
                         a.z() * sign(u_O.z()) * weight(lz, lh, q1));
}

Eigen::Vector3d Superquadric::SupportPoint(const Eigen::Vector3d& u_W) const {
  return X_WO_ * SupportPointO(X_WO_.linear().transpose() * u_W);
}

double Superquadric::Support(const Eigen::Vector3d& u_W) const {
  return u_W.dot(center_W()) + SupportO(X_WO_.linear().transpose() * u_W);
}

double Superquadric::Volume() const {
  return 2.0 * a1() * a2() * a3() * e1_ * e2_ *
         std::exp(LogBeta(0.5 * e1_ + 1.0, e1_) + LogBeta(0.5 * e2_, 0.5 * e2_));
}

double SuperellipseCurvature(double a, double b, double e, double t) {
  const double c = std::cos(t), s = std::sin(t);
  if (e >= 2.0 - 1e-12) return (c > 1e-15 && s > 1e-15) ? 0.0 : kInf;
  // Ends: the curve is flat (e < 1), an ellipse (e = 1) or has a corner (e > 1).
  auto end_value = [&](double along, double across) {
    if (std::abs(e - 1.0) < 1e-12) return along / (across * across);
    return e < 1.0 ? 0.0 : kInf;
  };
  if (s <= 1e-15) return end_value(a, b);
  if (c <= 1e-15) return end_value(b, a);
  const double lc = std::log(c), ls = std::log(s);
  const double log_num = std::log(a * b * (2.0 - e) / e) + (e - 1.0) * (lc + ls);
  const double log_den = 1.5 * LogSumExp(2.0 * std::log(a) + (2.0 * e - 2.0) * lc + 2.0 * ls,
                                         2.0 * std::log(b) + (2.0 * e - 2.0) * ls + 2.0 * lc);
  return std::exp(log_num - log_den);
}

double PrincipalCurvature(const Superquadric& sq, PrincipalPlane plane, double t) {
  if (!(t >= -1e-12 && t <= kPi / 2 + 1e-12)) {
    std::ostringstream msg;
    msg << "PrincipalCurvature(): angle " << t << " rad is outside [0, pi/2]; use the symmetry "
        << "of the superellipse to map other quadrants.";
    throw std::invalid_argument(msg.str());
  }
  t = std::clamp(t, 0.0, kPi / 2);
  switch (plane) {
    case PrincipalPlane::kXY:
      return SuperellipseCurvature(sq.a1(), sq.a2(), sq.e2(), t);
    case PrincipalPlane::kXZ:
      return SuperellipseCurvature(sq.a1(), sq.a3(), sq.e1(), t);
    case PrincipalPlane::kYZ:
      return SuperellipseCurvature(sq.a2(), sq.a3(), sq.e1(), t);
  }
  return 0.0;
}

}  // namespace sqgrasp
