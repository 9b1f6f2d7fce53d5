#pragma once

// Not installed: the one test of sim/'s input poses.

#include <Eigen/Geometry>

namespace sqgrasp::sim::internal {

/// Whether X is finite and its rotation proper: RᵀR within 1e-6 of the
/// identity in every entry, det R > 0.
inline bool IsRigidTransform(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d R = X.linear();
  return X.matrix().allFinite() &&
         (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
         R.determinant() > 0.0;
}

}  // namespace sqgrasp::sim::internal
