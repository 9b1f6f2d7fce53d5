#pragma once

// Not installed: mirroring (DESIGN.md §4) — the reflection of the visible
// points through a centre, and the free-space cues that judge a centre and a
// model: what the camera saw, and how much of a model lies where it saw
// nothing.

#include <Eigen/Core>
#include <limits>
#include <random>
#include <vector>

#include "sqgrasp/fitting/internal/least_squares.h"
#include "sqgrasp/geometry/plane.h"

namespace sqgrasp::internal {

/// Depth tolerance of the free-space tests, metres.
inline constexpr double kFreeSpaceDepthTolerance = 0.01;

/// What the camera saw: the observed points projected on the image plane of
/// a virtual pinhole at the sensor origin looking at their centroid, with the
/// nearest depth per cell. A cell belongs to the silhouette when it or one of
/// its 8 neighbours holds a point (closing the gaps between samples).
class FreeSpaceImage {
 public:
  FreeSpaceImage(const std::vector<Eigen::Vector3d>& points_W, const Eigen::Vector3d& origin_W);

  /// True when the camera saw free space at p: p projects outside the
  /// silhouette, or lies more than `tolerance` in front of the observed surface.
  bool SawFreeSpaceAt(const Eigen::Vector3d& p_W, double tolerance) const;

  const Eigen::Vector3d& origin() const { return origin_; }

 private:
  static constexpr double kEmpty = std::numeric_limits<double>::infinity();
  // (u, v, depth): image-plane coordinates at unit depth and depth along the axis.
  Eigen::Vector3d Project(const Eigen::Vector3d& p_W) const;
  int Col(double u) const;
  int Row(double v) const;

  Eigen::Vector3d origin_;
  Eigen::Vector3d axis_ = Eigen::Vector3d::UnitZ(), ex_ = Eigen::Vector3d::UnitX(),
                  ey_ = Eigen::Vector3d::UnitY();
  Eigen::Vector2d origin_uv_ = Eigen::Vector2d::Zero();
  double cell_ = 1.0;
  int width_ = 0, height_ = 0;
  std::vector<double> depth_;
};

/// Share of the model's camera-facing surface (a fixed 16 x 32 parametric
/// grid, thesis eq. 3.5, normals by Barr's exponents 2 − e) that lies where
/// the camera saw free space; samples below the table (when given) are hidden
/// by it and not counted. For a convex model every facing point is visible,
/// so a good model scores near 0.
double SurfaceViolation(const FitModel& model, const FreeSpaceImage& image,
                        const Eigen::Vector3d& sensor_origin_W, const Plane* table);

/// Points with per-point weights.
struct WeightedCloud {
  std::vector<Eigen::Vector3d> points_W;
  std::vector<double> weights;
};

/// The visible points, then (with a centre) their reflections p' = 2c − p
/// through it (a symmetry of every superquadric), less the reflections that
/// land more than 5 mm below the table (when given) or, with
/// check_free_space, where the camera saw free space.
WeightedCloud MirroredCloud(const std::vector<Eigen::Vector3d>& points_W,
                            const Eigen::Vector3d* center_W, const FreeSpaceImage& image,
                            const Plane* table, bool check_free_space);

/// `size` points drawn without replacement (all when size >= the cloud's).
WeightedCloud Subsample(const WeightedCloud& cloud, size_t size, std::mt19937& rng);

}  // namespace sqgrasp::internal
