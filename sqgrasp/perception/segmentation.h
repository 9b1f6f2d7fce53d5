#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/perception/point_cloud.h"

namespace sqgrasp {

/// How objects above the table are split (thesis ch. 2.6–2.7).
enum class SegmentationMode {
  /// Connected components at a distance tolerance (thesis ch. 2.6). Fast;
  /// merges objects that touch.
  kEuclidean,
  /// Components of the locally convex connections (the LCCP criterion of
  /// Stein et al., CVPR 2014, thesis eq. 2.2, applied to voxels): cuts the
  /// concave seams where objects touch or stand on each other.
  kTouching,
};
std::string ToString(SegmentationMode mode);
/// @throws std::invalid_argument for a name other than "euclidean" or "touching".
SegmentationMode ParseSegmentationMode(const std::string& name);

/// An axis-aligned box in the cloud's frame, metres.
struct CropBox {
  Eigen::Vector3d min_m = Eigen::Vector3d::Constant(-1.0);
  Eigen::Vector3d max_m = Eigen::Vector3d::Constant(1.0);
};

/// Every parameter of SegmentScene, with the defaults used by the CLI and the
/// benchmarks (docs/perception.md says how each was chosen).
struct SegmentationOptions {
  SegmentationMode mode = SegmentationMode::kTouching;
  /// Points outside the box are ignored (label 0).
  std::optional<CropBox> crop_box;
  /// Voxel-grid cell; every step after the voxel grid works on cell centroids.
  double voxel_size_m = 0.005;

  // Table (thesis ch. 2.5): seeded RANSAC, least-squares refit, convex hull.
  /// Inlier distance of the RANSAC plane and of the table label.
  double table_distance_m = 0.01;
  int table_ransac_iterations = 400;
  /// Cells each hypothesis is scored on (a fixed random subset; all cells
  /// when there are fewer).
  int table_ransac_sample_size = 4000;
  /// A plane whose normal is more than this from the line of sight to the
  /// sensor is not a table seen by the camera.
  double table_max_view_angle_deg = 80.0;
  /// "Up" in the cloud's frame as far as it is known: for a camera frame
  /// (x right, y down, z forward) of an upright camera, -y. A plane whose up
  /// normal is more than table_max_up_angle_deg from it is seen from below
  /// (a ceiling, an overhang, the far side of a tilted wall) and is not a
  /// table; the default 100° still accepts a camera looking straight down.
  /// A zero vector disables the test.
  Eigen::Vector3d table_up_hint = -Eigen::Vector3d::UnitY();
  double table_max_up_angle_deg = 100.0;
  /// The table is the largest (by cells, i.e. area) connected patch of plane
  /// inliers at this gap.
  double table_patch_gap_m = 0.03;
  /// The table must be flat: the median angle between its local surface
  /// normals (over normal_radius_m) and the plane's normal at most this. A
  /// table's normals scatter by the sensor's noise, a few degrees; a slab
  /// through a curved surface (the side of an object scanned all round)
  /// tilts them by tens.
  double table_max_median_tilt_deg = 15.0;

  // Objects: points above the plane inside the hull prism.
  /// Points closer to the plane than this belong to the table, not an object.
  double object_min_height_m = 0.005;
  /// An object must reach this high above the plane somewhere: lower
  /// components are table texture or sensor noise.
  double object_min_top_m = 0.01;
  /// Points farther above the plane than this are ignored.
  double object_max_height_m = 1.0;
  /// Objects with fewer input points (counted before the voxel grid: all
  /// points of the object's cells, including the few at or below the plane
  /// that are then labelled table) are dropped.
  int min_object_points = 100;

  /// Euclidean mode: largest gap inside an object.
  double cluster_tolerance_m = 0.015;

  /// Touching mode: radius of the normal estimate (PCA of the cell centroids).
  double normal_radius_m = 0.02;
  /// Touching mode: cells closer than this are neighbours.
  double adjacency_m = 0.009;
  /// Touching mode: neighbours whose normals differ by less than this are
  /// joined even when the connection is concave (LCCP's β_thresh).
  double concavity_tolerance_deg = 10.0;
  /// Touching mode: a cell lying this far behind its neighbours' mean plane
  /// (seen from the sensor) is in a valley, the seam where objects meet.
  double concavity_depth_m = 0.002;

