#pragma once

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "sqgrasp/common/pinhole_camera.h"
#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/geometry/superquadric.h"

namespace sqgrasp {

/// A tabletop rendered per pixel.
struct DepthImageOptions {
  /// The camera (C: +z optical axis, +x right, +y down; the defaults are the
  /// simulated camera of DESIGN.md §7, 640×480, fx = fy = 540).
  PinholeCamera camera;
  /// Returns deeper than this (along the optical axis z) are dropped, metres.
  double max_range_m = 3.0;
  /// The table is the rectangle |x| <= half_size.x(), |y| <= half_size.y()
  /// of the plane z = 0 in W; beyond it there is no return.
  Eigen::Vector2d table_half_size_m{0.5, 0.4};
  /// Gaussian depth noise (standard deviation, metres) at 1 m; it grows with
  /// the square of the depth, as for structured-light sensors.
  double depth_noise_at_1m_m = 0.002;
};

/// The valid pixels of one depth image, in the camera frame C.
struct DepthImage {
  std::vector<Eigen::Vector3d> points_C;
  /// Per point: its pixel index v·width + u, and the object hit (−1 table).
  std::vector<int> pixels;
  std::vector<int> labels;
  int width = 0;
  int height = 0;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  /// The objects and the table plane in C.
  std::vector<Superquadric> objects_C;
  Plane table_C{Eigen::Vector3d::UnitZ(), 0.0};
};

/// Ray casts every pixel against the objects (in W, on the table z = 0) and
/// the finite table, keeping the nearest hit, with depth noise along the ray.
/// @throws std::invalid_argument for bad options or a camera not above the
/// table.
DepthImage RenderDepthImage(const std::vector<Superquadric>& objects_W,
                            const Eigen::Isometry3d& X_WC, const DepthImageOptions& options,
                            std::mt19937_64& rng);

/// The bundled demo scene: a table and five objects of different kinds (a
/// box, a cylinder, a ball, a rounded box lying on its side and a pinched
/// superquadric), resting on the table z = 0 of W, and a camera 0.75 m away
/// looking down at them.
struct DemoScene {
  std::vector<Superquadric> objects_W;
  std::vector<const char*> names;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
};
DemoScene MakeDemoScene();

}  // namespace sqgrasp
