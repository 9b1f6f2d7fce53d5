#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace sqgrasp {

/// A cloud read from disk, in the file's own frame (metres).
struct LoadedCloud {
  /// Finite points only, in file order.
  std::vector<Eigen::Vector3d> points;
  /// For each kept point, its index in the file (row-major for organised clouds).
  std::vector<int> source_indices;
  /// Points in the file, including non-finite ones.
  int num_file_points = 0;
  /// Organised size (height 1 for unorganised clouds).
  int width = 0;
  int height = 0;
  /// Sensor origin: the PCD VIEWPOINT translation (its rotation is ignored,
  /// DESIGN.md §2); zero for PLY.
  Eigen::Vector3d sensor_origin = Eigen::Vector3d::Zero();
};

/// Reads a PCD (ascii, binary, binary_compressed) or PLY file with PCL's I/O,
/// dropping NaN/Inf points.
/// @throws std::invalid_argument naming the file when it is missing,
/// unreadable, malformed, has no x/y/z fields, has no finite point, or looks
/// like millimetres (extent over 50 m).
LoadedCloud ReadPointCloud(const std::string& path);

}  // namespace sqgrasp
