#pragma once

#include <Eigen/Geometry>

namespace sqgrasp {

/// Whether X is a finite rigid transform: a rotation whose columns are
/// orthonormal to within `tolerance` (every entry of RᵀR − I) with
/// determinant +1, and the bottom row (0, 0, 0, 1).
bool IsRigidTransform(const Eigen::Isometry3d& X, double tolerance = 1e-6);

/// The unit quaternion [w, x, y, z] of a rotation (DESIGN.md §2), with
/// w >= 0: q and −q are the same rotation, and every output picks the same
/// one.
Eigen::Vector4d QuaternionWxyz(const Eigen::Matrix3d& R);

}  // namespace sqgrasp
