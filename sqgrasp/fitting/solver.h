#pragma once

#include <Eigen/Core>
#include <vector>

#include "sqgrasp/fitting/fit.h"

namespace sqgrasp {

/// One Levenberg–Marquardt solve of all 11 parameters (options.mode = kFull)
/// or the 5 shape parameters (kShape) on `points` from `start`, with the
/// options' residual, loss, bounds and iteration limit (max_iterations); no
/// restarts, mirroring, subsampling or table. This is the inner solver of
/// FitSuperquadric, exposed for the solver benchmark (own LM against Ceres).
FitResult SolveFromStart(const std::vector<Eigen::Vector3d>& points, const Superquadric& start,
                         const FitOptions& options);

}  // namespace sqgrasp
