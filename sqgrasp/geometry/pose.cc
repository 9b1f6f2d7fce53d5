#include "sqgrasp/geometry/pose.h"

namespace sqgrasp {

bool IsRigidTransform(const Eigen::Isometry3d& X, double tolerance) {
  const Eigen::Matrix3d R = X.linear();
  return X.matrix().allFinite() &&
         (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= tolerance &&
         R.determinant() > 0.0 &&
         (X.matrix().row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() == 0.0;
}

Eigen::Vector4d QuaternionWxyz(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
}

}  // namespace sqgrasp
