// sqgrasp-bench-speed: speed of the fitting module (DESIGN.md §4, §7), in
// Google Benchmark.
//
//   BM_FitSuperquadric/<points>  FitSuperquadric() with default options and the
//       view's table plane, on single synthetic views (σ = 2 mm depth noise)
//       of about <points> object points. 16 seeded views per size (the same
//       16 shapes and cameras at every size) are rendered before timing and
//       cycled through, so a figure is an average over shapes. Counters:
//       points_per_view (mean over the fits timed) and items_per_second
//       (fits per second).
//   BM_SolveOwnLm, BM_SolveCeres/{all_points,per_point}  One and the same
//       least-squares problem on a 1500-point view: all 11 parameters, radial
//       residual, Cauchy loss, the default bounds, from a perturbed ground
//       truth; our Levenberg–Marquardt (SolveFromStart) against
//       Ceres with one residual block for all points or one per point (built
//       only when Ceres is found). Every solve includes building the problem.
//       Each must reach the other solver's final cost within 1 % or the
//       benchmark reports an error. Counters: cost_per_point (robust cost /
//       points, m²), iterations (Ceres: accepted and rejected steps) and
//       points.
//
// Run on a Release build, on an otherwise idle machine:
//   cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
//   cmake --build build --target sqgrasp-bench-speed
//   ./build/bin/sqgrasp-bench-speed
// Each benchmark is repeated 5 times and only the aggregates are printed;
// the figures of interest are the `_median` rows (wall time, `UseRealTime`).
// Flags given on the command line win, e.g. --benchmark_repetitions=1 for a
// quick look or --benchmark_filter=Solve for the solver comparison.
// The array path of EvaluateResidualsWithPose allocates ~40
// point-sized temporaries per call, which glibc returns to the kernel (heap
// trim) and faults in again on the next call; since glibc raises its trim
// threshold after the first large free, figures then depend on what ran
// before in the same process (BM_SolveOwnLm: 60-70 ms alone, 2.5 ms after the
// fit benchmarks). Run one benchmark per process (--benchmark_filter) for a
// fresh process's figures, or set
// GLIBC_TUNABLES=glibc.malloc.trim_threshold=268435456 for figures without
// heap trimming.

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <map>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#ifdef SQGRASP_HAVE_CERES
#include <ceres/ceres.h>
#endif

#include "sqgrasp/common/angles.h"
#include "sqgrasp/fitting/fit.h"
#include "sqgrasp/fitting/residual.h"
#include "sqgrasp/fitting/solver.h"
#include "sqgrasp/synthetic/view.h"

