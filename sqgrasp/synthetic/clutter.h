#pragma once

#include <random>
#include <vector>

#include "sqgrasp/geometry/superquadric.h"
#include "sqgrasp/synthetic/view.h"

namespace sqgrasp {

/// A cluttered tabletop: several random superquadrics resting on the table
/// z = 0 of W, packed around the origin so that neighbours touch or nearly
/// touch (for segmentation benchmarks of touching objects).
struct ClutterOptions {
  int num_objects = 8;
  /// Shapes of the objects (sizes of household objects by default).
  RandomShapeOptions shape{0.02, 0.06, 0.1, 1.9, 0.25};
  /// Gap between the footprint circles of neighbours, uniform in this range;
  /// 0 is touching (circles that touch; boxes then touch at most at corners).
  double min_gap_m = 0.0;
  double max_gap_m = 0.005;
  /// Candidate positions tried per object; the one nearest the origin wins.
  int candidates = 200;
};

/// Places the objects one by one, each at the free candidate position
/// nearest the origin, its footprint (the circle around its centre that holds
/// its extent in x and y) a random gap away from the others'.
/// @throws std::invalid_argument for bad options.
std::vector<Superquadric> RandomClutter(std::mt19937_64& rng, const ClutterOptions& options = {});

}  // namespace sqgrasp
