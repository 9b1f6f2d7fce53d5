#pragma once

#include <string>

#include "sqgrasp/robot/reach_map.h"

namespace sqgrasp {

/// Writes the map as Reuleaux's HDF5 layout (DESIGN.md §6), for its tools:
/// `/Spheres/sphere_dataset`, S×4 float [x y z RI] of the spheres with
/// RI > 0, with the float attribute `Resolution` (metres); and
/// `/Poses/poses_dataset`, N×10 float [sphere x y z, pose x y z, qx qy qz qw]
/// of every reachable pose (the flange pose; quaternion x, y, z, w as
/// Reuleaux stores it). Written to a temporary file beside `path`, then
/// renamed: no partial file on failure.
/// @throws std::invalid_argument naming the path when it cannot be written.
void WriteReuleauxHdf5(const ReachabilityMap& map, const std::string& path);

}  // namespace sqgrasp
