#pragma once

#include <cstdint>
#include <string>

#include "sqgrasp/common/pinhole_camera.h"
#include "sqgrasp/common/span.h"
#include "sqgrasp/perception/cloud_io.h"

namespace sqgrasp {

/// Pinhole intrinsics of a depth image, read from a flat YAML map with the
/// keys width, height, fx, fy, cx, cy, depth_scale.
struct DepthIntrinsics {
  /// Image size, focal lengths and principal point, pixels (zero until read).
  PinholeCamera camera{0, 0, 0.0, 0.0, 0.0, 0.0};
  /// Metres per depth unit (0.001 for millimetre PNGs, DESIGN.md §2).
  double depth_scale = 0.0;
};

/// Reads and validates an intrinsics YAML file (see DepthIntrinsics).
/// @throws std::invalid_argument naming the file, the key and the value when
/// the file is missing or not YAML, a key is missing or not a number, width or
/// height is not a positive integer (at most 2^26 pixels in all), fx, fy or
/// depth_scale is not positive, or cx, cy is not finite.
DepthIntrinsics ReadDepthIntrinsics(const std::string& yaml_path);

/// Reads a 16-bit grayscale depth PNG into an organised cloud in the camera
/// frame C (metres; z forward, x right, y down). Pinhole back-projection with
/// pixel centres at integer coordinates: the pixel in column u, row v (from
/// the top-left, starting at 0) with depth d gives
///   z = d * depth_scale,  x = (u - cx) * z / fx,  y = (v - cy) * z / fy.
/// Zero depth is invalid and skipped; source_indices are row-major pixel
/// indices v * width + u; sensor_origin is zero; no labels, no colour.
/// 8-bit (and colour or palette) PNGs are rejected: they carry no metric
/// depth worth trusting, so convert the depth map to 16 bits first.
/// @throws std::invalid_argument naming the file, the value and a fix when
/// the intrinsics are invalid (ReadDepthIntrinsics()), the PNG is missing,
/// corrupt or truncated, is not 16-bit grayscale, its size differs from the
/// intrinsics', every pixel is zero, or the cloud spans over 50 m (a wrong
/// depth_scale).
PointCloud ReadDepthImage(const std::string& png_path, const std::string& intrinsics_path);

/// The back-projection of ReadDepthImage() on depth samples in memory (one
/// per pixel of `camera`, row-major; metres = sample · depth_scale); zero,
/// negative and non-finite samples are pixels without a return. `source`
/// names the samples in messages (the Python module passes "depth").
/// @throws std::invalid_argument naming the source when the camera is
/// invalid, depth_scale is not finite and positive, the sample count is not
/// the camera's pixel count, no sample is valid, or the cloud spans over
/// 50 m.
PointCloud DepthToCloud(const PinholeCamera& camera, double depth_scale,
                        Span<const std::uint16_t> depth, const std::string& source);
PointCloud DepthToCloud(const PinholeCamera& camera, double depth_scale, Span<const float> depth,
                        const std::string& source);
PointCloud DepthToCloud(const PinholeCamera& camera, double depth_scale, Span<const double> depth,
                        const std::string& source);

/// Reads any supported input: a `.png` depth image (then `intrinsics_path` is
/// required) with ReadDepthImage(), anything else with ReadPointCloud() (then
/// `intrinsics_path` must be empty).
/// @throws std::invalid_argument as those functions do, and when the
/// intrinsics are missing for a PNG or given for a PCD/PLY file.
PointCloud ReadCloudInput(const std::string& path, const std::string& intrinsics_path = "");

}  // namespace sqgrasp
