#include "sqgrasp/robot/capsule.h"

#include <algorithm>

namespace sqgrasp {
namespace {

double Clamp01(double x) { return std::min(1.0, std::max(0.0, x)); }

}  // namespace

SegmentPair ClosestPointsOfSegments(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                    const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  // f(s, t) = |r + s·d1 − t·d2|², r = p0 − q0: a convex quadratic on the unit
  // square. Its stationary point in s for a given t is s = (b·t − c)/a, and
  // in t for a given s is t = (b·s + f)/e; the minimum is the unconstrained
  // one when inside, else on an edge, found by clamping one parameter and
  // re-solving (then clamping) the other.
  constexpr double kEpsilon = 1e-18;
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  SegmentPair pair;
  if (a <= kEpsilon && e <= kEpsilon) {
    pair.distance = r.norm();
    return pair;
  }
  if (a <= kEpsilon) {
    pair.t = Clamp01(f / e);
  } else {
    const double c = d1.dot(r);
    if (e <= kEpsilon) {
      pair.s = Clamp01(-c / a);
    } else {
      const double b = d1.dot(d2);
      const double denominator = a * e - b * b;  // >= 0; 0 for parallel segments
      pair.s = denominator > kEpsilon * a * e ? Clamp01((b * f - c * e) / denominator) : 0.0;
      pair.t = (b * pair.s + f) / e;
      if (pair.t < 0.0) {
        pair.t = 0.0;
        pair.s = Clamp01(-c / a);
      } else if (pair.t > 1.0) {
        pair.t = 1.0;
        pair.s = Clamp01((b - c) / a);
      }
    }
  }
  pair.distance = ((p0 + pair.s * d1) - (q0 + pair.t * d2)).norm();
  return pair;
}

double CapsuleDistance(const Capsule& c1, const Capsule& c2) {
  return ClosestPointsOfSegments(c1.a, c1.b, c2.a, c2.b).distance - c1.radius - c2.radius;
}

}  // namespace sqgrasp
