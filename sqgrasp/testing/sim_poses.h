#pragma once

#include <Eigen/Geometry>

namespace sqgrasp::test {

/// A pure translation (an object's pose on the table, a base pose).
inline Eigen::Isometry3d Translation(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

/// A top-down grasp at p_W: approach −z of W, closing along y of W (the
/// simulator's tests).
inline Eigen::Isometry3d TopDownGrasp(const Eigen::Vector3d& p_W) {
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  X_WG.linear().col(2) = -Eigen::Vector3d::UnitZ();
  X_WG.linear().col(1) = Eigen::Vector3d::UnitY();
  X_WG.linear().col(0) = X_WG.linear().col(1).cross(X_WG.linear().col(2));
  X_WG.translation() = p_W;
  return X_WG;
}

}  // namespace sqgrasp::test
