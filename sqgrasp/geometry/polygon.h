#pragma once

#include <Eigen/Core>
#include <vector>

namespace sqgrasp {

/// Convex hull of 2D points, counter-clockwise, without collinear points
/// (Andrew's monotone chain). Fewer than 3 distinct points give them back.
std::vector<Eigen::Vector2d> ConvexHull2d(std::vector<Eigen::Vector2d> points);

/// Whether p lies inside or on a counter-clockwise convex polygon (as made by
/// ConvexHull2d). Polygons of fewer than 3 vertices contain nothing.
bool ConvexPolygonContains(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p);

}  // namespace sqgrasp
