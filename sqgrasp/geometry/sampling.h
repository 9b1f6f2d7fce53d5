#pragma once

#include <Eigen/Core>
#include <vector>

#include "sqgrasp/geometry/superquadric.h"

namespace sqgrasp {

/// Points on the surface from a regular (eta, omega) grid of the parametric
/// form (thesis eq. 3.5, signed powers), in W. n_eta >= 2 latitudes including
/// both poles, n_omega >= 3 longitudes; each pole is one point, so there are
/// 2 + (n_eta − 2)·n_omega points. Dense at the edges for small exponents.
/// @throws std::invalid_argument for too few samples.
std::vector<Eigen::Vector3d> SampleParametric(const Superquadric& sq, int n_eta, int n_omega);

/// Angles in [0, pi/2] that sample the first quadrant of the superellipse
/// x = a cos^e t, y = b sin^e t at roughly equal arc length `spacing`
/// (Pilu & Fisher 1995; thesis eq. 3.14–3.16 with the corrected end-point
/// steps of DESIGN.md §9). Always contains 0 and pi/2; ascending.
/// @throws std::invalid_argument for non-positive spacing or semi-axes.
std::vector<double> SuperellipseEqualDistanceAngles(double a, double b, double e, double spacing);

/// Points on the whole surface, in W, spaced roughly `spacing_m` apart
/// (Pilu–Fisher equal-distance sampling applied to both superellipses of the
/// spherical product, all eight octants).
/// @throws std::invalid_argument for spacing_m <= 0 or a spacing so small that
/// more than `max_points` points would result.
std::vector<Eigen::Vector3d> SampleEqualDistance(const Superquadric& sq, double spacing_m,
                                                 int max_points = 2'000'000);

}  // namespace sqgrasp
