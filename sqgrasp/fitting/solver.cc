#include "sqgrasp/fitting/solver.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "sqgrasp/common/stopwatch.h"
#include "sqgrasp/fitting/internal/least_squares.h"

namespace sqgrasp {
namespace internal {
namespace {

// Lowest point of the model above the table (signed, metres).
double ClearanceAboveTable(const FitModel& m, const Plane& table) {
  return table.SignedDistance(m.p_WO) -
         SuperellipsoidSupportO(m.shape.head<3>(), m.shape[3], m.shape[4],
                                m.R_WO.transpose() * (-table.normal()));
}

// The table constraint's residual and its Jacobian row by central
// differences (one scalar function of 11 parameters, negligible next to the
// point rows, which are analytic), one-sided where a shape parameter sits on
// a bound.
double TableResidual(const FitProblem& problem, const FitModel& m) {
  const double c = ClearanceAboveTable(m, *problem.table);
  return problem.constraint == TableConstraint::kContact ? c : std::min(c, 0.0);
}

Eigen::Matrix<double, 1, 11> TableResidualRow(const FitProblem& problem, const FitModel& m) {
  Eigen::Matrix<double, 1, 11> J_c = Eigen::Matrix<double, 1, 11>::Zero();
  const int n_free = problem.full ? 11 : 5;
  for (int k = 0; k < n_free; ++k) {
    const double h = 1e-7;
    double step_hi = h, step_lo = -h;
    if (k < 5) {
      step_hi = std::min(h, problem.upper[k] - m.shape[k]);
      step_lo = std::max(-h, problem.lower[k] - m.shape[k]);
    }
    Vector11d d = Vector11d::Zero();
    d[k] = step_hi;
    const double hi = TableResidual(problem, Perturb(m, d));
    d[k] = step_lo;
    const double lo = TableResidual(problem, Perturb(m, d));
    J_c[k] = step_hi > step_lo ? (hi - lo) / (step_hi - step_lo) : 0.0;
  }
  return J_c;
}

}  // namespace

FitProblem MakeFitProblem(const FitOptions& options, FitWorkspace* workspace) {
  FitProblem problem;
  problem.workspace = workspace;
  problem.kind = options.residual;
  problem.full = options.mode == FitMode::kFull;
  problem.lower << options.min_semi_axis_m, options.min_semi_axis_m, options.min_semi_axis_m,
      options.min_exponent, options.min_exponent;
  problem.upper << options.max_semi_axis_m, options.max_semi_axis_m, options.max_semi_axis_m,
      options.max_exponent, options.max_exponent;
  return problem;
}

FitModel Perturb(const FitModel& m, const Vector11d& delta) {
  FitModel out = m;
  out.shape += delta.head<5>();
  out.p_WO += delta.segment<3>(5);
  const Eigen::Vector3d w = delta.tail<3>();
  const double angle = w.norm();
  if (angle > 0) out.R_WO = m.R_WO * Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  return out;
}

double EvaluateCost(const FitProblem& problem, const FitModel& m, LinearSystem* system) {
  FitWorkspace& workspace = *problem.workspace;
  const auto& points = *problem.points_W;
  const double c2 = problem.loss_scale * problem.loss_scale;
  Eigen::VectorXd& r = workspace.r;
  ResidualJacobian& J = workspace.J;
  const int num_valid = EvaluateResidualsWithPose(problem.kind, m.shape, m.R_WO, m.p_WO, points, &r,
                                                  system ? &J : nullptr);
  // IRLS: the Cauchy loss rho(s) = c^2 log(1 + s/c^2) weights each row by
  // rho'(s) = 1 / (1 + s/c^2); rows are scaled by sqrt(weight) for one GEMM.
  const Eigen::ArrayXd invalid = r.array().isNaN().cast<double>();
  r = (invalid > 0).select(0.0, r.array()).matrix();
  Eigen::ArrayXd base = Eigen::ArrayXd::Ones(r.size());
  if (problem.weights) base = Eigen::Map<const Eigen::ArrayXd>(problem.weights->data(), r.size());
  base *= 1.0 - invalid;
  const Eigen::ArrayXd s = r.array().square();
  double cost;
  Eigen::VectorXd& sqrt_w = workspace.sqrt_w;
  if (c2 > 0) {
    cost = 0.5 * c2 * (base * (s / c2).log1p()).sum();
    sqrt_w = (base / (1.0 + s / c2)).sqrt().matrix();
  } else {
    cost = 0.5 * (base * s).sum();
    sqrt_w = base.sqrt().matrix();
  }
  Matrix11d H = Matrix11d::Zero();
  Vector11d g = Vector11d::Zero();
  if (system) {
    const int n_free = problem.full ? 11 : 5;
    if (n_free < 11) J.rightCols(11 - n_free).setZero();
    J.array().colwise() *= sqrt_w.array();
    H.noalias() = J.transpose() * J;
    g.noalias() = J.transpose() * sqrt_w.cwiseProduct(r);
  }
  if (problem.table && problem.constraint != TableConstraint::kNone) {
    const double wc = problem.constraint_weight;
    const double rc = TableResidual(problem, m);
    cost += 0.5 * wc * rc * rc;
    if (system) {
      const Eigen::Matrix<double, 1, 11> J_c = TableResidualRow(problem, m);
      H.noalias() += wc * J_c.transpose() * J_c;
      g += (wc * rc) * J_c.transpose();
    }
  }
  if (system) {
    system->H = H;
    system->g = g;
    system->cost = cost;
    system->num_valid = num_valid;
  }
  return cost;
}

// Levenberg–Marquardt with Marquardt scaling and bound constraints on the
// shape parameters by projection with an active set. Hand-written rather than
// Ceres: on the same 11-parameter, 1,482-point problem from the same start,
// sqgrasp-bench-speed measured this loop 2.7–3.3× faster than Ceres 2.1 (one
// residual block for all points), with the same final cost (README).
SolveSummary SolveLm(const FitProblem& problem, FitModel* model, int max_iterations,
                     double tolerance) {
  SolveSummary summary;
  const int n_free = problem.full ? 11 : 5;
  LinearSystem sys;
  EvaluateCost(problem, *model, &sys);
  if (sys.num_valid < kMinFitPoints) return summary;
  double lambda = 1e-3;
  summary.termination = FitTermination::kMaxIterations;
  for (int iter = 0; iter < max_iterations; ++iter) {
    summary.iterations = iter + 1;
    // Free set: parameters at a bound whose descent direction leaves the box are held.
    std::array<bool, 11> free{};
    for (int k = 0; k < n_free; ++k) {
      free[k] = true;
      if (k < 5) {
        const double x = model->shape[k];
        if (x <= problem.lower[k] + 1e-12 && sys.g[k] > 0) free[k] = false;
        if (x >= problem.upper[k] - 1e-12 && sys.g[k] < 0) free[k] = false;
      }
    }
    std::vector<int> idx;
    for (int k = 0; k < n_free; ++k)
      if (free[k]) idx.push_back(k);
    const int m = static_cast<int>(idx.size());
    if (m == 0) {
      summary.termination = FitTermination::kConverged;
      break;
    }
    Eigen::MatrixXd A(m, m);
    Eigen::VectorXd b(m);
    for (int i = 0; i < m; ++i) {
      b[i] = -sys.g[idx[i]];
      for (int j = 0; j < m; ++j) A(i, j) = sys.H(idx[i], idx[j]);
    }
    bool accepted = false;
    for (int attempt = 0; attempt < 12 && !accepted; ++attempt) {
      Eigen::MatrixXd damped = A;
      for (int i = 0; i < m; ++i) damped(i, i) += lambda * std::max(A(i, i), 1e-12);
      const Eigen::VectorXd step = damped.ldlt().solve(b);
      Vector11d delta = Vector11d::Zero();
      for (int i = 0; i < m; ++i) delta[idx[i]] = step[i];
      FitModel trial = Perturb(*model, delta);
      for (int k = 0; k < 5; ++k)
        trial.shape[k] = std::clamp(trial.shape[k], problem.lower[k], problem.upper[k]);
      LinearSystem trial_sys;
      EvaluateCost(problem, trial, &trial_sys);
      if (trial_sys.num_valid >= kMinFitPoints && std::isfinite(trial_sys.cost) &&
          trial_sys.cost < sys.cost) {
        const double decrease = (sys.cost - trial_sys.cost) / std::max(sys.cost, 1e-300);
        *model = trial;
        sys = trial_sys;
        lambda = std::max(lambda / 3.0, 1e-9);
        accepted = true;
        if (decrease < tolerance) {
          summary.termination = FitTermination::kConverged;
          summary.cost = sys.cost;
          return summary;
        }
      } else {
        lambda *= 4.0;
      }
    }
    if (!accepted) {  // no descent at any damping: a minimum to working precision
      summary.termination = FitTermination::kConverged;
      break;
    }
  }
  summary.cost = sys.cost;
  return summary;
}

}  // namespace internal

FitResult SolveFromStart(const std::vector<Eigen::Vector3d>& points, const Superquadric& start,
                         const FitOptions& options) {
  const Stopwatch stopwatch;
  internal::FitWorkspace workspace;
  internal::FitProblem problem = internal::MakeFitProblem(options, &workspace);
  problem.points_W = &points;
  problem.loss_scale = options.loss_scale_m;
  internal::FitModel m;
  m.shape << start.semi_axes(), start.e1(), start.e2();
  m.R_WO = start.X_WO().linear();
  m.p_WO = start.center_W();
  const internal::SolveSummary summary =
      internal::SolveLm(problem, &m, options.max_iterations, options.function_tolerance);
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::Quaterniond(m.R_WO).normalized().toRotationMatrix();
  X_WO.translation() = m.p_WO;
  FitResult result{Superquadric(m.shape.head<3>(), m.shape[3], m.shape[4], X_WO), {}};
  result.summary.termination = summary.termination;
  result.summary.iterations = summary.iterations;
  result.summary.final_cost = summary.cost / static_cast<double>(points.size());
  result.summary.num_points = static_cast<int>(points.size());
  result.summary.time_ms = stopwatch.ElapsedMs();
  return result;
}

}  // namespace sqgrasp
