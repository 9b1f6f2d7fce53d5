#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sqgrasp/perception/point_cloud.h"

namespace sqgrasp {

/// Reads a PCD (ascii, binary, binary_compressed; organised or not; fields in
/// any order; float or double coordinates) or PLY file with PCL's I/O,
/// dropping NaN/Inf points. A `label` field may be of any integer type or a
/// float holding a non-negative integer; colour is a packed 4-byte `rgb`
/// (float or integer) or `rgba` field, alpha dropped.
/// Headers are vetted before PCL sees them: sizes the file cannot hold and
/// layouts PCL 1.13 would crash on are rejected (see fuzz/ and
/// scripts/fuzz.sh).
/// @throws std::invalid_argument naming the file when it is missing,
/// unreadable, malformed or truncated, has no x/y/z fields, has a negative
/// or fractional label or an unsupported colour field, has no finite point,
/// or looks like millimetres (extent over 50 m).
PointCloud ReadPointCloud(const std::string& path);

/// Writes the cloud at `input_path` again as a binary PCD at `output_path`:
/// the same points in the same order with the same WIDTH x HEIGHT and
/// VIEWPOINT, every original field except an existing `label` (and PCD
/// padding `_`), plus a uint32 `label` field from `labels_per_file_point`
/// (one per file point, row-major, non-finite points included). For a depth
/// PNG (`intrinsics_path` is then required, see ReadDepthImage()) it writes
/// an organised x y z (float, NaN for zero-depth pixels) + label cloud.
/// The file appears atomically (a temporary file in the same directory,
/// then a rename): on failure no partial output is left.
/// @throws std::invalid_argument when the input cannot be read (as
/// ReadPointCloud() or ReadDepthImage()), when the label count differs from
/// the input's point count, or when the output directory is missing or not
/// writable. @throws std::runtime_error when writing or renaming fails.
void WriteLabelledCloud(const std::string& input_path,
                        const std::vector<std::uint32_t>& labels_per_file_point,
                        const std::string& output_path, const std::string& intrinsics_path = "");

}  // namespace sqgrasp
