#include "sqgrasp/fitting/fit.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/stopwatch.h"
#include "sqgrasp/fitting/initial_pose.h"
#include "sqgrasp/fitting/residual.h"
#include "sqgrasp/fitting/solver.h"

namespace sqgrasp {
namespace {

using Vector11d = Eigen::Matrix<double, 11, 1>;
using Matrix11d = Eigen::Matrix<double, 11, 11>;
constexpr int kMinPoints = 10;

// A superquadric under optimisation: shape, and pose X_WO = (R, t).
struct Model {
  ShapeVector shape;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

enum class TableConstraint { kNone, kContact, kAbove };

// Scratch buffers reused by every evaluation of one fit (the Jacobian of
// 1500 points is 130 kB: allocated per call it would go to the kernel).
struct Workspace {
  Eigen::VectorXd r;
  ResidualJacobian J;
  Eigen::VectorXd sqrt_w;
};

// One least-squares problem: points with per-point base weights, which
// parameters are free, bounds and the table constraint.
struct Problem {
  const std::vector<Eigen::Vector3d>* points = nullptr;
  const std::vector<double>* weights = nullptr;
  ResidualKind kind = ResidualKind::kRadial;
  double loss_scale = 0.0;  // Cauchy scale in residual units; 0: plain least squares
  bool full = true;
  ShapeVector lower, upper;
  const Plane* table = nullptr;
  TableConstraint constraint = TableConstraint::kNone;
  double constraint_weight = 0.0;
  Workspace* workspace = nullptr;  // owned by the caller, one per fit
};

struct LinearSystem {
  double cost = 0.0;
  Matrix11d H = Matrix11d::Zero();
  Vector11d g = Vector11d::Zero();
  int num_valid = 0;
};

// Lowest point of the model above the table (signed, metres).
double ClearanceAboveTable(const Model& m, const Plane& table) {
  return table.SignedDistance(m.t) - SuperellipsoidSupportO(m.shape.head<3>(), m.shape[3],
                                                            m.shape[4],
                                                            m.R.transpose() * (-table.normal()));
}

Model Perturb(const Model& m, const Vector11d& delta) {
  Model out = m;
  out.shape += delta.head<5>();
  out.t += delta.segment<3>(5);
  const Eigen::Vector3d w = delta.tail<3>();
  const double angle = w.norm();
  if (angle > 0) out.R = m.R * Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  return out;
}

// Robust cost and, when `system` is given, the IRLS-weighted normal equations.
// The table constraint is one extra residual; its Jacobian row comes from
// central differences (one scalar function of 11 parameters, negligible next
// to the point rows, which are analytic).
double Evaluate(const Problem& problem, const Model& m, LinearSystem* system) {
  Workspace& workspace = *problem.workspace;
  const auto& points = *problem.points;
  const double c2 = problem.loss_scale * problem.loss_scale;
  Eigen::VectorXd& r = workspace.r;
  ResidualJacobian& J = workspace.J;
  const int num_valid =
      EvaluateResidualsWithPose(problem.kind, m.shape, m.R, m.t, points, &r, system ? &J : nullptr);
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
    auto residual = [&](const Model& mm) {
      const double c = ClearanceAboveTable(mm, *problem.table);
      return problem.constraint == TableConstraint::kContact ? c : std::min(c, 0.0);
    };
    const double rc = residual(m);
    cost += 0.5 * wc * rc * rc;
    if (system) {
      Eigen::Matrix<double, 1, 11> jc = Eigen::Matrix<double, 1, 11>::Zero();
      const int n_free = problem.full ? 11 : 5;
      for (int k = 0; k < n_free; ++k) {
        // Central differences, one-sided where a shape parameter sits on a bound.
        const double h = 1e-7;
        double step_hi = h, step_lo = -h;
        if (k < 5) {
          step_hi = std::min(h, problem.upper[k] - m.shape[k]);
          step_lo = std::max(-h, problem.lower[k] - m.shape[k]);
        }
        Vector11d d = Vector11d::Zero();
        d[k] = step_hi;
        const double hi = residual(Perturb(m, d));
        d[k] = step_lo;
        const double lo = residual(Perturb(m, d));
        jc[k] = step_hi > step_lo ? (hi - lo) / (step_hi - step_lo) : 0.0;
      }
      H.noalias() += wc * jc.transpose() * jc;
      g += (wc * rc) * jc.transpose();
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

struct SolveSummary {
  FitTermination termination = FitTermination::kFailed;
  int iterations = 0;
  double cost = 0.0;
};

// Levenberg–Marquardt with Marquardt scaling and bound constraints on the
// shape parameters by projection with an active set. Hand-written rather than
// Ceres: on the same 11-parameter, 1,482-point problem from the same start,
// sqgrasp-bench-speed measured this loop 2.7–3.3× faster than Ceres 2.1 (one
// residual block for all points), with the same final cost (README).
SolveSummary SolveLm(const Problem& problem, Model* model, int max_iterations, double tolerance) {
  SolveSummary summary;
  const int n_free = problem.full ? 11 : 5;
  LinearSystem sys;
  Evaluate(problem, *model, &sys);
  if (sys.num_valid < kMinPoints) return summary;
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
      Model trial = Perturb(*model, delta);
      for (int k = 0; k < 5; ++k)
        trial.shape[k] = std::clamp(trial.shape[k], problem.lower[k], problem.upper[k]);
      LinearSystem trial_sys;
      Evaluate(problem, trial, &trial_sys);
      if (trial_sys.num_valid >= kMinPoints && std::isfinite(trial_sys.cost) &&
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

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const size_t k = static_cast<size_t>(q * static_cast<double>(values.size() - 1) + 0.5);
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

// Keeps points with at least `min_neighbors` others in their voxel and the 26
// around it. Voxel counts live in a small open-addressing table (measured
// several times faster than std::unordered_map for these 27 look-ups a point).
std::vector<Eigen::Vector3d> DensityFilter(const std::vector<Eigen::Vector3d>& points, double voxel,
                                           int min_neighbors) {
  size_t capacity = 64;
  while (capacity < 4 * points.size()) capacity *= 2;
  const size_t mask = capacity - 1;
  struct Slot {
    Eigen::Vector3i key;
    int count = 0;
  };
  std::vector<Slot> table(capacity);
  auto hash = [](const Eigen::Vector3i& k) {
    return static_cast<size_t>(k.x()) * 73856093u ^ static_cast<size_t>(k.y()) * 19349663u ^
           static_cast<size_t>(k.z()) * 83492791u;
  };
  auto find = [&](const Eigen::Vector3i& k) -> Slot& {
    for (size_t h = hash(k) & mask;; h = (h + 1) & mask) {
      if (table[h].count == 0 || table[h].key == k) return table[h];
    }
  };
  std::vector<Eigen::Vector3i> keys(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    keys[i] = (points[i] / voxel).array().floor().cast<int>();
    Slot& slot = find(keys[i]);
    slot.key = keys[i];
    ++slot.count;
  }
  std::vector<Eigen::Vector3d> kept;
  kept.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    int total = -1;  // not counting the point itself
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) total += find(keys[i] + Eigen::Vector3i(dx, dy, dz)).count;
    if (total >= min_neighbors) kept.push_back(points[i]);
  }
  return kept;
}

// The three assignments of a box's axes to the canonical axes (which box
// axis becomes the superquadric's z), as rotations of the box frame and the
// permuted half-extents.
std::array<std::pair<Eigen::Matrix3d, Eigen::Vector3d>, 3> AxisPermutations(
    const OrientedBox& box) {
  const Eigen::Matrix3d R = box.X_WB.linear();
  const Eigen::Vector3d h = box.half_extents;
  std::array<std::pair<Eigen::Matrix3d, Eigen::Vector3d>, 3> out;
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;  // cyclic: keeps a right-handed frame
    Eigen::Matrix3d P;
    P.col(0) = R.col(i);
    P.col(1) = R.col(j);
    P.col(2) = R.col(k);
    out[k] = {P, Eigen::Vector3d(h[i], h[j], h[k])};
  }
  return out;
}

std::string CheckPoints(const std::vector<Eigen::Vector3d>& points, const char* what) {
  std::ostringstream msg;
  if (static_cast<int>(points.size()) < kMinPoints) {
    msg << "FitSuperquadric(): cloud has " << points.size() << " " << what << "; at least "
        << kMinPoints << " are needed.";
    return msg.str();
  }
  const Eigen::Vector3d ev = ComputePrincipalAxes(points).variances;
  // Collinear: the second principal spread is below 10 µm (or negligible
  // against the first); a superquadric is undetermined then.
  if (ev[1] < 1e-10 || ev[1] < 1e-12 * ev[2]) {
    msg << "FitSuperquadric(): the " << points.size()
        << " points are collinear (second principal spread " << std::sqrt(std::max(ev[1], 0.0))
        << " m); a superquadric needs points spread in at least two directions.";
    return msg.str();
  }
  return "";
}

// Relative weight of the free-space term in the candidate score.
constexpr double kFreeSpaceWeight = 1.0;

// What the camera saw: the observed points projected on the image plane of
// a virtual pinhole at the sensor origin looking at their centroid, with the
// nearest depth per cell. A cell belongs to the silhouette when it or one of
// its 8 neighbours holds a point (closing the gaps between samples).
class FreeSpaceImage {
 public:
  FreeSpaceImage(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& origin)
      : origin_(origin) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : points) mean += p;
    mean /= static_cast<double>(points.size());
    axis_ = (mean - origin).normalized();
    if (!axis_.allFinite()) axis_ = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d helper =
        std::abs(axis_.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    ex_ = axis_.cross(helper).normalized();
    ey_ = axis_.cross(ex_);
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    std::vector<Eigen::Vector3d> projected;
    projected.reserve(points.size());
    for (const auto& p : points) {
      const Eigen::Vector3d uvd = Project(p);
      if (!(uvd.z() > 0)) continue;
      projected.push_back(uvd);
      lo = lo.cwiseMin(uvd.head<2>());
      hi = hi.cwiseMax(uvd.head<2>());
    }
    if (projected.size() < 3) return;
    const double area = std::max((hi - lo).prod(), 1e-12);
    cell_ = 1.5 * std::sqrt(area / static_cast<double>(projected.size()));
    cell_ = std::max(cell_, std::sqrt(area) / 128.0);  // at most ~130 cells a side
    origin_uv_ = lo - Eigen::Vector2d::Constant(2 * cell_);
    width_ = static_cast<int>((hi.x() - lo.x()) / cell_) + 5;
    height_ = static_cast<int>((hi.y() - lo.y()) / cell_) + 5;
    std::vector<double> depth(static_cast<size_t>(width_) * height_, kEmpty);
    for (const auto& uvd : projected) {
      const int i = Col(uvd.x()), j = Row(uvd.y());
      double& d = depth[static_cast<size_t>(j) * width_ + i];
      d = std::min(d, uvd.z());
    }
    depth_.assign(depth.size(), kEmpty);
    for (int j = 1; j + 1 < height_; ++j)
      for (int i = 1; i + 1 < width_; ++i) {
        double d = kEmpty;
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di)
            d = std::min(d, depth[static_cast<size_t>(j + dj) * width_ + i + di]);
        depth_[static_cast<size_t>(j) * width_ + i] = d;
      }
  }

