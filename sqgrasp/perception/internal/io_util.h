#pragma once

// Helpers shared by the perception readers and writers; not installed.

#include <Eigen/Core>
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace sqgrasp::internal {

/// Extent (largest side of the bounding box) above which a cloud is taken to
/// be in millimetres, or read with a wrong depth scale: no tabletop scene
/// measured in metres is this large.
inline constexpr double kMaxCloudExtentM = 50.0;

/// The extension of `path` in lower case, with its dot (".pcd"), or "".
inline std::string LowercaseExtension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension;
}

/// The largest side of the axis-aligned bounding box of `points` (-inf for
/// none), in their unit: what the readers compare with kMaxCloudExtentM.
inline double Extent(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d min_corner = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max_corner = -min_corner;
  for (const Eigen::Vector3d& p : points) {
    min_corner = min_corner.cwiseMin(p);
    max_corner = max_corner.cwiseMax(p);
  }
  return (max_corner - min_corner).maxCoeff();
}

}  // namespace sqgrasp::internal
