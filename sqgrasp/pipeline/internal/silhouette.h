#pragma once

#include <Eigen/Core>
#include <vector>

namespace sqgrasp::internal {

/// How far, in metres at the points' mean distance, `centre` lies outside the
/// silhouette of `points` seen from `sensor`: the bounding rectangle of their
/// viewing directions (a gnomonic projection onto the plane across the mean
/// direction). 0 inside it or for no points; infinity for a centre behind the
/// sensor.
double CentreOutsideSilhouette(const std::vector<Eigen::Vector3d>& points,
                               const Eigen::Vector3d& centre, const Eigen::Vector3d& sensor);

}  // namespace sqgrasp::internal
