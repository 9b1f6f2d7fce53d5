#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <vector>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/geometry/superquadric.h"

namespace sqgrasp {

/// Random superquadric shapes for benchmarks and tests (DESIGN.md §7).
struct RandomShapeOptions {
  double min_semi_axis_m = 0.02;
  double max_semi_axis_m = 0.12;
  double min_exponent = 0.1;
  double max_exponent = 1.9;
  /// Share of objects lying on a side (a1 or a2 vertical instead of a3).
  double lying_fraction = 0.25;
};

/// A random superquadric resting on the table z = 0 of world frame W (table
/// frame T = W, +z up): random semi-axes and exponents, random yaw, upright
/// (a3 vertical) or, with probability lying_fraction, lying on a side (a1 or
/// a2 vertical); its lowest point touches z = 0 and its centre is above the
/// world origin.
Superquadric RandomRestingSuperquadric(std::mt19937_64& rng,
                                       const RandomShapeOptions& options = {});

/// A superquadric standing upright (a3 vertical) on the table z = 0 of W,
/// centred above (x, y), turned by `yaw` about the vertical.
/// @throws std::invalid_argument for invalid semi-axes or exponents.
Superquadric StandingSuperquadric(double x, double y, const Eigen::Vector3d& semi_axes, double e1,
                                  double e2, double yaw = 0.0);

/// Pose X_WC of a camera at eye_W looking at target_W (C: +z optical axis,
/// +x horizontal to the right, +y down), for scenes on the table z = 0.
/// @throws std::invalid_argument when the line of sight is vertical or zero.
Eigen::Isometry3d LookAtCamera(const Eigen::Vector3d& eye_W, const Eigen::Vector3d& target_W);

/// Camera placement around a target (DESIGN.md §7).
struct CameraPlacementOptions {
  double min_distance_m = 0.6;
  double max_distance_m = 0.9;
  double min_elevation_rad = DegreesToRadians(30.0);
  double max_elevation_rad = DegreesToRadians(60.0);
};

/// Pose X_WC of a camera (C: +z optical axis, +x right, +y down) at a random
/// distance, elevation above the table plane z = 0 and azimuth, looking at
/// target_W.
Eigen::Isometry3d RandomCameraPose(std::mt19937_64& rng, const Eigen::Vector3d& target_W,
                                   const CameraPlacementOptions& options = {});

/// How a synthetic depth view is rendered.
struct ViewOptions {
  /// Rays are cast on a regular angular grid whose step is chosen so that the
  /// objects get about this many points in all.
  int target_points = 1500;
  /// Gaussian depth noise along each ray, metres (standard deviation).
  double depth_noise_m = 0.0;
  /// Outliers added, as a share of the object points, uniform in the
  /// object points' axis-aligned bounding box (camera frame) grown by
  /// outlier_margin_m on every side.
  double outlier_fraction = 0.0;
  double outlier_margin_m = 0.03;
  /// Also return the table points hit inside the objects' neighbourhood
  /// (within table_margin_m of their footprint, in the grid's field of view).
  bool include_table_points = false;
  double table_margin_m = 0.1;
};

/// One rendered view, in the camera frame C (camera at the origin).
struct SyntheticView {
  std::vector<Eigen::Vector3d> points_C;
  /// Per point: index of the object hit, -1 for the table, -2 for an outlier.
  std::vector<int> labels;
  /// The table plane in C, normal pointing up (towards the camera).
  Plane table_C{Eigen::Vector3d::UnitZ(), 0.0};
  /// Camera pose in world (table) frame.
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  /// Ground-truth objects in C.
  std::vector<Superquadric> objects_C;
};

/// Renders the objects (in W, resting on the table z = 0) from a camera at
/// X_WC by exact ray casting with a z-buffer: each ray keeps its nearest hit
/// among the table plane and all objects, so the table and the objects occlude
/// each other. Adds depth noise and outliers as the options say. Points come
/// in ray order (rows of the grid), outliers last; a view in which no object
/// is visible has no object points.
/// @throws std::invalid_argument for an empty object list, bad options, a
/// camera not above the table, or an object not entirely in front of it.
SyntheticView RenderView(const std::vector<Superquadric>& objects_W, const Eigen::Isometry3d& X_WC,
                         const ViewOptions& options, std::mt19937_64& rng);

}  // namespace sqgrasp
