#pragma once

// Shared by kinematic_chain.cc and kdl_ik.cc, not installed.

#include <Eigen/Core>
#include <cmath>

namespace sqgrasp::internal {

/// A rotation Q whose third column is the unit vector `axis` (so a joint
/// rotating about `axis` in frame J rotates about z in J·Q). Exact for ±x,
/// ±y and ±z axes: then Q is a signed permutation.
inline Eigen::Matrix3d AxisToZFrame(const Eigen::Vector3d& axis) {
  // x: the coordinate axis least aligned with `axis`, made orthogonal to it.
  int least = 0;
  for (int k = 1; k < 3; ++k) {
    if (std::abs(axis[k]) < std::abs(axis[least])) least = k;
  }
  Eigen::Vector3d x = Eigen::Vector3d::Unit(least) - axis[least] * axis;
  x.normalize();
  Eigen::Matrix3d Q;
  Q.col(0) = x;
  Q.col(1) = axis.cross(x);
  Q.col(2) = axis;
  return Q;
}

}  // namespace sqgrasp::internal
