#pragma once

// `sqgrasp-bench-plan --coverage DIR`: which hand-sized objects of real scenes
// get a grasp, why the others do not, and the plan time's tail (issue 18).

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/geometry/superquadric.h"

namespace sqgrasp::bench {

/// A model's narrowest width across directions parallel to the table (the
/// support function both ways, min over `directions` headings), metres.
double NarrowestHorizontalWidth(const Superquadric& model, const Plane& table,
                                int directions = 180);

/// The definition of "hand-sized" (issue 18): the fitted model's narrowest
/// horizontal width in [min_width_m, max_width_m] and at least min_points
/// input points.
struct HandSized {
  double min_width_m = 0.015;
  double max_width_m = 0.075;
  int min_points = 500;
};

struct CoverageArgs {
  std::string dir;     ///< every .pcd / .ply file in it, sorted by name
  std::string output;  ///< JSON; empty: stdout
  int threads = 2;     ///< the planner's threads (the budget is for two)
  int repeats = 3;     ///< timed plans per scene (the median is the scene's time)
  HandSized hand_sized;
  /// Planner options changed from the defaults, for ablations (`--set
  /// KEY=VALUE`): grasp_budget_ms, exact_collision (0/1),
  /// free_space_margin_m, extra_heights, sampled_headings.
  std::vector<std::pair<std::string, std::string>> set;
};

/// Runs the benchmark; returns the process exit code (2 for bad arguments or
/// an unreadable directory, with a message on stderr).
int RunCoverage(const CoverageArgs& args);

}  // namespace sqgrasp::bench
