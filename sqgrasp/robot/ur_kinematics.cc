#include "sqgrasp/robot/ur_kinematics.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sqgrasp/common/angles.h"

namespace sqgrasp {
namespace {

// Arguments of acos/asin this far beyond ±1 are taken as ±1 (rounding at
// the workspace boundary); farther, the branch has no solution.
constexpr double kDomainTolerance = 1e-10;
// |sin q5| below this is the wrist singularity.
constexpr double kSingular = 1e-10;

// Rz(theta) Tz(d) Tx(a) Rx(alpha): one standard DH link.
Eigen::Isometry3d DhLink(double theta, double d, double a, double alpha) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(a * std::cos(theta), a * std::sin(theta), d);
  return X;
}

double Wrap(double angle) {
  angle = std::remainder(angle, 2.0 * kPi);  // [−π, π]
  return angle <= -kPi ? angle + 2.0 * kPi : angle;
}

bool ClampedAcos(double x, double* out) {
  if (!(std::abs(x) <= 1.0 + kDomainTolerance)) return false;
  *out = std::acos(std::max(-1.0, std::min(1.0, x)));
  return true;
}

}  // namespace

void UrParameters::Validate() const {
  const std::array<double, 6> lengths = {d1, a2, a3, d4, d5, d6};
  bool ok = lower.allFinite() && upper.allFinite() && (lower.array() <= upper.array()).all();
  for (const double v : lengths) ok = ok && std::isfinite(v);
  ok = ok && std::abs(a2) > 1e-9 && std::abs(a3) > 1e-9 && std::abs(d4) > 1e-9 &&
       std::abs(d6) > 1e-9;
  if (!ok) {
    throw std::invalid_argument("UrParameters '" + name +
                                "': every length must be finite, a2, a3, d4 and d6 non-zero, "
                                "and each lower joint limit at most its upper one.");
  }
}

UrParameters Ur5Parameters() {
  UrParameters ur;
  ur.name = "ur5";
  ur.d1 = 0.089159;
  ur.a2 = -0.425;
  ur.a3 = -0.39225;
  ur.d4 = 0.10915;
  ur.d5 = 0.09465;
  ur.d6 = 0.0823;
  return ur;
}

UrParameters Ur5eParameters() {
  UrParameters ur;
  ur.name = "ur5e";
  ur.d1 = 0.1625;
  ur.a2 = -0.425;
  ur.a3 = -0.3922;
  ur.d4 = 0.1333;
  ur.d5 = 0.0997;
  ur.d6 = 0.0996;
  return ur;
}

std::array<Eigen::Isometry3d, 7> UrFramePoses(const UrParameters& ur, const JointVector6& q) {
  std::array<Eigen::Isometry3d, 7> X;
  X[0] = Eigen::Isometry3d::Identity();
  X[1] = X[0] * DhLink(q[0], ur.d1, 0.0, 0.5 * kPi);
  X[2] = X[1] * DhLink(q[1], 0.0, ur.a2, 0.0);
  X[3] = X[2] * DhLink(q[2], 0.0, ur.a3, 0.0);
  X[4] = X[3] * DhLink(q[3], ur.d4, 0.0, 0.5 * kPi);
  X[5] = X[4] * DhLink(q[4], ur.d5, 0.0, -0.5 * kPi);
  X[6] = X[5] * DhLink(q[5], ur.d6, 0.0, 0.0);
  return X;
}

Eigen::Isometry3d UrForwardKinematics(const UrParameters& ur, const JointVector6& q) {
  return UrFramePoses(ur, q)[6];
}

