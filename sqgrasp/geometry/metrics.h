#pragma once

#include "sqgrasp/geometry/superquadric.h"

namespace sqgrasp {

/// Volumetric intersection over union of two superquadrics, in [0, 1].
/// |A ∩ B| is estimated on a regular grid of samples_per_axis^3 cell centres
/// in the canonical bounding box of the smaller-volume shape; |A| and |B| are
/// the closed-form volumes. Deterministic; absolute error about
/// 1/samples_per_axis of the intersection's boundary share.
/// @throws std::invalid_argument for samples_per_axis < 4.
double VolumetricIoU(const Superquadric& a, const Superquadric& b, int samples_per_axis = 48);

/// Symmetric Chamfer distance between the two surfaces, metres: the mean of
/// (mean over A's samples of the distance to the nearest of B's samples) and
/// the same from B to A, with equal-distance surface samples spaced
/// `spacing_m` apart (Pilu–Fisher). Spacing adds a bias of at most about
/// spacing_m / 4.
/// @throws std::invalid_argument for spacing_m <= 0, or a spacing that needs
/// more than SampleEqualDistance's default cap of samples for either shape.
double ChamferDistance(const Superquadric& a, const Superquadric& b, double spacing_m = 0.001);

}  // namespace sqgrasp
