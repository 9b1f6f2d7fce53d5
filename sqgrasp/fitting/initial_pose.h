#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/geometry/polygon.h"
#include "sqgrasp/geometry/principal_axes.h"

namespace sqgrasp {

/// A rectangle in the plane: centre, unit direction of its first side, and
/// half-lengths along that side and the perpendicular one (counter-clockwise).
struct Rectangle2d {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d axis = Eigen::Vector2d::UnitX();
  Eigen::Vector2d half_extents = Eigen::Vector2d::Zero();
  double Area() const { return 4.0 * half_extents.x() * half_extents.y(); }
};

/// Minimum-area enclosing rectangle of 2D points, exact: one side of the
/// optimum lies on a hull edge (Freeman & Shapira 1975), so every edge of the
/// hull is tried as a caliper direction.
/// @throws std::invalid_argument for an empty input.
Rectangle2d MinAreaRectangle(const std::vector<Eigen::Vector2d>& points);

/// An oriented box: pose X_WB of its centre frame and half-extents along B's axes.
struct OrientedBox {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();
};

/// Box resting on the table that holds the points: B's +z is the table normal,
/// its yaw and footprint the minimum-area rectangle of the points projected on
/// the table, its height from `bottom` to the highest point (heights above
/// the table, metres). `top_quantile` in (0, 1] picks a robust top height.
OrientedBox TableAlignedBox(const std::vector<Eigen::Vector3d>& points_W, const Plane& table_W,
                            double bottom, double top_quantile = 1.0);

/// Box along the principal axes of the points (PCA, thesis eq. 3.55–3.56),
/// centred on the middle of the extents, axes sorted by increasing variance.
OrientedBox PcaBox(const std::vector<Eigen::Vector3d>& points_W);

}  // namespace sqgrasp
