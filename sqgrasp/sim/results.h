#pragma once

#include <string>
#include <utility>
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
/// the same bytes for the same run. A round's `round` is its
/// RoundRecord::index. The document of a shard (options.shard.count > 1)
/// also holds what MergeShardResults() needs to rebuild the run exactly:
/// `shard` (index, count, and every option of the run) after `seed`, each
/// round's `planning_ms_no_grasp`, and each grasp's pose as `X_WG` (3 rows
/// of 4 numbers: rotation and translation). A whole run's has none of them.
std::string ResultsJson(const std::vector<RoundRecord>& rounds, const ClutterOptions& options,
                        const std::string& planner, const ObjectSetInfo& object_set,
                        double wall_time_s);

/// A run rebuilt from its shards' documents: what ResultsJson() needs to
/// write the document of the whole run.
struct MergedRun {
  std::vector<RoundRecord> rounds;  ///< every round of the run, in order
  ClutterOptions options;           ///< the run's, shard {0, 1}; views_dir empty
  std::string planner;
  ObjectSetInfo object_set;
  double wall_time_s = 0.0;  ///< the sum of the shards' wall times (CPU-time-like)
};

/// Merges the results documents of the shards of one run, given as (name,
/// text) pairs in any order: ResultsJson() of the result is the document the
/// unsharded run writes, but for `wall_time_s`. Totals, intervals, tallies
/// and planning times are recomputed from the rounds, not added up.
/// @throws std::invalid_argument naming the document and the problem: not
/// JSON or not a shard's sqgrasp-sim/1 document; shards of different runs
/// (the first field that differs); two documents of the same shard; a
/// missing shard; rounds that are not the shard's.
MergedRun MergeShardResults(const std::vector<std::pair<std::string, std::string>>& documents);

}  // namespace sqgrasp::sim