  /// Touching mode, organised clouds only: cells where the range jumps
  /// between neighbouring pixels by more than the sensor's noise allows are
  /// seams too (docs/perception.md, "Depth discontinuities"). Unorganised
  /// clouds are segmented without it.
  bool depth_discontinuities = false;
  /// Axial depth noise of the sensor at 1 m; it grows with the square of the
  /// range (Khoshelham & Elberink 2012: about 1.5 mm at 1 m for a Kinect;
  /// Nguyen et al. 2012: 1.9 mm).
  double depth_noise_at_1m_m = 0.002;
  /// A jump is a discontinuity beyond this many standard deviations of the
  /// difference of two independent readings (√2 σ).
  double depth_jump_sigmas = 3.0;

  /// Touching mode, clouds with colour only: the connection between two
  /// cells whose mean colours differ in chroma by more than
  /// colour_max_chroma_distance is cut, however convex (docs/perception.md,
  /// "Colour"). Chroma is the (a*, b*) plane of CIELAB: a change of lighting
  /// or shading moves L* far more than it. Clouds without colour are
  /// segmented without it. Off: on mOSD it only costs precision (printed
  /// boxes are cut along their print).
  bool colour_seams = false;
  double colour_max_chroma_distance = 20.0;

  /// RANSAC seed: the same seed and input give the same result.
  std::uint64_t seed = 0;

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// The support surface found in a scene.
struct TableEstimate {
  /// Up normal towards the sensor's side, n·p + d = 0 (DESIGN.md §2).
  Plane plane{Eigen::Vector3d::UnitZ(), 0.0};
  /// Convex hull of the table patch on the plane, counter-clockwise seen from above.
  std::vector<Eigen::Vector3d> hull_m;
  /// Input points labelled table.
  int num_points = 0;
};

/// One object above the table.
struct SceneObject {
  /// Indices into the input points (full resolution).
  std::vector<int> point_indices;
  /// Centroids of its voxel-grid cells: a density-even cloud for fitting.
  std::vector<Eigen::Vector3d> cell_points;
  /// Axis-aligned bounds of its input points, metres.
  Eigen::AlignedBox3d bounds;
};

enum class SegmentationStatus {
  kOk,
  /// No plane facing the sensor was found: nothing is labelled.
  kNoTable,
};
std::string ToString(SegmentationStatus status);

/// Labels per input point (0 background or invalid, 1 table, 2, 3, ...
/// objects in the order of `objects`).
constexpr std::uint32_t kBackgroundLabel = 0;
constexpr std::uint32_t kTableLabel = 1;
constexpr std::uint32_t kFirstObjectLabel = 2;

struct Segmentation {
  SegmentationStatus status = SegmentationStatus::kOk;
  std::string message;
  std::optional<TableEstimate> table;
  /// Sorted by decreasing point count.
  std::vector<SceneObject> objects;
  /// One label per input point.
  std::vector<std::uint32_t> labels;
  /// Single-thread wall time of SegmentScene, milliseconds.
  double time_ms = 0.0;
};

/// Finds the table and the objects on it (thesis ch. 2.5–2.7, 5.3.1). Works the
/// same for organised and unorganised clouds unless depth_discontinuities is
/// on (it reads the pixel grid); colours are used only with colour_seams on. The cloud's sensor
/// origin orients the table normal and the surface normals. Labels are one per cloud point.
/// Deterministic for given points, options and seed.
/// @throws std::invalid_argument for invalid options, an inconsistent cloud
/// (CloudView::Validate()) or non-finite points.
Segmentation SegmentScene(const CloudView& cloud, const SegmentationOptions& options = {});

/// The same for bare points, `sensor_origin` in their frame.
Segmentation SegmentScene(const std::vector<Eigen::Vector3d>& points,
                          const Eigen::Vector3d& sensor_origin,
                          const SegmentationOptions& options = {});

/// Spreads per-point labels to the points of the file: `source_indices[i]` is
/// the file index of point i; file points without a point get label 0.
/// @throws std::invalid_argument when sizes disagree or an index is out of range.
std::vector<std::uint32_t> LabelsPerFilePoint(const std::vector<std::uint32_t>& labels,
                                              const std::vector<int>& source_indices,
                                              int num_source_points);

}  // namespace sqgrasp
