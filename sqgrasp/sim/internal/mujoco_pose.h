#pragma once

// Not installed: poses to and from MuJoCo's arrays (quaternions w x y z, a
// free joint's 7 qpos values: position, then orientation).

#include <Eigen/Geometry>
#include <array>

namespace sqgrasp::sim::internal {

/// The unit quaternion of R in MuJoCo's order w x y z.
inline std::array<double, 4> ToMjQuat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return {q.w(), q.x(), q.y(), q.z()};
}

/// The rotation of MuJoCo's quaternion q[0..3] (w x y z), normalised.
inline Eigen::Quaterniond FromMjQuat(const double* q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
}

/// The pose of a free joint's body from its 7 qpos values.
inline Eigen::Isometry3d FreePose(const double* qpos) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(qpos[0], qpos[1], qpos[2]);
  X.linear() = FromMjQuat(qpos + 3).toRotationMatrix();
  return X;
}

/// Writes X as a free joint's 7 qpos values.
inline void SetFreePose(const Eigen::Isometry3d& X, double* qpos) {
  const std::array<double, 4> q = ToMjQuat(X.linear());
  for (int k = 0; k < 3; ++k) qpos[k] = X.translation()[k];
  for (int k = 0; k < 4; ++k) qpos[3 + k] = q[k];
}

}  // namespace sqgrasp::sim::internal
