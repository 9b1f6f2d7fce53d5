#include "sqgrasp/fitting/fit.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/option_checks.h"
#include "sqgrasp/common/stopwatch.h"
#include "sqgrasp/fitting/initial_pose.h"
#include "sqgrasp/fitting/internal/least_squares.h"
#include "sqgrasp/fitting/internal/mirroring.h"
#include "sqgrasp/fitting/residual.h"
#include "sqgrasp/geometry/principal_axes.h"

// The fit driver (DESIGN.md §4, docs/fitting.md): input checks, the initial
// box, restarts and screening, mirroring through an estimated centre, and the
// refinement on all points. The solver is in solver.cc, mirroring and the
// free-space cues in mirroring.cc.

namespace sqgrasp {
namespace {

using internal::FitModel;
using internal::FitProblem;
using internal::FreeSpaceImage;
using internal::kMinFitPoints;
using internal::SolveSummary;
using internal::TableConstraint;
using internal::WeightedCloud;

// Relative weight of the free-space term in the candidate score.
constexpr double kFreeSpaceWeight = 1.0;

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

// Bad input: too few points, or points that do not span two directions.
void RequireFittablePoints(const std::vector<Eigen::Vector3d>& points, const char* what) {
  std::ostringstream msg;
  if (static_cast<int>(points.size()) < kMinFitPoints) {
    msg << "FitSuperquadric(): cloud has " << points.size() << " " << what << "; at least "
        << kMinFitPoints << " are needed.";
    throw std::invalid_argument(msg.str());
  }
  const PrincipalAxes axes = ComputePrincipalAxes(points);
  // A superquadric is undetermined by collinear points.
  if (IsCollinear(axes)) {
    const Eigen::Vector3d& ev = axes.variances;
    msg << "FitSuperquadric(): the " << points.size()
        << " points are collinear (second principal spread " << std::sqrt(std::max(ev[1], 0.0))
        << " m); a superquadric needs points spread in at least two directions.";
    throw std::invalid_argument(msg.str());
  }
}

// The finite points of the input that a fit uses: above the table (when
// given) and, unless it would leave too few, those that pass the density
// filter. `num_finite` counts them before the filter.
// @throws std::invalid_argument for too few or collinear points, or all of
// them below the table.
std::vector<Eigen::Vector3d> PrepareFitPoints(const std::vector<Eigen::Vector3d>& input,
                                              const FitOptions& options, int* num_finite) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(input.size());
  for (const auto& p : input)
    if (p.allFinite()) points.push_back(p);
  RequireFittablePoints(points, "finite points");
  if (options.table) {
    const Plane& table = *options.table;
    std::vector<Eigen::Vector3d> above;
    for (const auto& p : points)
      if (table.SignedDistance(p) >= -options.below_table_margin_m) above.push_back(p);
    if (static_cast<int>(above.size()) < kMinFitPoints) {
      std::ostringstream msg;
      msg << "FitSuperquadric(): only " << above.size() << " of " << points.size()
          << " points lie above the table plane; check the plane's sign (its normal must point "
             "up, towards the camera) and offset.";
      throw std::invalid_argument(msg.str());
    }
    points.swap(above);
  }
  *num_finite = static_cast<int>(points.size());
  if (options.outlier_min_neighbors > 0) {
    std::vector<Eigen::Vector3d> kept =
        DensityFilter(points, options.outlier_voxel_m, options.outlier_min_neighbors);
    // Sparse clouds (far objects) would lose everything: keep them whole.
    if (static_cast<int>(kept.size()) >= std::max(kMinFitPoints, *num_finite / 2)) {
      points.swap(kept);
    }
  }
  RequireFittablePoints(points, "points after outlier removal");
  return points;
}

// The starts: which box axis becomes the canonical z (all three with
// axis_restarts, else the box's own z: the table normal, or the largest
// principal axis), each also turned 45 degrees about it with e2 = 1.5.
std::vector<FitModel> StartModels(const OrientedBox& box, const Eigen::Vector3d& center_W,
                                  const FitOptions& options) {
  const auto permutations = AxisPermutations(box);
  std::vector<FitModel> starts;
  for (int k = 0; k < 3; ++k) {
    if (!options.axis_restarts && k != 2) continue;
    for (int turn = 0; turn < (options.axis_restarts ? 2 : 1); ++turn) {
      const auto& [R, h] = permutations[k];
      FitModel m;
      m.p_WO = center_W;
      Eigen::Vector3d axes = h;
      m.R_WO = R;
      double e2 = 1.0;
      if (turn == 1) {
        m.R_WO = R * Eigen::AngleAxisd(kPi / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        axes.head<2>().setConstant(h.head<2>().mean() * std::sqrt(2.0));
        e2 = 1.5;
      }
      m.shape << axes.cwiseMax(options.min_semi_axis_m).cwiseMin(options.max_semi_axis_m), 1.0,
          std::clamp(e2, options.min_exponent, options.max_exponent);
      starts.push_back(m);
    }
  }
  return starts;
}

// One fit's state: the prepared points, the initial box and table
// constraint, the free-space image, the least-squares problem and the
// subsampling, with the operations every stage repeats.
class FitRun {
 public:
  FitRun(const std::vector<Eigen::Vector3d>& points, const FitOptions& options)
      : points_(points),
        options_(options),
        table_(options.table ? &*options.table : nullptr),
        free_space_(points, options.sensor_origin),
        rng_(options.seed) {
    // The initial box, and whether the object rests on the table.
    if (table_) {
      std::vector<double> heights;
      heights.reserve(points.size());
      for (const auto& p : points) heights.push_back(table_->SignedDistance(p));
      const double low = Quantile(heights, 0.01);
      const bool resting = low < options.table_contact_margin_m;
      constraint_ = resting ? TableConstraint::kContact : TableConstraint::kAbove;
      box_ = TableAlignedBox(points, *table_, resting ? 0.0 : low, 1.0);
    } else {
      box_ = PcaBox(points);
    }
    problem_ = internal::MakeFitProblem(options, &workspace_);
    problem_.table = table_;
    problem_.constraint = constraint_;
    mean_axis_ = box_.half_extents.mean();
    sub_size_ = options.subsample_size > 0 ? options.subsample_size : points.size();
    visible_ = internal::MirroredCloud(points, nullptr, free_space_, nullptr, false);
    visible_sub_ = Subsample(visible_);
  }

  const std::vector<Eigen::Vector3d>& points() const { return points_; }
  const OrientedBox& box() const { return box_; }
  const Plane* table() const { return table_; }
  const FreeSpaceImage& free_space() const { return free_space_; }
  const WeightedCloud& visible() const { return visible_; }
  std::size_t sub_size() const { return sub_size_; }
  int total_iterations() const { return total_iterations_; }

  WeightedCloud Subsample(const WeightedCloud& cloud) {
    return internal::Subsample(cloud, sub_size_, rng_);
  }

  // Points, weights, loss scale and constraint weight of a cloud.
  void Configure(const WeightedCloud& cloud, const FitModel& m) {
    problem_.points_W = &cloud.points_W;
    problem_.weights = &cloud.weights;
    problem_.constraint_weight = static_cast<double>(cloud.points_W.size());
    double scale = options_.loss_scale_m;
    if (options_.residual == ResidualKind::kSolina) {
      // Solina's residual near the surface is about 2 sqrt(a1 a2 a3) d / |p|.
      scale *= 2.0 * std::sqrt(m.shape.head<3>().prod()) / std::max(mean_axis_, 1e-3);
    }
    problem_.loss_scale = scale;
  }

  // Score of a candidate: robust cost per visible point (in units of the
  // loss scale squared) plus the share of its camera-facing surface that lies
  // where the camera saw free space.
  double Score(const FitModel& m) {
    Configure(visible_sub_, m);
    const double scale2 = std::max(problem_.loss_scale * problem_.loss_scale, 1e-12);
    const double cost = internal::EvaluateCost(problem_, m, nullptr) /
                        (scale2 * static_cast<double>(visible_sub_.points_W.size()));
    return cost + kFreeSpaceWeight *
                      internal::SurfaceViolation(m, free_space_, options_.sensor_origin, table_);
  }

  SolveSummary Solve(const WeightedCloud& cloud, FitModel* m, int iterations) {
    Configure(cloud, *m);
    const SolveSummary summary =
        internal::SolveLm(problem_, m, iterations, options_.function_tolerance);
    total_iterations_ += summary.iterations;
    return summary;
  }

  // The robust cost of the model on a cloud.
  double Cost(const WeightedCloud& cloud, const FitModel& m) {
    Configure(cloud, m);
    return internal::EvaluateCost(problem_, m, nullptr);
  }

 private:
  const std::vector<Eigen::Vector3d>& points_;
  const FitOptions& options_;
  const Plane* table_;
  TableConstraint constraint_ = TableConstraint::kNone;
  OrientedBox box_;
  FreeSpaceImage free_space_;
  internal::FitWorkspace workspace_;
  FitProblem problem_;
  double mean_axis_ = 0.0;
  std::mt19937 rng_;
  std::size_t sub_size_ = 0;
  WeightedCloud visible_, visible_sub_;
  int total_iterations_ = 0;
};

// The cloud of the first stage and the centre its starts sit at: kBoundingBox
// (the original method) fits the visible points plus their reflection through
// the visible points' box centre; kEstimated in shape mode (the pose stays
// fixed) mirrors through the table-aware box centre (or, without a table, the
// box centre moved back along the view); otherwise the visible points alone.
WeightedCloud FirstStageCloud(const FitRun& run, const FitOptions& options,
                              Eigen::Vector3d* start_center_W) {
  const OrientedBox& box = run.box();
  const std::vector<Eigen::Vector3d>& points = run.points();
  *start_center_W = box.X_WB.translation();
  if (options.mirror == MirrorMode::kBoundingBox) {
    Eigen::Vector3d lo = points.front(), hi = points.front();
    for (const auto& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    *start_center_W = 0.5 * (lo + hi);
    return internal::MirroredCloud(points, start_center_W, run.free_space(), nullptr, false);
  }
  if (options.mirror == MirrorMode::kEstimated && options.mode == FitMode::kShape) {
    if (!run.table()) {
      const Eigen::Vector3d view = (*start_center_W - options.sensor_origin).normalized();
      const Eigen::Vector3d view_B = box.X_WB.linear().transpose() * view;
      *start_center_W += view * box.half_extents.cwiseProduct(view_B.cwiseAbs()).sum();
    }
    return internal::MirroredCloud(points, start_center_W, run.free_space(), nullptr, false);
  }
  return run.visible();
}

// The best start: a few iterations each on the subsample, then the
// `num_finalists` best by score run on to max_iterations. Returns the best
// score (+infinity when no start gave a valid solve) and its model.
double ScreenStarts(FitRun& run, const WeightedCloud& cloud_sub,
                    const std::vector<FitModel>& starts, const FitOptions& options, FitModel* best,
                    SolveSummary* last) {
  std::vector<std::pair<double, FitModel>> screened;
  for (FitModel m : starts) {
    *last = run.Solve(cloud_sub, &m, options.screening_iterations);
    if (last->termination == FitTermination::kFailed) continue;
    screened.emplace_back(run.Score(m), m);
  }
  std::sort(screened.begin(), screened.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  if (static_cast<int>(screened.size()) > options.num_finalists)
    screened.resize(std::max(options.num_finalists, 1));
  double best_score = std::numeric_limits<double>::infinity();
  for (auto& [unused, m] : screened) {
    *last = run.Solve(cloud_sub, &m, options.max_iterations);
    if (last->termination == FitTermination::kFailed) continue;
    const double sc = run.Score(m);
    if (sc < best_score) {
      best_score = sc;
      *best = m;
    }
  }
  return best_score;
}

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
void RefineEstimatedCentre(FitRun& run, const FitOptions& options, FitModel* best,
                           double* best_score, WeightedCloud* final_cloud) {
  const FitModel visible_best = *best;
  const std::vector<Eigen::Vector3d> centers = {
      run.table() ? Eigen::Vector3d(run.box().X_WB.translation()) : visible_best.p_WO};
  for (const Eigen::Vector3d& c : centers) {
    WeightedCloud mirrored =
        internal::MirroredCloud(run.points(), &c, run.free_space(), run.table(), true);
    FitModel m = visible_best;
    m.p_WO = c;
    const WeightedCloud sub = run.Subsample(mirrored);
    if (run.Solve(sub, &m, options.max_iterations).termination == FitTermination::kFailed) {
      continue;
    }
    const double sc = run.Score(m);
    if (sc < *best_score) {
      *best_score = sc;
      *best = m;
      *final_cloud = std::move(mirrored);
    }
  }
}

// The result of a fit that ended at `model` (its rotation re-orthonormalised).
FitResult MakeResult(const FitModel& model) {
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::Quaterniond(model.R_WO).normalized().toRotationMatrix();
  X_WO.translation() = model.p_WO;
  return FitResult{Superquadric(model.shape.head<3>(), model.shape[3], model.shape[4], X_WO), {}};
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

void FitOptions::Validate() const {
  constexpr char kOwner[] = "FitOptions";
  CheckOption(min_exponent >= kMinExponent && min_exponent < max_exponent, kOwner, "min_exponent",
              min_exponent, "it must be at least 0.1 and below max_exponent");
  CheckOption(max_exponent <= kMaxExponent, kOwner, "max_exponent", max_exponent,
              "it must be at most 2");
  CheckOption(min_semi_axis_m >= kMinSemiAxis && min_semi_axis_m < max_semi_axis_m, kOwner,
              "min_semi_axis_m", min_semi_axis_m,
              "it must be at least 1e-4 m and below max_semi_axis_m");
  CheckOption(max_semi_axis_m <= kMaxSemiAxis, kOwner, "max_semi_axis_m", max_semi_axis_m,
              "it must be at most 10 m");
  CheckOption(loss_scale_m >= 0.0 && std::isfinite(loss_scale_m), kOwner, "loss_scale_m",
              loss_scale_m, "it must be finite and >= 0 (0 disables the loss)");
  CheckOption(subsample_size >= 0, kOwner, "subsample_size", subsample_size, "it must be >= 0");
  CheckOption(max_iterations >= 1, kOwner, "max_iterations", max_iterations, "it must be >= 1");
  CheckOption(screening_iterations >= 1, kOwner, "screening_iterations", screening_iterations,
              "it must be >= 1");
  CheckOption(num_finalists >= 1, kOwner, "num_finalists", num_finalists, "it must be >= 1");
  CheckOption(max_refine_iterations >= 0, kOwner, "max_refine_iterations", max_refine_iterations,
              "it must be >= 0");
  CheckOption(function_tolerance > 0.0, kOwner, "function_tolerance", function_tolerance,
              "it must be > 0");
  CheckOption(outlier_voxel_m > 0.0 || outlier_min_neighbors <= 0, kOwner, "outlier_voxel_m",
              outlier_voxel_m, "it must be > 0 when the density filter is on");
  CheckOption(sensor_origin.allFinite(), kOwner, "|sensor_origin|", sensor_origin.norm(),
              "it must be finite");
  CheckOption(below_table_margin_m >= 0.0, kOwner, "below_table_margin_m", below_table_margin_m,
              "it must be >= 0");
  CheckOption(table_contact_margin_m >= 0.0, kOwner, "table_contact_margin_m",
              table_contact_margin_m, "it must be >= 0");
}

FitResult FitSuperquadric(const std::vector<Eigen::Vector3d>& input, const FitOptions& options) {
  const Stopwatch stopwatch;
  try {
    options.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("FitSuperquadric(): ") + e.what());
  }
  int num_finite = 0;
  const std::vector<Eigen::Vector3d> points = PrepareFitPoints(input, options, &num_finite);
  FitRun run(points, options);

  // Stage 1: restarts over the axis assignments on a subsample.
  Eigen::Vector3d start_center_W;
  const WeightedCloud stage1 = FirstStageCloud(run, options, &start_center_W);
  const WeightedCloud stage1_sub = run.Subsample(stage1);
  FitModel best;
  SolveSummary last;
  double best_score = ScreenStarts(run, stage1_sub, StartModels(run.box(), start_center_W, options),
                                   options, &best, &last);
  if (!std::isfinite(best_score)) {
    // A numerical failure, not bad input: reported in the summary (STYLE.md
    // rule 8), with the start's box as a placeholder model.
    // (The box itself may not be finite when the points overflow it.)
    FitModel box_model;
    const Eigen::Matrix3d R_WB = run.box().X_WB.linear();
    if (R_WB.allFinite()) box_model.R_WO = R_WB;
    if (start_center_W.allFinite()) box_model.p_WO = start_center_W;
    const Eigen::Vector3d half_extents = run.box().half_extents;
    box_model.shape << (half_extents.allFinite()
                            ? half_extents
                            : Eigen::Vector3d::Constant(options.max_semi_axis_m))
                           .cwiseMax(options.min_semi_axis_m)
                           .cwiseMin(options.max_semi_axis_m),
        1.0, 1.0;
    FitResult result = MakeResult(box_model);
    FitSummary& s = result.summary;
    s.termination = FitTermination::kFailed;
    s.message =
        "FitSuperquadric(): the solver found no valid start for this cloud; check that the "
        "points are one object in metres.";
    s.iterations = run.total_iterations();
    s.num_points = static_cast<int>(points.size());
    s.num_outliers_removed = num_finite - static_cast<int>(points.size());
    s.time_ms = stopwatch.ElapsedMs();
    return result;
  }
  WeightedCloud final_cloud = stage1;
  if (options.mirror == MirrorMode::kEstimated && options.mode == FitMode::kFull) {
    RefineEstimatedCentre(run, options, &best, &best_score, &final_cloud);
  }

  // The winner refined on all points.
  SolveSummary final_summary = last;
  if (options.max_refine_iterations > 0 && final_cloud.points_W.size() > run.sub_size()) {
    final_summary = run.Solve(final_cloud, &best, options.max_refine_iterations);
  }
  final_summary.cost = run.Cost(final_cloud, best);

  FitResult result = MakeResult(best);
  const Eigen::Isometry3d& X_WO = result.superquadric.X_WO();
  Eigen::VectorXd radial;
  EvaluateResidualsWithPose(ResidualKind::kRadial, best.shape, X_WO.linear(), X_WO.translation(),
                            points, &radial, nullptr);
  const double sum_sq = radial.array().isNaN().select(0.0, radial.array().square()).sum();
  FitSummary& s = result.summary;
  s.termination = final_summary.termination;
  s.message = final_summary.termination == FitTermination::kConverged
                  ? "cost decrease below function_tolerance"
                  : "reached the iteration limit";
  s.iterations = run.total_iterations();
  s.final_cost = final_summary.cost / static_cast<double>(final_cloud.points_W.size());
  s.rms_radial_m = std::sqrt(sum_sq / static_cast<double>(points.size()));
  s.num_points = static_cast<int>(points.size());
  s.num_outliers_removed = num_finite - static_cast<int>(points.size());
  s.time_ms = stopwatch.ElapsedMs();
  return result;
}

}  // namespace sqgrasp
