#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "sqgrasp/common/span.h"

namespace sqgrasp {

/// A cloud in the sensor's frame (the camera frame C of the file or view),
/// metres: what the readers return and the simulator renders. It owns its
/// arrays; the pipeline reads it through a CloudView.
struct PointCloud {
  /// Finite points only, in source order.
  std::vector<Eigen::Vector3d> points;
  /// Colour per point packed as 0x00RRGGBB (from a PCD `rgb`/`rgba` field or
  /// PLY red/green/blue); empty when the source has no colour.
  std::vector<std::uint32_t> rgb;
  /// For each point, its index in the source: the pixel v·width + u of an
  /// organised cloud (row-major), the point's position in an unorganised file.
  std::vector<int> source_indices;
  /// Points in the source, non-finite ones (pixels without a return) included.
  int num_source_points = 0;
  /// The source's grid: width × height for an organised cloud, N × 1 for an
  /// unorganised one.
  int width = 0;
  int height = 0;
  /// Sensor origin in the cloud's frame: the PCD VIEWPOINT translation (its
  /// rotation is ignored, DESIGN.md §2); zero for PLY and depth images.
  Eigen::Vector3d sensor_origin = Eigen::Vector3d::Zero();
  /// The file's `label` field, one per point; empty when the file has none.
  /// For evaluation only: nothing in the pipeline reads it (DESIGN.md §3).
  std::vector<std::uint32_t> labels;

  /// Organised: the points come from a width × height pixel grid (PCL's
  /// convention: height > 1).
  bool organised() const { return height > 1; }
};

/// The one cloud input of the pipeline (SegmentScene, FitScene,
/// Planner::Plan): points plus, where the source has them, colours, the
/// organised grid and the sensor origin. A view, not a copy: it reads a
/// PointCloud (implicitly) or the caller's own arrays — an (N, 3) float64
/// array is N Eigen::Vector3d in memory — which must outlive the call.
struct CloudView {
  /// Finite points, metres, in the sensor's frame.
  Span<const Eigen::Vector3d> points;
  /// Empty, or one 0x00RRGGBB colour per point.
  Span<const std::uint32_t> rgb;
  /// Empty (unorganised), or per point its pixel v·width + u in the grid.
  Span<const int> source_indices;
  /// The pixel grid of an organised cloud (0 × 0, or N × 1, when unorganised).
  int width = 0;
  int height = 0;
  /// The sensor's origin in the cloud's frame.
  Eigen::Vector3d sensor_origin = Eigen::Vector3d::Zero();

  CloudView() = default;
  /// Points alone (unorganised, no colour).
  CloudView(Span<const Eigen::Vector3d> points_C, const Eigen::Vector3d& sensor_origin_C)
      : points(points_C), sensor_origin(sensor_origin_C) {}
  /// Everything the cloud has, without copying.
  CloudView(const PointCloud& cloud)  // NOLINT(google-explicit-constructor): a view of it
      : points(cloud.points),
        rgb(cloud.rgb),
        source_indices(cloud.organised() ? Span<const int>(cloud.source_indices)
                                         : Span<const int>()),
        width(cloud.organised() ? cloud.width : 0),
        height(cloud.organised() ? cloud.height : 0),
        sensor_origin(cloud.sensor_origin) {}

  /// Organised: a width × height grid (height > 1) with a pixel per point.
  bool organised() const { return height > 1; }

  /// @throws std::invalid_argument naming `caller` and the first problem:
  /// rgb or source_indices neither empty nor one per point, a grid without
  /// indices (or indices without a grid), a pixel index outside the grid, or
  /// a non-finite sensor origin.
  void Validate(const char* caller) const;
};

}  // namespace sqgrasp
