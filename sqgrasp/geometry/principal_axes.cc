#include "sqgrasp/geometry/principal_axes.h"

#include <Eigen/Eigenvalues>
#include <stdexcept>

namespace sqgrasp {

PrincipalAxes ComputePrincipalAxes(const std::vector<Eigen::Vector3d>& points_W) {
  if (points_W.empty()) {
    throw std::invalid_argument("ComputePrincipalAxes(): no points; pass at least one point.");
  }
  PrincipalAxes out;
  for (const auto& p : points_W) out.mean += p;
  out.mean /= static_cast<double>(points_W.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points_W) cov += (p - out.mean) * (p - out.mean).transpose();
  cov /= static_cast<double>(points_W.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  out.variances = eig.eigenvalues();
  out.axes = eig.eigenvectors();  // columns by increasing eigenvalue
  return out;
}

bool IsCollinear(const PrincipalAxes& axes) {
  const Eigen::Vector3d& v = axes.variances;
  return v[1] < 1e-10 || v[1] < 1e-12 * v[2];
}

}  // namespace sqgrasp