namespace sqgrasp {
namespace {

constexpr int kViewsPerSize = 16;
// Fits per timed run: two passes over the views.
constexpr int kFitsPerRun = 2 * kViewsPerSize;
constexpr double kDepthNoiseM = 0.002;
constexpr std::uint64_t kSeed = 2026;
// Views with fewer object points are re-drawn (a fit needs at least 10).
constexpr size_t kMinViewPoints = 50;

// The solver comparison: problem size, start perturbation and stopping rule.
constexpr int kSolverPoints = 1500;
constexpr double kStartAxisScale = 1.15;
constexpr double kStartExponent = 1.0;
constexpr double kStartOffsetM = 0.005;
constexpr double kStartAngleDeg = 5.0;
constexpr int kSolverMaxIterations = 50;
constexpr double kSolverFunctionTolerance = 1e-9;
constexpr double kCostAgreement = 0.01;

constexpr int kDefaultRepetitions = 5;

// kViewsPerSize views of about `target_points` object points. Shapes and
// cameras come from one seeded generator (the same at every size), the depth
// noise from another.
std::vector<SyntheticView> RenderViews(int target_points) {
  std::mt19937_64 scene_rng(kSeed);
  std::mt19937_64 noise_rng(kSeed + static_cast<std::uint64_t>(target_points));
  ViewOptions view_options;
  view_options.target_points = target_points;
  view_options.depth_noise_m = kDepthNoiseM;
  std::vector<SyntheticView> views;
  while (static_cast<int>(views.size()) < kViewsPerSize) {
    const Superquadric object_W = RandomRestingSuperquadric(scene_rng);
    const Eigen::Isometry3d X_WC = RandomCameraPose(scene_rng, object_W.center_W());
    SyntheticView view = RenderView({object_W}, X_WC, view_options, noise_rng);
    if (view.points_C.size() >= kMinViewPoints) views.push_back(std::move(view));
  }
  return views;
}

// Rendered once per size: Google Benchmark calls a benchmark function again
// for every repetition and every trial iteration count.
const std::vector<SyntheticView>& CachedViews(int target_points) {
  static std::map<int, std::vector<SyntheticView>> cache;
  auto it = cache.find(target_points);
  if (it == cache.end()) it = cache.emplace(target_points, RenderViews(target_points)).first;
  return it->second;
}

void BM_FitSuperquadric(benchmark::State& state) {
  const std::vector<SyntheticView>& views = CachedViews(static_cast<int>(state.range(0)));
  std::vector<FitOptions> options(views.size());
  for (size_t i = 0; i < views.size(); ++i) options[i].table = views[i].table_C;
  size_t next = 0;
  double points_fitted = 0.0;
  for (auto _ : state) {
    const SyntheticView& view = views[next];
    try {
      FitResult result = FitSuperquadric(view.points_C, options[next]);
      benchmark::DoNotOptimize(result);
      if (result.summary.termination == FitTermination::kFailed) {
        state.SkipWithError(result.summary.message.c_str());
        break;
      }
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      break;
    }
    points_fitted += static_cast<double>(view.points_C.size());
    next = (next + 1) % views.size();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["points_per_view"] =
      points_fitted /
      static_cast<double>(std::max<benchmark::IterationCount>(state.iterations(), 1));
}
// A fixed number of whole cycles, so that every shape is fitted equally often
// (an automatic iteration count stops mid-cycle, after as few as 12 fits).
BENCHMARK(BM_FitSuperquadric)
    ->Arg(500)
    ->Arg(1000)
    ->Arg(1500)
    ->Arg(3000)
    ->Arg(6000)
    ->Iterations(kFitsPerRun)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The single least-squares problem of the solver comparison: the first
// 1500-point view's object points and a start near its ground truth (in C).
struct SolverProblem {
  std::vector<Eigen::Vector3d> points_C;
  Superquadric start_C;
};

SolverProblem MakeSolverProblem() {
  const SyntheticView& view = CachedViews(kSolverPoints).front();
  const Superquadric& truth = view.objects_C.front();
  Eigen::Isometry3d X_CO = truth.X_WO();
  X_CO.translation() += kStartOffsetM * Eigen::Vector3d(1.0, -1.0, 1.0).normalized();
  X_CO.linear() = X_CO.linear() * Eigen::AngleAxisd(kStartAngleDeg * kPi / 180.0,
                                                    Eigen::Vector3d(1.0, 2.0, 3.0).normalized())
                                      .toRotationMatrix();
  return {view.points_C,
          Superquadric(kStartAxisScale * truth.semi_axes(), kStartExponent, kStartExponent, X_CO)};
}

const SolverProblem& CachedSolverProblem() {
  static const SolverProblem problem = MakeSolverProblem();
  return problem;
}

// All 11 parameters, radial residual, the default loss scale and bounds.
FitOptions OwnLmOptions() {
  FitOptions options;
  options.mode = FitMode::kFull;
  options.residual = ResidualKind::kRadial;
  options.max_iterations = kSolverMaxIterations;
  options.function_tolerance = kSolverFunctionTolerance;
  return options;
}

struct SolveOutcome {
  double cost_per_point = 0.0;
  int iterations = 0;
  bool usable = false;
  std::string message;
};

SolveOutcome SolveOwnLm(const SolverProblem& problem) {
  const FitResult result = SolveFromStart(problem.points_C, problem.start_C, OwnLmOptions());
  SolveOutcome out;
  out.cost_per_point = result.summary.final_cost;
  out.iterations = result.summary.iterations;
  out.usable = result.summary.termination != FitTermination::kFailed;
  out.message = ToString(result.summary.termination);
  return out;
}

void ReportSolve(benchmark::State& state, const SolveOutcome& outcome) {
  state.counters["cost_per_point"] = outcome.cost_per_point;
  state.counters["iterations"] = outcome.iterations;
  state.counters["points"] = static_cast<double>(CachedSolverProblem().points_C.size());
}

#ifdef SQGRASP_HAVE_CERES

// Empty when `outcome` is usable and within kCostAgreement of `other`.
std::string Disagreement(const SolveOutcome& outcome, const SolveOutcome& other) {
  if (!outcome.usable) return "solver failed: " + outcome.message;
  if (!other.usable) return "the other solver failed: " + other.message;
  const double a = outcome.cost_per_point, b = other.cost_per_point;
  if (!(std::abs(a - b) <= kCostAgreement * std::max(a, b)))
    return "final costs per point differ by more than 1 %: " + std::to_string(a) + " vs " +
           std::to_string(b) + " m^2 (the other solver)";
  return "";
}

// d r / d q over the four ambient coordinates of an Eigen quaternion
// (x, y, z, w), from the row d r / d w of a right perturbation R Exp(w) (the
// residual.h convention). With q ⊗ (1, w/2) ≈ q + ½ M(q) w, where the columns
// of M are orthonormal and orthogonal to q, the row 2 (d r / d w) Mᵀ / |q| is
// the derivative of r(q / |q|): it agrees with d r / d w along the manifold's
// tangent directions and is zero along q, as Ceres's chain rule through
// EigenQuaternionManifold::PlusJacobian needs.
template <typename RowsW, typename RowsQ>
void RotationRowsToQuaternion(const Eigen::Quaterniond& q_unit, double q_norm, const RowsW& J_r_w,
                              RowsQ&& J_r_q) {
  const Eigen::Vector3d v = q_unit.vec();
  Eigen::Matrix3d skew_v;
  skew_v << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  const double c = 2.0 / q_norm;
  J_r_q.template leftCols<3>() = c * J_r_w * (q_unit.w() * Eigen::Matrix3d::Identity() - skew_v);
  J_r_q.col(3) = -c * J_r_w * v;
}

// The three parameter blocks of the Ceres problem: shape, position, and a
// quaternion that Ceres may leave unnormalised (normalised here).
struct BlockParameters {
  explicit BlockParameters(double const* const* parameters)
      : shape(Eigen::Map<const ShapeVector>(parameters[0])),
        p_CO(Eigen::Map<const Eigen::Vector3d>(parameters[1])),
        q_norm(Eigen::Map<const Eigen::Quaterniond>(parameters[2]).norm()),
        q_unit(Eigen::Map<const Eigen::Quaterniond>(parameters[2]).coeffs() / q_norm) {}
  ShapeVector shape;
  Eigen::Vector3d p_CO;
  double q_norm;
  Eigen::Quaterniond q_unit;
};

// One residual block per point, with ceres::CauchyLoss. Parameter blocks:
// shape (a1 a2 a3 e1 e2), centre p_CO, quaternion of R_CO (x y z w).
class PointCost final : public ceres::SizedCostFunction<1, 5, 3, 4> {
 public:
  explicit PointCost(const Eigen::Vector3d& p_C) : p_C_(p_C) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const BlockParameters b(parameters);
    Eigen::Matrix<double, 1, 11> J = Eigen::Matrix<double, 1, 11>::Zero();
    const PointResidual res = EvaluateResidualWithPose(
        ResidualKind::kRadial, b.shape, b.q_unit.toRotationMatrix(), b.p_CO, p_C_, &J);
    // As in our solver, a point at the centre contributes nothing.
    residuals[0] = res.valid ? res.r : 0.0;
    if (jacobians == nullptr) return true;
    if (!res.valid) J.setZero();
    if (jacobians[0]) Eigen::Map<Eigen::Matrix<double, 1, 5>>{jacobians[0]} = J.head<5>();
    if (jacobians[1]) Eigen::Map<Eigen::RowVector3d>{jacobians[1]} = J.segment<3>(5);
    if (jacobians[2]) {
      Eigen::Map<Eigen::RowVector4d> J_r_q(jacobians[2]);
      RotationRowsToQuaternion(b.q_unit, b.q_norm, J.tail<3>(), J_r_q);
    }
    return true;
  }

 private:
  const Eigen::Vector3d p_C_;
};

// One residual block for all points, evaluated on whole arrays by
// EvaluateResidualsWithPose. A ceres::LossFunction would act on the
// block's squared norm, so the Cauchy loss ρ(s) = c² log(1 + s/c²) is folded
// into the residuals instead: r̃ = r √(ρ(r²)/r²) has ½ Σ r̃² = ½ Σ ρ(r²), the
// same objective as per-point blocks with ceres::CauchyLoss, and
// d r̃ = ρ'(r²) / √(ρ(r²)/r²) d r.
class AllPointsCost final : public ceres::CostFunction {
 public:
  AllPointsCost(const std::vector<Eigen::Vector3d>* points_C, double loss_scale_m)
      : points_C_(points_C), c2_(loss_scale_m * loss_scale_m) {
    set_num_residuals(static_cast<int>(points_C->size()));
    *mutable_parameter_block_sizes() = {5, 3, 4};
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const BlockParameters b(parameters);
    const bool want_jacobian = jacobians != nullptr;
    Eigen::VectorXd r;
    ResidualJacobian J;
    EvaluateResidualsWithPose(ResidualKind::kRadial, b.shape, b.q_unit.toRotationMatrix(), b.p_CO,
                              *points_C_, &r, want_jacobian ? &J : nullptr);
    const Eigen::Index n = r.size();
    // Invalid points (NaN) contribute nothing, as in our solver.
    const Eigen::ArrayXd r0 = r.array().isNaN().select(0.0, r.array());
    const Eigen::ArrayXd s = r0.square();
    const Eigen::ArrayXd u = s / c2_;
    // √(ρ/s) and ρ' with their limits 1 at s = 0.
    const Eigen::ArrayXd g = (u > 1e-12).select((u.log1p() / u.max(1e-300)).sqrt(), 1.0);
    Eigen::Map<Eigen::VectorXd>(residuals, n) = (r0 * g).matrix();
    if (!want_jacobian) return true;
    const Eigen::ArrayXd row_scale = (1.0 + u).inverse() / g;
    J.array().colwise() *= row_scale;
    using RowMajor5 = Eigen::Matrix<double, Eigen::Dynamic, 5, Eigen::RowMajor>;
    using RowMajor3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
    using RowMajor4 = Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>;
    if (jacobians[0]) Eigen::Map<RowMajor5>(jacobians[0], n, 5) = J.leftCols<5>();
    if (jacobians[1]) Eigen::Map<RowMajor3>(jacobians[1], n, 3) = J.middleCols<3>(5);
    if (jacobians[2]) {
      Eigen::Map<RowMajor4> J_r_q(jacobians[2], n, 4);
      RotationRowsToQuaternion(b.q_unit, b.q_norm, J.rightCols<3>(), J_r_q);
    }
    return true;
  }

