#pragma once

#include <Eigen/Core>
#include <vector>

#include "sqgrasp/fitting/fit.h"

namespace sqgrasp {

/// Shape parameters (a1, a2, a3, e1, e2) of the least-squares stage.
using ShapeVector = Eigen::Matrix<double, 5, 1>;

/// One point's residual and its derivatives with respect to the point in the
/// canonical frame (J_r_pO) and the shape parameters (J_r_shape). Powers are
/// evaluated as exp(p·log|x|): no 0^negative, and points whose log terms could
/// overflow fall back to log-sum-exp.
struct PointResidual {
  double r = 0.0;
  Eigen::RowVector3d J_r_pO = Eigen::RowVector3d::Zero();
  Eigen::Matrix<double, 1, 5> J_r_shape = Eigen::Matrix<double, 1, 5>::Zero();
  /// False at the centre, where the radial residual has no direction.
  bool valid = false;
};

/// Residual of a point p_O (canonical frame) for shape `shape`:
/// kRadial: |p|(1 − F^(−e1/2)) (metres); kSolina: sqrt(a1 a2 a3)(F^e1 − 1).
PointResidual EvaluateResidual(ResidualKind kind, const ShapeVector& shape,
                               const Eigen::Vector3d& p_O);

/// Residual of a world point p_W for the superquadric with shape `shape` and
/// pose X_WO = (R_WO, p_WO), with its Jacobian row over the 11 parameters
/// [a1 a2 a3 e1 e2 | p_WO | w], where w is a right perturbation of the
/// rotation, R_WO Exp(w). J_r_params is left untouched when invalid.
PointResidual EvaluateResidualWithPose(ResidualKind kind, const ShapeVector& shape,
                                       const Eigen::Matrix3d& R_WO, const Eigen::Vector3d& p_WO,
                                       const Eigen::Vector3d& p_W,
                                       Eigen::Matrix<double, 1, 11>* J_r_params);

/// The same for many world points at once (shape constants hoisted): fills
/// r (NaN where invalid) and, when J is given, one Jacobian row per point
/// (zero where invalid). Returns the number of valid points.
/// Evaluated on whole arrays with the shape constants hoisted: this is the
/// solver's hot loop.
using ResidualJacobian = Eigen::Matrix<double, Eigen::Dynamic, 11>;
int EvaluateResidualsWithPose(ResidualKind kind, const ShapeVector& shape,
                              const Eigen::Matrix3d& R_WO, const Eigen::Vector3d& p_WO,
                              const std::vector<Eigen::Vector3d>& points_W, Eigen::VectorXd* r,
                              ResidualJacobian* J);

}  // namespace sqgrasp