  // True when the camera saw free space at p: p projects outside the
  // silhouette, or lies more than `tolerance` in front of the observed surface.
  bool SawFreeSpaceAt(const Eigen::Vector3d& p, double tolerance) const {
    if (depth_.empty()) return false;
    const Eigen::Vector3d uvd = Project(p);
    if (!(uvd.z() > 0)) return false;
    const double fi = (uvd.x() - origin_uv_.x()) / cell_, fj = (uvd.y() - origin_uv_.y()) / cell_;
    if (fi < 0 || fj < 0 || fi >= width_ || fj >= height_) return true;
    const double observed = depth_[static_cast<size_t>(fj) * width_ + static_cast<size_t>(fi)];
    if (observed == kEmpty) return true;
    return uvd.z() < observed - tolerance;
  }

  const Eigen::Vector3d& origin() const { return origin_; }

 private:
  static constexpr double kEmpty = std::numeric_limits<double>::infinity();
  // (u, v, depth): image-plane coordinates at unit depth and depth along the axis.
  Eigen::Vector3d Project(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - origin_;
    const double depth = d.dot(axis_);
    return Eigen::Vector3d(d.dot(ex_) / depth, d.dot(ey_) / depth, depth);
  }
  int Col(double u) const {
    return std::clamp(static_cast<int>((u - origin_uv_.x()) / cell_), 0, width_ - 1);
  }
  int Row(double v) const {
    return std::clamp(static_cast<int>((v - origin_uv_.y()) / cell_), 0, height_ - 1);
  }