 private:
  const std::vector<Eigen::Vector3d>* points_C_;
  const double c2_;
};

enum class CeresBlocks { kPerPoint, kAllPoints };

SolveOutcome SolveCeres(const SolverProblem& problem, CeresBlocks blocks) {
  const FitOptions fit = OwnLmOptions();
  double shape[5] = {problem.start_C.a1(), problem.start_C.a2(), problem.start_C.a3(),
                     problem.start_C.e1(), problem.start_C.e2()};
  const Eigen::Vector3d start_center = problem.start_C.center_W();
  double p_CO[3] = {start_center.x(), start_center.y(), start_center.z()};
  const Eigen::Quaterniond start_q(problem.start_C.X_WO().linear());
  double q_CO[4] = {start_q.x(), start_q.y(), start_q.z(), start_q.w()};

  ceres::Problem ceres_problem;
  if (blocks == CeresBlocks::kPerPoint) {
    // One loss object for all blocks: the problem deletes it once.
    auto* loss = new ceres::CauchyLoss(fit.loss_scale_m);
    for (const Eigen::Vector3d& p_C : problem.points_C)
      ceres_problem.AddResidualBlock(new PointCost(p_C), loss, shape, p_CO, q_CO);
  } else {
    ceres_problem.AddResidualBlock(new AllPointsCost(&problem.points_C, fit.loss_scale_m), nullptr,
                                   shape, p_CO, q_CO);
  }
  ceres_problem.SetManifold(q_CO, new ceres::EigenQuaternionManifold);
  for (int i = 0; i < 3; ++i) {
    ceres_problem.SetParameterLowerBound(shape, i, fit.min_semi_axis_m);
    ceres_problem.SetParameterUpperBound(shape, i, fit.max_semi_axis_m);
  }
  for (int i = 3; i < 5; ++i) {
    ceres_problem.SetParameterLowerBound(shape, i, fit.min_exponent);
    ceres_problem.SetParameterUpperBound(shape, i, fit.max_exponent);
  }

  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // DENSE_QR and DENSE_NORMAL_CHOLESKY measured within noise of each other here
  // (Cholesky marginally less CPU).
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  options.max_num_iterations = kSolverMaxIterations;
  options.function_tolerance = kSolverFunctionTolerance;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &ceres_problem, &summary);

