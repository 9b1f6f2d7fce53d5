#pragma once

#include <Eigen/Core>

namespace sqgrasp {

/// A capsule: the points within `radius` of the segment [a, b], metres, in
/// whatever frame a and b are given.
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// Closest points of two segments [p0, p1] and [q0, q1]: parameters s, t in
/// [0, 1] of the closest pair p0 + s(p1 − p0), q0 + t(q1 − q0), and their
/// distance. Closed form (Ericson, Real-Time Collision Detection, 2005,
/// §5.1.9): minimise over s and t on the unit square, clamping in the order
/// that keeps the pair optimal; degenerate (point) segments included.
struct SegmentPair {
  double s = 0.0;
  double t = 0.0;
  double distance = 0.0;
};
SegmentPair ClosestPointsOfSegments(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                    const Eigen::Vector3d& q0, const Eigen::Vector3d& q1);

/// Signed distance between the two capsules' surfaces (negative: they
/// overlap by that much), metres.
double CapsuleDistance(const Capsule& c1, const Capsule& c2);

}  // namespace sqgrasp