  Eigen::Vector3d origin_;
  Eigen::Vector3d axis_ = Eigen::Vector3d::UnitZ(), ex_ = Eigen::Vector3d::UnitX(),
                  ey_ = Eigen::Vector3d::UnitY();
  Eigen::Vector2d origin_uv_ = Eigen::Vector2d::Zero();
  double cell_ = 1.0;
  int width_ = 0, height_ = 0;
  std::vector<double> depth_;
};

// Depth tolerance of the free-space tests, metres.
constexpr double kFreeSpaceDepthTolerance = 0.01;

// Samples of the free-space test: latitudes and longitudes of a fixed grid.
constexpr int kViolationEta = 16, kViolationOmega = 32;

// sign(v)·|v|^e for the grid, from precomputed log|v| (one exp, no pow).
void GridPowers(const std::vector<double>& log_abs, const std::vector<double>& sign, double e,
                std::vector<double>* out) {
  out->resize(log_abs.size());
  for (size_t k = 0; k < log_abs.size(); ++k) (*out)[k] = sign[k] * std::exp(e * log_abs[k]);
}

// log|cos|, log|sin| and their signs over the grid's angles (built once).
struct SurfaceGrid {
  std::vector<double> log_cos_eta, log_sin_eta, sign_sin_eta, ones_eta;
  std::vector<double> log_cos_omega, log_sin_omega, sign_cos_omega, sign_sin_omega;
  SurfaceGrid() {
    for (int i = 0; i < kViolationEta; ++i) {
      const double eta = -kPi / 2 + kPi * (i + 0.5) / kViolationEta;
      log_cos_eta.push_back(std::log(std::cos(eta)));  // cos > 0 inside the open range
      log_sin_eta.push_back(std::log(std::abs(std::sin(eta))));
      sign_sin_eta.push_back(eta < 0 ? -1.0 : 1.0);
      ones_eta.push_back(1.0);
    }
    for (int j = 0; j < kViolationOmega; ++j) {
      const double omega = -kPi + 2 * kPi * (j + 0.5) / kViolationOmega;
      log_cos_omega.push_back(std::log(std::abs(std::cos(omega))));
      log_sin_omega.push_back(std::log(std::abs(std::sin(omega))));
      sign_cos_omega.push_back(std::cos(omega) < 0 ? -1.0 : 1.0);
      sign_sin_omega.push_back(std::sin(omega) < 0 ? -1.0 : 1.0);
    }
  }
};

// Share of the model's camera-facing surface (a fixed 16 x 32 parametric grid,
// thesis eq. 3.5, normals by Barr's exponents 2 − e) that lies where the camera
// saw free space; samples below the table are hidden by it and not counted.
// For a convex model every facing point is visible, so a good model scores
// near 0. The grid is separable: 8 rows of powers instead of a pow per sample.
double SurfaceViolation(const Model& m, const FreeSpaceImage& image,
                        const Eigen::Vector3d& sensor_origin, const Plane* table) {
  static const SurfaceGrid grid;
  const double a1 = m.shape[0], a2 = m.shape[1], a3 = m.shape[2], e1 = m.shape[3], e2 = m.shape[4];
  std::vector<double> ce, se, cn, sn, cw, sw, cwn, swn;
  GridPowers(grid.log_cos_eta, grid.ones_eta, e1, &ce);
  GridPowers(grid.log_sin_eta, grid.sign_sin_eta, e1, &se);
  GridPowers(grid.log_cos_eta, grid.ones_eta, 2.0 - e1, &cn);
  GridPowers(grid.log_sin_eta, grid.sign_sin_eta, 2.0 - e1, &sn);
  GridPowers(grid.log_cos_omega, grid.sign_cos_omega, e2, &cw);
  GridPowers(grid.log_sin_omega, grid.sign_sin_omega, e2, &sw);
  GridPowers(grid.log_cos_omega, grid.sign_cos_omega, 2.0 - e2, &cwn);
  GridPowers(grid.log_sin_omega, grid.sign_sin_omega, 2.0 - e2, &swn);
  int facing = 0, violating = 0;
  for (int i = 0; i < kViolationEta; ++i) {
    for (int j = 0; j < kViolationOmega; ++j) {
      const Eigen::Vector3d p =
          m.R * Eigen::Vector3d(a1 * ce[i] * cw[j], a2 * ce[i] * sw[j], a3 * se[i]) + m.t;
      const Eigen::Vector3d n =
          m.R * Eigen::Vector3d(cn[i] * cwn[j] / a1, cn[i] * swn[j] / a2, sn[i] / a3);
      if (n.dot(sensor_origin - p) <= 0) continue;
      if (table && table->SignedDistance(p) < 0.005) continue;
      ++facing;
      violating += image.SawFreeSpaceAt(p, kFreeSpaceDepthTolerance);
    }
  }
  return facing > 0 ? static_cast<double>(violating) / facing : 0.0;
}

// Points with per-point weights: visible points, then (optionally) their
// reflections p' = 2c - p through a centre c, minus reflections that land
// where the camera saw free space (or below the table).
struct WeightedCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> weights;
};

WeightedCloud MakeCloud(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d* center,
                        const FreeSpaceImage& image, const Plane* table, bool check_free_space) {
  WeightedCloud cloud;
  cloud.points = points;
  cloud.weights.assign(points.size(), 1.0);
  if (!center) return cloud;
  for (const auto& p : points) {
    const Eigen::Vector3d q = 2.0 * *center - p;
    if (table && table->SignedDistance(q) < -0.005) continue;
    if (check_free_space && image.SawFreeSpaceAt(q, kFreeSpaceDepthTolerance)) continue;
    cloud.points.push_back(q);
    cloud.weights.push_back(1.0);
  }
  return cloud;
}

WeightedCloud Subsample(const WeightedCloud& cloud, size_t size, std::mt19937& rng) {
  if (size >= cloud.points.size()) return cloud;
  std::vector<size_t> order(cloud.points.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  WeightedCloud out;
  out.points.reserve(size);
  out.weights.reserve(size);
  for (size_t i = 0; i < size; ++i) {
    out.points.push_back(cloud.points[order[i]]);
    out.weights.push_back(cloud.weights[order[i]]);
  }
  return out;
}

// The least-squares problem the options describe (points, weights, loss
// scale and table constraint are set per stage).
Problem MakeProblem(const FitOptions& options, Workspace* workspace) {
  Problem problem;
  problem.workspace = workspace;
  problem.kind = options.residual;
  problem.full = options.mode == FitMode::kFull;
  problem.lower << options.min_semi_axis_m, options.min_semi_axis_m, options.min_semi_axis_m,
      options.min_exponent, options.min_exponent;
  problem.upper << options.max_semi_axis_m, options.max_semi_axis_m, options.max_semi_axis_m,
      options.max_exponent, options.max_exponent;
  return problem;
}

}  // namespace

const char* ToString(MirrorMode mode) {
  switch (mode) {
    case MirrorMode::kNone:
      return "none";
    case MirrorMode::kBoundingBox:
      return "bbox";
    case MirrorMode::kEstimated:
      return "estimated";
  }
  return "?";
}
const char* ToString(FitMode mode) { return mode == FitMode::kShape ? "shape" : "full"; }
const char* ToString(ResidualKind kind) {
  return kind == ResidualKind::kRadial ? "radial" : "solina";
}
const char* ToString(FitTermination termination) {
  switch (termination) {
    case FitTermination::kConverged:
      return "converged";
    case FitTermination::kMaxIterations:
      return "max_iterations";
    case FitTermination::kFailed:
      return "failed";
  }
  return "?";
}

std::string FitOptions::Validate() const {
  std::ostringstream msg;
  auto bad = [&](const char* name, double value, const char* rule) {
    msg << "FitOptions: " << name << " = " << value << " " << rule;
    return msg.str();
  };
  if (!(min_exponent >= kMinExponent && min_exponent < max_exponent &&
        max_exponent <= kMaxExponent))
    return bad("min_exponent", min_exponent,
               "and max_exponent must satisfy 0.1 <= min_exponent < max_exponent <= 2.");
  if (!(min_semi_axis_m >= kMinSemiAxis && min_semi_axis_m < max_semi_axis_m &&
        max_semi_axis_m <= kMaxSemiAxis))
    return bad("min_semi_axis_m", min_semi_axis_m,
               "and max_semi_axis_m must satisfy 1e-4 <= min < max <= 10 (metres).");
  if (!(loss_scale_m >= 0.0 && std::isfinite(loss_scale_m)))
    return bad("loss_scale_m", loss_scale_m, "must be finite and >= 0 (0 disables the loss).");
  if (subsample_size < 0) return bad("subsample_size", subsample_size, "must be >= 0.");
  if (max_iterations < 1) return bad("max_iterations", max_iterations, "must be >= 1.");
  if (screening_iterations < 1)
    return bad("screening_iterations", screening_iterations, "must be >= 1.");
  if (num_finalists < 1) return bad("num_finalists", num_finalists, "must be >= 1.");
  if (max_refine_iterations < 0)
    return bad("max_refine_iterations", max_refine_iterations, "must be >= 0.");
  if (!(function_tolerance > 0.0))
    return bad("function_tolerance", function_tolerance, "must be > 0.");
  if (!(outlier_voxel_m > 0.0) && outlier_min_neighbors > 0)
    return bad("outlier_voxel_m", outlier_voxel_m, "must be > 0 when the density filter is on.");
  if (!sensor_origin.allFinite())
    return bad("sensor_origin.norm()", sensor_origin.norm(), "must be finite.");
  if (!(below_table_margin_m >= 0.0) || !(table_contact_margin_m >= 0.0))
    return bad("below_table_margin_m", below_table_margin_m,
               "and table_contact_margin_m must be >= 0.");
  return "";
}

FitResult FitSuperquadric(const std::vector<Eigen::Vector3d>& input, const FitOptions& options) {
  const Stopwatch stopwatch;
  if (const std::string error = options.Validate(); !error.empty())
    throw std::invalid_argument("FitSuperquadric(): " + error);

  std::vector<Eigen::Vector3d> points;
  points.reserve(input.size());
  for (const auto& p : input)
    if (p.allFinite()) points.push_back(p);
  if (std::string error = CheckPoints(points, "finite points"); !error.empty())
    throw std::invalid_argument(error);
  const Plane* table = options.table ? &*options.table : nullptr;
  if (table) {
    std::vector<Eigen::Vector3d> above;
    for (const auto& p : points)
      if (table->SignedDistance(p) >= -options.below_table_margin_m) above.push_back(p);
    if (static_cast<int>(above.size()) < kMinPoints) {
      std::ostringstream msg;
      msg << "FitSuperquadric(): only " << above.size() << " of " << points.size()
          << " points lie above the table plane; check the plane's sign (its normal must point "
             "up, towards the camera) and offset.";
      throw std::invalid_argument(msg.str());
    }
    points.swap(above);
  }
  const int num_finite = static_cast<int>(points.size());
  if (options.outlier_min_neighbors > 0) {
    std::vector<Eigen::Vector3d> kept =
        DensityFilter(points, options.outlier_voxel_m, options.outlier_min_neighbors);
    // Sparse clouds (far objects) would lose everything: keep them whole.
    if (static_cast<int>(kept.size()) >= std::max(kMinPoints, num_finite / 2)) points.swap(kept);
  }
  if (std::string error = CheckPoints(points, "points after outlier removal"); !error.empty())
    throw std::invalid_argument(error);

  // Initial box, and whether the object rests on the table.
  TableConstraint constraint = TableConstraint::kNone;
  OrientedBox box;
  if (table) {
    std::vector<double> heights;
    heights.reserve(points.size());
    for (const auto& p : points) heights.push_back(table->SignedDistance(p));
    const double low = Quantile(heights, 0.01);
    const bool resting = low < options.table_contact_margin_m;
    constraint = resting ? TableConstraint::kContact : TableConstraint::kAbove;
    box = TableAlignedBox(points, *table, resting ? 0.0 : low, 1.0);
  } else {
    box = PcaBox(points);
  }
  const FreeSpaceImage free_space(points, options.sensor_origin);

  Workspace workspace;
  Problem problem = MakeProblem(options, &workspace);
  problem.table = table;
  problem.constraint = constraint;
  const double mean_axis = box.half_extents.mean();
  auto configure = [&](const WeightedCloud& cloud, const Model& m) {
    problem.points = &cloud.points;
    problem.weights = &cloud.weights;
    problem.constraint_weight = static_cast<double>(cloud.points.size());
    double scale = options.loss_scale_m;
    if (options.residual == ResidualKind::kSolina) {
      // Solina's residual near the surface is about 2 sqrt(a1 a2 a3) d / |p|.
      scale *= 2.0 * std::sqrt(m.shape.head<3>().prod()) / std::max(mean_axis, 1e-3);
    }
    problem.loss_scale = scale;
  };
  std::mt19937 rng(options.seed);
  const size_t sub_size = options.subsample_size > 0 ? options.subsample_size : points.size();
  const WeightedCloud visible = MakeCloud(points, nullptr, free_space, nullptr, false);
  const WeightedCloud visible_sub = Subsample(visible, sub_size, rng);
  int total_iterations = 0;
  // Score of a candidate: robust cost per visible point (in units of the loss
  // scale squared) plus the share of its camera-facing surface that lies where
  // the camera saw free space.
  auto score = [&](const Model& m) {
    configure(visible_sub, m);
    const double scale2 = std::max(problem.loss_scale * problem.loss_scale, 1e-12);
    const double cost =
        Evaluate(problem, m, nullptr) / (scale2 * static_cast<double>(visible_sub.points.size()));
    return cost + kFreeSpaceWeight * SurfaceViolation(m, free_space, options.sensor_origin, table);
  };
  auto solve = [&](const WeightedCloud& cloud, Model* m, int iterations) {
    configure(cloud, *m);
    const SolveSummary summary = SolveLm(problem, m, iterations, options.function_tolerance);
    total_iterations += summary.iterations;
    return summary;
  };

  // Stage 1: restarts over the axis assignments on a subsample. kBoundingBox
  // (the original method) fits visible points plus their reflection through
  // the visible points' box centre.
  WeightedCloud stage1 = visible;
  Eigen::Vector3d start_center = box.X_WB.translation();
  if (options.mirror == MirrorMode::kBoundingBox) {
    Eigen::Vector3d lo = points.front(), hi = points.front();
    for (const auto& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    start_center = 0.5 * (lo + hi);
    stage1 = MakeCloud(points, &start_center, free_space, nullptr, false);
  } else if (options.mirror == MirrorMode::kEstimated && options.mode == FitMode::kShape) {
    // The pose stays fixed in shape mode: mirror through the table-aware box
    // centre (or, without a table, the box centre moved back along the view).
    start_center = box.X_WB.translation();
    if (!table) {
      const Eigen::Vector3d view = (start_center - options.sensor_origin).normalized();
      const Eigen::Vector3d view_B = box.X_WB.linear().transpose() * view;
      start_center += view * box.half_extents.cwiseProduct(view_B.cwiseAbs()).sum();
    }
    stage1 = MakeCloud(points, &start_center, free_space, nullptr, false);
  }
  const WeightedCloud stage1_sub = Subsample(stage1, sub_size, rng);
  const auto permutations = AxisPermutations(box);
  // Starts: which box axis is the canonical z, and a 45-degree turn about it.
  std::vector<Model> starts;
  for (int k = 0; k < 3; ++k) {
    // Without restarts keep the box's own z axis (the table normal, or the
    // largest principal axis).
    if (!options.axis_restarts && k != 2) continue;
    for (int turn = 0; turn < (options.axis_restarts ? 2 : 1); ++turn) {
      const auto& [R, h] = permutations[k];
      Model m;
      m.t = start_center;
      Eigen::Vector3d axes = h;
      m.R = R;
      double e2 = 1.0;
      if (turn == 1) {
        m.R = R * Eigen::AngleAxisd(kPi / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        axes.head<2>().setConstant(h.head<2>().mean() * std::sqrt(2.0));
        e2 = 1.5;
      }
      m.shape << axes.cwiseMax(options.min_semi_axis_m).cwiseMin(options.max_semi_axis_m), 1.0,
          std::clamp(e2, options.min_exponent, options.max_exponent);
      starts.push_back(m);
    }
  }
  // Screening: a few iterations each, then the finalists run to convergence.
  std::vector<std::pair<double, Model>> screened;
  SolveSummary last;
  for (Model m : starts) {
    last = solve(stage1_sub, &m, options.screening_iterations);
    if (last.termination == FitTermination::kFailed) continue;
    screened.emplace_back(score(m), m);
  }
  std::sort(screened.begin(), screened.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  if (static_cast<int>(screened.size()) > options.num_finalists)
    screened.resize(std::max(options.num_finalists, 1));
  Model best;
  double best_score = std::numeric_limits<double>::infinity();
  for (auto& [unused, m] : screened) {
    last = solve(stage1_sub, &m, options.max_iterations);
    if (last.termination == FitTermination::kFailed) continue;
    const double sc = score(m);
    if (sc < best_score) {
      best_score = sc;
      best = m;
    }
  }
  if (!std::isfinite(best_score)) {
    throw std::invalid_argument(
        "FitSuperquadric(): the solver found no valid start for this cloud; check that the "
        "points are one object in metres.");
  }
  WeightedCloud final_cloud = stage1;

  // Stage 2 (kEstimated, full mode): a candidate true centre — with a table
  // the table-aware box centre (table contact, footprint), else the centre of
  // the best visible-only fit (behind the visible surface, from the model's
  // symmetry). Reflected points that would lie where the camera saw free
  // space are dropped; centre and shape are refined together on visible +
  // reflected points, and this candidate replaces the visible-only fit when it
  // explains the visible points and free space better. (With a table, also
  // trying the visible-fit centre gave the same 90 % of good fits on 100
  // benchmark views at a lower median IoU, 0.980 against 0.983, and 1.2 ms
  // more; that centre alone gave 86 %.)
  if (options.mirror == MirrorMode::kEstimated && options.mode == FitMode::kFull) {
    const Model visible_best = best;
    const std::vector<Eigen::Vector3d> centers = {table ? Eigen::Vector3d(box.X_WB.translation())
                                                        : visible_best.t};
    for (const Eigen::Vector3d& c : centers) {
      WeightedCloud mirrored = MakeCloud(points, &c, free_space, table, true);
      Model m = visible_best;
      m.t = c;
      const WeightedCloud sub = Subsample(mirrored, sub_size, rng);
      if (solve(sub, &m, options.max_iterations).termination == FitTermination::kFailed) continue;
      const double sc = score(m);
      if (sc < best_score) {
        best_score = sc;
        best = m;
        final_cloud = std::move(mirrored);
      }
    }
  }

  SolveSummary final_summary = last;
  if (options.max_refine_iterations > 0 && final_cloud.points.size() > sub_size) {
    final_summary = solve(final_cloud, &best, options.max_refine_iterations);
  }
  configure(final_cloud, best);
  final_summary.cost = Evaluate(problem, best, nullptr);
  const WeightedCloud& cloud = final_cloud;

  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  // Re-orthonormalise the accumulated rotation.
  X_WO.linear() = Eigen::Quaterniond(best.R).normalized().toRotationMatrix();
  X_WO.translation() = best.t;
  FitResult result{Superquadric(best.shape.head<3>(), best.shape[3], best.shape[4], X_WO), {}};
  Eigen::VectorXd radial;
  EvaluateResidualsWithPose(ResidualKind::kRadial, best.shape, X_WO.linear(), X_WO.translation(),
                            points, &radial, nullptr);
  const double sum_sq = radial.array().isNaN().select(0.0, radial.array().square()).sum();
  FitSummary& s = result.summary;
  s.termination = final_summary.termination;
  s.message = final_summary.termination == FitTermination::kConverged
                  ? "cost decrease below function_tolerance"
                  : "reached the iteration limit";
  s.iterations = total_iterations;
  s.final_cost = final_summary.cost / static_cast<double>(cloud.points.size());
  s.rms_radial_m = std::sqrt(sum_sq / static_cast<double>(points.size()));
  s.num_points = static_cast<int>(points.size());
  s.num_outliers_removed = num_finite - static_cast<int>(points.size());
  s.time_ms = stopwatch.ElapsedMs();
  return result;
}

FitResult SolveFromStart(const std::vector<Eigen::Vector3d>& points, const Superquadric& start,
                         const FitOptions& options) {
  const Stopwatch stopwatch;
  Workspace workspace;
  Problem problem = MakeProblem(options, &workspace);
  problem.points = &points;
  problem.loss_scale = options.loss_scale_m;
  Model m;
  m.shape << start.semi_axes(), start.e1(), start.e2();
  m.R = start.X_WO().linear();
  m.t = start.center_W();
  const SolveSummary summary =
      SolveLm(problem, &m, options.max_iterations, options.function_tolerance);
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::Quaterniond(m.R).normalized().toRotationMatrix();
  X_WO.translation() = m.t;
  FitResult result{Superquadric(m.shape.head<3>(), m.shape[3], m.shape[4], X_WO), {}};
  result.summary.termination = summary.termination;
  result.summary.iterations = summary.iterations;
  result.summary.final_cost = summary.cost / static_cast<double>(points.size());
  result.summary.num_points = static_cast<int>(points.size());
  result.summary.time_ms = stopwatch.ElapsedMs();
  return result;
}

}  // namespace sqgrasp
