#pragma once

#include <Eigen/Core>
#include <string_view>

namespace sqgrasp {

/// Pinhole intrinsics of a depth camera. The camera frame C is the optical
/// frame: +z forward along the optical axis, +x right, +y down; pixel
/// centres lie at integer (u, v), u the column and v the row from the
/// top-left, so the ray of pixel (u, v) runs through ((u − cx)/fx,
/// (v − cy)/fy, 1). The defaults are the simulated camera of DESIGN.md §7
/// (GIGA's single view: 640×480, fx = fy = 540).
struct PinholeCamera {
  /// Image size in pixels.
  int width = 640;
  int height = 480;
  /// Focal lengths and principal point, pixels.
  double fx = 540.0;
  double fy = 540.0;
  double cx = 319.5;
  double cy = 239.5;

  /// Largest side, and largest pixel count, that a camera may have.
  static constexpr int kMaxSide = 1 << 16;
  static constexpr long long kMaxPixels = 1LL << 26;
  /// The renderers' limit of a side (sim/, synthetic/).
  static constexpr int kMaxRenderedSide = 8192;

  /// Pixels in the image.
  long long num_pixels() const { return static_cast<long long>(width) * height; }
  /// Direction (not unit) of the ray through the centre of pixel (u, v), in C.
  Eigen::Vector3d Ray(double u, double v) const {
    return Eigen::Vector3d((u - cx) / fx, (v - cy) / fy, 1.0);
  }

  /// @throws std::invalid_argument naming `owner` and the first bad field: a
  /// side outside [1, max_side] (max_side at most kMaxSide), more than
  /// kMaxPixels pixels, a focal length that is not finite and positive, or a
  /// principal point that is not finite.
  void Validate(std::string_view owner = "PinholeCamera", int max_side = kMaxSide) const;
};

}  // namespace sqgrasp