  SolveOutcome out;
  out.cost_per_point = summary.final_cost / static_cast<double>(problem.points_C.size());
  out.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  out.usable = summary.IsSolutionUsable();
  out.message = summary.BriefReport();
  return out;
}

// Ceres's result (one block for all points), computed once, for the agreement
// check of BM_SolveOwnLm.
const SolveOutcome& CeresReference() {
  static const SolveOutcome outcome = SolveCeres(CachedSolverProblem(), CeresBlocks::kAllPoints);
  return outcome;
}

#endif  // SQGRASP_HAVE_CERES

// Checked against Ceres's final cost when Ceres is built in.
void BM_SolveOwnLm(benchmark::State& state) {
  const SolverProblem& problem = CachedSolverProblem();
  SolveOutcome outcome;
  for (auto _ : state) {
    outcome = SolveOwnLm(problem);
    benchmark::DoNotOptimize(outcome);
  }
#ifdef SQGRASP_HAVE_CERES
  if (const std::string error = Disagreement(outcome, CeresReference()); !error.empty())
    state.SkipWithError(error.c_str());
#else
  if (!outcome.usable) state.SkipWithError(("solver failed: " + outcome.message).c_str());
#endif
  ReportSolve(state, outcome);
}
BENCHMARK(BM_SolveOwnLm)->Unit(benchmark::kMillisecond)->UseRealTime();

#ifdef SQGRASP_HAVE_CERES
// Our solver's result, computed once, for the agreement check of BM_SolveCeres.
const SolveOutcome& OwnLmReference() {
  static const SolveOutcome outcome = SolveOwnLm(CachedSolverProblem());
  return outcome;
}

void BM_SolveCeres(benchmark::State& state, CeresBlocks blocks) {
  const SolverProblem& problem = CachedSolverProblem();
  SolveOutcome outcome;
  for (auto _ : state) {
    outcome = SolveCeres(problem, blocks);
    benchmark::DoNotOptimize(outcome);
  }
  if (const std::string error = Disagreement(outcome, OwnLmReference()); !error.empty())
    state.SkipWithError(error.c_str());
  ReportSolve(state, outcome);
}
// Both block layouts are kept, because which one is faster depends on the
// heap. One block for all points (the array path of EvaluateResidualsWithPose)
// measured about 2x faster than one block per point (7.7 vs 16 ms at 1482
// points) when glibc keeps freed memory (GLIBC_TUNABLES=
// glibc.malloc.trim_threshold=268435456), but about 8x slower (139 vs 17 ms)
// in a fresh process with glibc's default, which returns the array path's
// ~0.5 MB of temporaries to the kernel after every call and faults them in
// again on the next. Per point, the shape constants (three logs) are
// recomputed for every residual.
BENCHMARK_CAPTURE(BM_SolveCeres, all_points, CeresBlocks::kAllPoints)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_SolveCeres, per_point, CeresBlocks::kPerPoint)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

