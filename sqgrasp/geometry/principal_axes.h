#pragma once

#include <Eigen/Core>
#include <vector>

namespace sqgrasp {

/// Principal axes of points (thesis eq. 3.55–3.56): the centroid, the
/// covariance eigenvalues (m², increasing) and the eigenvectors as columns.
struct PrincipalAxes {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d variances = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
};
/// @throws std::invalid_argument for an empty input.
PrincipalAxes ComputePrincipalAxes(const std::vector<Eigen::Vector3d>& points_W);

/// Whether the points lie on a line: their second principal spread (the
/// square root of the middle variance) is below 10 µm, or negligible (a
/// millionth) against the first. Such points determine no surface.
bool IsCollinear(const PrincipalAxes& axes);

}  // namespace sqgrasp
