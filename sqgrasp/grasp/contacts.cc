#include "sqgrasp/grasp/contacts.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/option_checks.h"

namespace sqgrasp {
namespace {

// The 3-D point of a principal plane's superellipse at angle t (signed
// powers, so t in [−pi/2, pi/2] covers both quadrants on the + side).
Eigen::Vector3d PlanePoint(const Superquadric& sq, PrincipalPlane plane, double t) {
  switch (plane) {
    case PrincipalPlane::kXY:
      return {sq.a1() * SignedPow(std::cos(t), sq.e2()), sq.a2() * SignedPow(std::sin(t), sq.e2()),
              0.0};
    case PrincipalPlane::kXZ:
      return {sq.a1() * SignedPow(std::cos(t), sq.e1()), 0.0,
              sq.a3() * SignedPow(std::sin(t), sq.e1())};
    case PrincipalPlane::kYZ:
      return {0.0, sq.a2() * SignedPow(std::cos(t), sq.e1()),
              sq.a3() * SignedPow(std::sin(t), sq.e1())};
  }
  return Eigen::Vector3d::Zero();
}

ClosingLine Line(const Eigen::Vector3d& contact_O, ClosingKind kind, PrincipalPlane plane,
                 double angle) {
  ClosingLine line;
  line.contact_O = contact_O;
  line.direction_O = contact_O.normalized();
  line.kind = kind;
  line.plane = plane;
  line.angle_rad = angle;
  return line;
}

}  // namespace

const char* ToString(ClosingKind kind) {
  switch (kind) {
    case ClosingKind::kAxis:
      return "axis";
    case ClosingKind::kDiagonal:
      return "diagonal";
    case ClosingKind::kCircle:
      return "circle";
    case ClosingKind::kSampled:
      return "sampled";
  }
  return "unknown";
}

void ContactOptions::Validate() const {
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    CheckOption(false, "ContactOptions", field, value, rule);
  };
  if (!(exponent_tolerance >= 0.0 && exponent_tolerance < 0.9)) {
    fail("exponent_tolerance", exponent_tolerance, "it must be in [0, 0.9)");
  }
  if (!(equal_axes_tolerance >= 0.0 && equal_axes_tolerance < 1.0)) {
    fail("equal_axes_tolerance", equal_axes_tolerance, "it must be in [0, 1)");
  }
  if (circle_samples < 2 || circle_samples > 360) {
    fail("circle_samples", circle_samples, "it must be between 2 and 360");
  }
}

double NormalLineOffset(double a, double b, double e, double t) {
  const double c = std::cos(t), s = std::sin(t);
  const Eigen::Vector2d r(a * SignedPow(c, e), b * SignedPow(s, e));
  // The gradient of (x/a)^(2/e) + (y/b)^(2/e), up to a positive factor.
  const Eigen::Vector2d n(SignedPow(c, 2.0 - e) / a, SignedPow(s, 2.0 - e) / b);
  return std::abs(r.x() * n.y() - r.y() * n.x()) / n.norm();
}

double ClosestNormalAngle(double a, double b, double e) {
  if (!(e > 1.0) || !(a > 0.0) || !(b > 0.0) || !std::isfinite(a) || !std::isfinite(b) ||
      !std::isfinite(e)) {
    std::ostringstream message;
    message << "ClosestNormalAngle(): a = " << a << ", b = " << b << ", e = " << e
            << "; it needs positive semi-axes and e > 1 (for e <= 1 the contacts are on the axes).";
    throw std::invalid_argument(message.str());
  }
  // In log form: tan t* = exp(log(a/b) / (e − 1)), finite for e near 1.
  return std::atan(std::exp(std::log(a / b) / (e - 1.0)));
}

std::vector<ClosingLine> ClosingLines(const Superquadric& sq, const ContactOptions& options) {
  options.Validate();
  const double tol = options.exponent_tolerance;
  const bool smooth_xy = sq.e2() <= 1.0 + tol;
  const bool smooth_z = sq.e1() <= 1.0 + tol;
  const bool round_xy =
      std::abs(sq.e2() - 1.0) <= tol &&
      std::abs(sq.a1() - sq.a2()) <= options.equal_axes_tolerance * std::max(sq.a1(), sq.a2());
  std::vector<ClosingLine> lines;
  // Contacts in the xy plane follow e2, those in the vertical planes e1
  // (DESIGN.md §9): a ridge at the equator (e1 > 1) still has horizontal
  // normals there.
  if (round_xy) {
    for (int k = 0; k < options.circle_samples; ++k) {
      const double omega = kPi * k / options.circle_samples - 0.5 * kPi;
      lines.push_back(Line(PlanePoint(sq, PrincipalPlane::kXY, omega), ClosingKind::kCircle,
                           PrincipalPlane::kXY, omega));
    }
  } else if (smooth_xy) {
    lines.push_back(Line({sq.a1(), 0, 0}, ClosingKind::kAxis, PrincipalPlane::kXY, 0.0));
    lines.push_back(Line({0, sq.a2(), 0}, ClosingKind::kAxis, PrincipalPlane::kXY, 0.5 * kPi));
  }
  if (smooth_z) {
    lines.push_back(Line({0, 0, sq.a3()}, ClosingKind::kAxis, PrincipalPlane::kXZ, 0.5 * kPi));
  }
  // Diagonal contacts (eq. 5.9) in every plane whose exponent is above 1.
  auto add_diagonals = [&](PrincipalPlane plane, double a, double b, double e) {
    const double t = ClosestNormalAngle(a, b, e);
    for (const double angle : {t, -t}) {
      lines.push_back(Line(PlanePoint(sq, plane, angle), ClosingKind::kDiagonal, plane, angle));
    }
  };
  if (!smooth_xy) add_diagonals(PrincipalPlane::kXY, sq.a1(), sq.a2(), sq.e2());
  if (!smooth_z) {
    add_diagonals(PrincipalPlane::kXZ, sq.a1(), sq.a3(), sq.e1());
    add_diagonals(PrincipalPlane::kYZ, sq.a2(), sq.a3(), sq.e1());
  }
  return lines;
}

}  // namespace sqgrasp
