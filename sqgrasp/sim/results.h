#pragma once

#include <string>
#include <vector>

#include "sqgrasp/sim/clutter_removal.h"

namespace sqgrasp::sim {

/// The schema of the results document (docs/sim.md, "Output").
inline constexpr char kResultsSchema[] = "sqgrasp-sim/1";

/// Successes and attempts of one object type over a run.
struct ObjectTypeTally {
  std::string object;  ///< AttemptRecord::target
  int successes = 0;
  int attempts = 0;
};

/// The attempts of `rounds` counted per target object type, sorted by name
/// (byte order); types never aimed at are absent.
std::vector<ObjectTypeTally> SuccessPerObjectType(const std::vector<RoundRecord>& rounds);

/// The object set a run drew from, as the results document records it.
struct ObjectSetInfo {
  std::string dir;                    ///< where it came from (a directory, or "primitives")
  double max_object_width_m = 0.0;    ///< the ObjectsThatFit limit, m; 0: every type kept
  std::vector<std::string> types;     ///< the types kept, in the set's order
  std::vector<std::string> excluded;  ///< the types the width limit left out
};

/// The `sqgrasp-sim/1` document (RESULTS.json) of a run: the summary (GSR,
/// DR, their 95 % intervals, totals, outcomes, success per object type,
/// planning time per view), the run's wall time (s), object set and physics,
/// and every round with its attempts, in `planner`'s name ("sqgrasp",
/// "baseline", "external"). The text is JSON indented by 2 spaces, keys in
/// the schema's order, ending in a newline, so that every front end writes
/// the same bytes for the same run.
std::string ResultsJson(const std::vector<RoundRecord>& rounds, const ClutterOptions& options,
                        const std::string& planner, const ObjectSetInfo& object_set,
                        double wall_time_s);

}  // namespace sqgrasp::sim
