#pragma once

// Not installed: the least-squares machinery shared by the fit driver
// (fit.cc) and the single-start solver (solver.cc).

#include <Eigen/Core>
#include <vector>

#include "sqgrasp/fitting/fit.h"
#include "sqgrasp/fitting/residual.h"
#include "sqgrasp/geometry/plane.h"

namespace sqgrasp::internal {

using Vector11d = Eigen::Matrix<double, 11, 1>;
using Matrix11d = Eigen::Matrix<double, 11, 11>;

/// Fewer valid points than this and a fit is undetermined.
inline constexpr int kMinFitPoints = 10;

/// A superquadric under optimisation: shape, and pose X_WO = (R_WO, p_WO).
struct FitModel {
  ShapeVector shape;
  Eigen::Matrix3d R_WO = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_WO = Eigen::Vector3d::Zero();
};

/// How the model is held to the table: not at all, in contact (its lowest
/// point on the plane), or only above it.
enum class TableConstraint { kNone, kContact, kAbove };

/// Scratch buffers reused by every evaluation of one fit (the Jacobian of
/// 1500 points is 130 kB: allocated per call it would go to the kernel).
struct FitWorkspace {
  Eigen::VectorXd r;
  ResidualJacobian J;
  Eigen::VectorXd sqrt_w;
};

/// One least-squares problem: points with per-point base weights, which
/// parameters are free, bounds and the table constraint.
struct FitProblem {
  const std::vector<Eigen::Vector3d>* points_W = nullptr;
  const std::vector<double>* weights = nullptr;
  ResidualKind kind = ResidualKind::kRadial;
  double loss_scale = 0.0;  ///< Cauchy scale in residual units; 0: plain least squares
  bool full = true;
  ShapeVector lower, upper;
  const Plane* table = nullptr;
  TableConstraint constraint = TableConstraint::kNone;
  double constraint_weight = 0.0;
  FitWorkspace* workspace = nullptr;  ///< owned by the caller, one per fit
};

/// The problem the options describe (residual, free parameters, bounds);
/// points, weights, loss scale and table constraint are set per stage.
FitProblem MakeFitProblem(const FitOptions& options, FitWorkspace* workspace);

/// The model moved by `delta` = [shape | p_WO | w], w a right perturbation
/// of the rotation, R_WO Exp(w).
FitModel Perturb(const FitModel& model, const Vector11d& delta);

/// The IRLS-weighted normal equations at a model.
struct LinearSystem {
  double cost = 0.0;
  Matrix11d H = Matrix11d::Zero();
  Vector11d g = Vector11d::Zero();
  int num_valid = 0;
};

/// Robust cost of the model and, when `system` is given, the normal
/// equations (analytic point rows; the table constraint's row by central
/// differences).
double EvaluateCost(const FitProblem& problem, const FitModel& model, LinearSystem* system);

/// Why SolveLm stopped, after how many iterations, at what cost.
struct SolveSummary {
  FitTermination termination = FitTermination::kFailed;
  int iterations = 0;
  double cost = 0.0;
};

/// Levenberg–Marquardt from *model, at most max_iterations, stopping when
/// the relative cost decrease falls below `tolerance`; kFailed when fewer
/// than kMinFitPoints residuals are valid at the start.
SolveSummary SolveLm(const FitProblem& problem, FitModel* model, int max_iterations,
                     double tolerance);

}  // namespace sqgrasp::internal