// Derivation (standard DH, links A_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(α_i)):
// - The axes of joints 2, 3 and 4 are parallel to z1 = (sin q1, −cos q1, 0).
//   Of the wrist centre p5 = p6 − d6·z6 only d4 lies along z1 (a2, a3 are in
//   the plane normal to it, d5 along z4 ⊥ z1, d1 along the base z), so
//   p5·z1 = d4: with p5 = r(cos φ, sin φ), sin(q1 − φ) = d4 / r.
// - z6 = z5, and in frame 4 z1 is (0, 1, 0) while z5 = (−sin q5, cos q5, 0):
//   p6·z1 = d4 + d6 cos q5.
// - z1 seen in frame 6 is (sin q5 cos q6, −sin q5 sin q6, cos q5), and it is
//   R_B6ᵀ z1, which gives q6.
// - A2 A3 A4 = A1⁻¹ X_B6 A6⁻¹ A5⁻¹ puts frame 4's origin at
//   (a2 c2 + a3 c23, a2 s2 + a3 s23, d4) in frame 1 (a planar two-link arm,
//   two elbow branches) and its x axis at angle q2 + q3 + q4.
std::vector<JointVector6> UrInverseKinematics(const UrParameters& ur,
                                              const Eigen::Isometry3d& X_B6) {
  std::vector<JointVector6> solutions;
  const Eigen::Matrix3d R = X_B6.linear();
  const Eigen::Vector3d p6 = X_B6.translation();
  const Eigen::Vector3d p5 = p6 - ur.d6 * R.col(2);
  const double r = std::hypot(p5.x(), p5.y());
  if (!(r > 1e-12) || !X_B6.matrix().allFinite()) return solutions;
  const double ratio = ur.d4 / r;
  if (!(std::abs(ratio) <= 1.0 + kDomainTolerance)) return solutions;
  const double phi = std::atan2(p5.y(), p5.x());
  const double shoulder = std::asin(std::max(-1.0, std::min(1.0, ratio)));
  for (const double q1 : {phi + shoulder, phi + kPi - shoulder}) {
    const double s1 = std::sin(q1), c1 = std::cos(q1);
    const Eigen::Vector3d z1(s1, -c1, 0.0);
    double q5_abs = 0.0;
    if (!ClampedAcos((p6.dot(z1) - ur.d4) / ur.d6, &q5_abs)) continue;
    for (const double q5 : {q5_abs, -q5_abs}) {
      const double s5 = std::sin(q5);
      const Eigen::Vector3d w = R.transpose() * z1;  // z1 in frame 6
      const double q6 = std::abs(s5) < kSingular ? 0.0 : std::atan2(-w.y() / s5, w.x() / s5);
      const Eigen::Isometry3d X_14 = DhLink(q1, ur.d1, 0.0, 0.5 * kPi).inverse() * X_B6 *
                                     DhLink(q6, ur.d6, 0.0, 0.0).inverse() *
                                     DhLink(q5, ur.d5, 0.0, -0.5 * kPi).inverse();
      const double px = X_14.translation().x(), py = X_14.translation().y();
      double q3_abs = 0.0;
      if (!ClampedAcos((px * px + py * py - ur.a2 * ur.a2 - ur.a3 * ur.a3) / (2.0 * ur.a2 * ur.a3),
                       &q3_abs)) {
        continue;
      }
      for (const double q3 : {q3_abs, -q3_abs}) {
        const double q2 =
            std::atan2(py, px) - std::atan2(ur.a3 * std::sin(q3), ur.a2 + ur.a3 * std::cos(q3));
        const double q234 = std::atan2(X_14.linear()(1, 0), X_14.linear()(0, 0));
        JointVector6 q;
        q << q1, q2, q3, q234 - q2 - q3, q5, q6;
        bool inside = true;
        for (int j = 0; j < 6 && inside; ++j) {
          double angle = Wrap(q[j]);
          if (angle < ur.lower[j]) angle += 2.0 * kPi;
          if (angle > ur.upper[j]) angle -= 2.0 * kPi;
          inside = angle >= ur.lower[j] && angle <= ur.upper[j];
          q[j] = angle;
        }
        if (inside) solutions.push_back(q);
      }
    }
  }
  return solutions;
}

}  // namespace sqgrasp
