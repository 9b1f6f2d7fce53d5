#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/geometry/superquadric.h"

namespace sqgrasp {

/// How the occluded back of a single-view object is filled before fitting.
enum class MirrorMode {
  kNone,         ///< Fit the visible points only (complete scans).
  kBoundingBox,  ///< The original's reflection through the centre of the visible
                 ///< points' axis-aligned box (collapses depth; for comparison).
  kEstimated,    ///< Reflection through an estimated true centre (view direction,
                 ///< table contact, free space), then centre and shape refined.
};

/// Which parameters the least-squares stage optimises.
enum class FitMode {
  kShape,  ///< a1, a2, a3, e1, e2 with the initial pose fixed (thesis's speed trick).
  kFull,   ///< All 11 parameters.
};

/// Per-point residual of the least-squares stage.
enum class ResidualKind {
  kRadial,  ///< Signed radial distance |p|(1 − F^(−e1/2)), metres.
  kSolina,  ///< Solina & Bajcsy 1990: sqrt(a1 a2 a3)(F^e1 − 1).
};

/// Why the solver stopped.
enum class FitTermination {
  kConverged,      ///< the relative cost decrease fell below function_tolerance
  kMaxIterations,  ///< the iteration limit was reached (the model is still usable)
  kFailed,         ///< no valid solve (FitSummary::message says why); no usable model
};

/// Options of FitSuperquadric. Defaults are the configuration measured best
/// by `sqgrasp-bench-fit` (README, "Benchmarks").
struct FitOptions {
  FitMode mode = FitMode::kFull;
  MirrorMode mirror = MirrorMode::kEstimated;
  ResidualKind residual = ResidualKind::kRadial;
  /// Support plane in the points' frame (n up, towards the camera); enables the
  /// table-aligned initial pose, the rest-on-table constraint and the table
  /// cues of kEstimated mirroring.
  std::optional<Plane> table;
  /// Sensor origin in the points' frame (the camera centre).
  Eigen::Vector3d sensor_origin = Eigen::Vector3d::Zero();
  /// Exponent bounds enforced by the solver.
  double min_exponent = 0.1;
  double max_exponent = 1.9;
  /// Semi-axis bounds enforced by the solver, metres.
  double min_semi_axis_m = 0.002;
  double max_semi_axis_m = 1.0;
  /// Scale of the Cauchy loss on the residual, metres; 0 disables it (plain
  /// least squares).
  double loss_scale_m = 0.004;
  /// Restart over the three assignments of the box axes to the canonical z
  /// axis, each also turned 45 degrees about that axis (pinched cross-sections,
  /// e2 > 1, whose bounding rectangle is aligned with their edges).
  bool axis_restarts = true;
  /// Every start runs `screening_iterations` on the subsample; the
  /// `num_finalists` best by score run on to `max_iterations`; the winner is
  /// refined on all points for at most `max_refine_iterations`. A subsample
  /// size of 0 or >= the cloud size fits all points throughout.
  int subsample_size = 200;
  int screening_iterations = 6;
  int num_finalists = 3;
  int max_iterations = 30;
  int max_refine_iterations = 5;
  /// Stop when the relative decrease of the cost falls below this.
  double function_tolerance = 1e-6;
  /// Density filter against isolated outliers: a point is kept when its voxel
  /// of side outlier_voxel_m and the 26 around it hold at least
  /// outlier_min_neighbors other points; 0 disables it.
  double outlier_voxel_m = 0.01;
  int outlier_min_neighbors = 3;
  /// With a table: points further below it than this are dropped, and the
  /// object is held in contact with the table when its lowest observed point
  /// is within table_contact_margin_m of it (otherwise it is only kept above).
  double below_table_margin_m = 0.005;
  double table_contact_margin_m = 0.015;
  /// Seed of the subsampling.
  unsigned seed = 1;

  /// @throws std::invalid_argument naming the first bad field and its value.
  void Validate() const;
};

/// What the fit did (Ceres Solver::Summary style).
struct FitSummary {
  FitTermination termination = FitTermination::kFailed;
  std::string message;
  int iterations = 0;
  /// Final robust cost per point on all points used (metres^2 for kRadial).
  double final_cost = 0.0;
  /// RMS radial distance of the input's kept points to the fitted surface, metres.
  double rms_radial_m = 0.0;
  /// Single-thread wall time of the whole fit, milliseconds.
  double time_ms = 0.0;
  int num_points = 0;
  int num_outliers_removed = 0;
};

/// A fitted superquadric (in the points' frame) and how the fit went; the
/// model is usable unless summary.termination is kFailed.
struct FitResult {
  Superquadric superquadric;
  FitSummary summary;
};

/// Fits a superquadric to one object's points (in any frame; the options'
/// table and sensor origin in the same frame). Non-finite points are skipped.
/// A numerical failure is a result, not an exception: when no start gives a
/// valid solve, summary.termination is kFailed with the reason in
/// summary.message, and the superquadric is only the initial box guess (do
/// not use it as a model).
/// @throws std::invalid_argument when the options are invalid, fewer than 10
/// finite points remain, or the points are collinear.
FitResult FitSuperquadric(const std::vector<Eigen::Vector3d>& points,
                          const FitOptions& options = {});

const char* ToString(MirrorMode mode);
const char* ToString(FitMode mode);
const char* ToString(ResidualKind kind);
const char* ToString(FitTermination termination);

}  // namespace sqgrasp