#endif  // SQGRASP_HAVE_CERES

}  // namespace
}  // namespace sqgrasp

int main(int argc, char** argv) {
  // Medians over kDefaultRepetitions runs unless the command line (or the
  // BENCHMARK_* environment) says otherwise.
  bool has_repetitions = std::getenv("BENCHMARK_REPETITIONS") != nullptr;
  bool has_aggregates = std::getenv("BENCHMARK_REPORT_AGGREGATES_ONLY") != nullptr ||
                        std::getenv("BENCHMARK_DISPLAY_AGGREGATES_ONLY") != nullptr;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg(argv[i]);
    has_repetitions |= arg.rfind("--benchmark_repetitions", 0) == 0;
    has_aggregates |= arg.rfind("--benchmark_report_aggregates_only", 0) == 0 ||
                      arg.rfind("--benchmark_display_aggregates_only", 0) == 0;
  }
  std::string repetitions =
      "--benchmark_repetitions=" + std::to_string(sqgrasp::kDefaultRepetitions);
  std::string aggregates = "--benchmark_report_aggregates_only=true";
  std::vector<char*> args(argv, argv + argc);
  if (!has_repetitions) args.push_back(repetitions.data());
  if (!has_aggregates) args.push_back(aggregates.data());
  int num_args = static_cast<int>(args.size());
  args.push_back(nullptr);
  benchmark::Initialize(&num_args, args.data());
  if (benchmark::ReportUnrecognizedArguments(num_args, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
