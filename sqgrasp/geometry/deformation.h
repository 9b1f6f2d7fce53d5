#pragma once

#include <Eigen/Core>

namespace sqgrasp {

/// Linear tapering along z (thesis eq. 3.19): x' = (tx z/a3 + 1) x,
/// y' = (ty z/a3 + 1) y, z' = z, in the canonical frame O. tx, ty in [−1, 1].
struct Tapering {
  double tx = 0.0;
  double ty = 0.0;
};

/// Circular bending of the z axis (Barr 1984; thesis eq. 3.20–3.22 with the
/// corrected z term of DESIGN.md §9) in the plane at angle alpha about z, with
/// curvature k (1/m, k > 0; k -> 0 is no bending).
struct Bending {
  double k = 1e-9;
  double alpha = 0.0;
};

/// Applies tapering to a canonical point; a3 is the superquadric's z semi-axis.
/// @throws std::invalid_argument for |tx| or |ty| > 1 or a3 <= 0.
Eigen::Vector3d ApplyTapering(const Eigen::Vector3d& p_O, const Tapering& t, double a3);
/// Inverse of ApplyTapering (exact where the taper factor is non-zero).
Eigen::Vector3d InvertTapering(const Eigen::Vector3d& p_O, const Tapering& t, double a3);

/// Applies bending to a canonical point.
/// @throws std::invalid_argument for k <= 0 or non-finite parameters.
Eigen::Vector3d ApplyBending(const Eigen::Vector3d& p_O, const Bending& b);
/// Inverse of ApplyBending for points within the bending radius (|r| < 1/k).
Eigen::Vector3d InvertBending(const Eigen::Vector3d& p_O, const Bending& b);

}  // namespace sqgrasp
