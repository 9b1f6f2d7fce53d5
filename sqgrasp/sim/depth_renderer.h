#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/common/pinhole_camera.h"
#include "sqgrasp/geometry/mesh.h"
#include "sqgrasp/perception/point_cloud.h"

namespace sqgrasp::sim {

/// The simulator's depth camera: pinhole intrinsics (GIGA's single view by
/// default: 640×480, fx = fy = 540; the camera frame C is the optical frame,
/// z forward, x right, y down) and the depth range it returns.
struct CameraModel {
  PinholeCamera intrinsics;
  /// Depths (z in C, m) outside [min_depth_m, max_depth_m] return nothing.
  double min_depth_m = 0.1;
  double max_depth_m = 3.0;
  /// @throws std::invalid_argument naming the first bad field: the
  /// intrinsics (PinholeCamera::Validate(), and at most 8192 pixels a side),
  /// min_depth_m < 0 or max_depth_m <= min_depth_m.
  void Validate() const;
};

/// Noise of a structured-light / stereo depth sensor: Gaussian depth noise
/// along the ray growing with distance, σ(z) = sigma_at_1m_m · z² (z in m),
/// and dropout at depth edges and grazing angles. All zero: exact depth.
struct DepthNoise {
  /// Standard deviation of the depth z at 1 m, m. The point moves along its
  /// ray (z' = z + σ(z)·n, n ~ N(0, 1), p' = z'·ray), so the error of the
  /// range |p| is σ(z)·|ray|, i.e. σ(z) / cos of the angle off the optical axis.
  double sigma_at_1m_m = 0.002;
  /// A pixel whose exact depth differs from one of its 4 neighbours' by more
  /// than this, m (a neighbour that hits nothing counts as a jump), is an edge
  /// pixel (0: never).
  double edge_jump_m = 0.02;
  /// Probability that an edge pixel returns nothing, in [0, 1].
  double edge_dropout = 0.5;
  /// Surfaces whose normal is more than this from the ray return nothing, in
  /// [0, π/2] radians (0: no grazing dropout).
  double grazing_angle_rad = 1.4;
  /// No noise and no dropout: the exact depth.
  static DepthNoise None() { return DepthNoise{0.0, 0.0, 0.0, 0.0}; }
  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// One rendered view: per pixel the depth along z (m; 0 = no return), row
/// by row, the camera model and its pose X_WC.
struct DepthView {
  /// Label of a return on the table top, and of a pixel without return.
  static constexpr int kTable = -1;
  static constexpr int kNoReturn = -2;

  CameraModel camera;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  std::vector<float> depth_m;
  /// Per pixel, row by row: the index in `meshes_W` of the mesh the return
  /// lies on, kTable, or kNoReturn (exactly where depth_m is 0).
  std::vector<int> labels;
  /// The organised point at (u, v) in C, m (NaN for no return).
  /// @throws std::out_of_range for a pixel outside the image.
  Eigen::Vector3f PointAt(int u, int v) const;
};

/// Exact ray casting (Embree 3) of triangle meshes and the table top (the
/// plane z = 0 of W, bounded to table_half_size_m around the origin). Each
/// Render() call builds a new scene of instances (objects move between views),
/// but the renderer keeps every mesh's BVH, keyed by the mesh's content (not
/// its address), so a mesh seen again is not rebuilt; least recently used BVHs
/// go beyond 10⁶ cached triangles. Render() may be called from several threads
/// (the cache is locked while a new mesh's BVH is built).
class DepthRenderer {
 public:
  /// `table_half_size_m` = 0: no table.
  /// @throws std::invalid_argument for a negative or non-finite size;
  /// std::runtime_error when Embree cannot start (an unsupported CPU).
  explicit DepthRenderer(double table_half_size_m = 0.5);
  ~DepthRenderer();
  DepthRenderer(DepthRenderer&&) noexcept;
  DepthRenderer& operator=(DepthRenderer&&) noexcept;

  double table_half_size_m() const;

  /// Renders meshes (each in its own frame, posed by X_WM) from X_WC, with
  /// noise drawn from `seed`: one std::mt19937_64 per image row, seeded from
  /// `seed` and the row, so a seed gives the same view on any number of threads.
  /// Meshes may be seen from either side; empty meshes are skipped.
  /// @throws std::invalid_argument naming the first bad input: the camera or
  /// noise (as Validate()), X_WC or an X_WM not a finite rigid transform, a
  /// null mesh, a non-finite vertex or a triangle index out of range.
  /// @throws std::runtime_error when Embree fails (out of memory).
  DepthView Render(const std::vector<std::pair<const TriangleMesh*, Eigen::Isometry3d>>& meshes_W,
                   const Eigen::Isometry3d& X_WC, const CameraModel& camera,
                   const DepthNoise& noise, std::uint64_t seed) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The view's returns as an organised cloud in the camera frame C (the
/// pipeline's input): every pixel with a return, row by row, its pixel index
/// v·width + u, the grid of the image, the sensor at the origin, no colour.
PointCloud ViewCloud(const DepthView& view);

/// Writes the view as an organised binary PCD (width × height, x y z float,
/// NaN for no return) in the camera frame, VIEWPOINT at the origin. The file
/// appears atomically (a temporary file beside it, then a rename).
/// @throws std::invalid_argument when the view is inconsistent (depth count
/// not width × height, bad camera) or `path` cannot be created (a missing
/// directory); std::runtime_error when writing fails. Messages name the path.
void WriteViewPcd(const DepthView& view, const std::string& path);

/// The view's exact instance labels as a PCD beside it: the same points and
/// layout as WriteViewPcd() plus a uint32 `label` field in `sqgrasp segment
/// --labels-out`'s convention — 0 no return, 1 the table, 2 + i the mesh
/// `meshes_W[i]` of Render() (the simulator's remaining objects in order).
/// Atomic, and the same errors as WriteViewPcd().
void WriteViewLabelsPcd(const DepthView& view, const std::string& path);

/// A camera on a sphere of `distance_m` around the workspace centre
/// `target_W`, at `elevation_rad` above the table and `azimuth_rad`, looking
/// at the centre with image "down" towards the table (GIGA's side view):
/// p_WC = target_W + distance·(cos el·cos az, cos el·sin az, sin el), optical
/// z towards the target, image x horizontal (−sin az, cos az, 0), y = z × x.
/// At el = π/2 (straight down) the image y axis is (cos az, sin az, 0).
/// @throws std::invalid_argument for a non-positive or non-finite distance, a
/// non-finite target or azimuth, or an elevation outside [−π/2, π/2].
Eigen::Isometry3d LookAtCamera(const Eigen::Vector3d& target_W, double distance_m,
                               double elevation_rad, double azimuth_rad);

}  // namespace sqgrasp::sim
