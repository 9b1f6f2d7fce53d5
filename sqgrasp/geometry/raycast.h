#pragma once

#include <Eigen/Core>
#include <optional>

#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/geometry/superquadric.h"

namespace sqgrasp {

/// First intersection t > t_min of the ray origin + t·direction with the
/// superquadric's surface, all in W; `direction` need not be unit (t is in
/// units of |direction|). Exact to about 1e-9 m: the gauge F^(e1/2) is convex
/// along the ray, so its minimum is bracketed by golden-section search and the
/// entry point by bisection. std::nullopt when the ray misses.
std::optional<double> IntersectRay(const Superquadric& sq, const Eigen::Vector3d& origin_W,
                                   const Eigen::Vector3d& direction_W, double t_min = 0.0);

/// First intersection t > t_min of the ray with the plane; std::nullopt when
/// the ray is parallel to it or the hit is behind t_min.
std::optional<double> IntersectRay(const Plane& plane, const Eigen::Vector3d& origin_W,
                                   const Eigen::Vector3d& direction_W, double t_min = 0.0);

}  // namespace sqgrasp
