#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "sqgrasp/sim/clutter_removal.h"
#include "sqgrasp/sim/depth_renderer.h"
#include "sqgrasp/sim/object_set.h"
#include "sqgrasp/sim/physics.h"

namespace sqgrasp::sim {

/// The seed of round `round_index` of a run seeded `run_seed`:
/// MixSeed(run_seed · 1000003 + round_index), the same whatever rounds run
/// before it (RunClutterRemoval and `sqgrasp-sim --seed`).
std::uint64_t RoundSeed(std::uint64_t run_seed, int round_index);

/// One round of the clutter-removal protocol at a time, step by step
/// (RunClutterRemoval is a loop over it; the Python environment drives it
/// directly): Start() a round, then Observe() a view, plan on it, and
/// Execute() the best grasp (or NoGrasp()), until done(). It holds the round's
/// world, the view generator and the attempt and failure counters, and builds
/// the RoundRecord as RunClutterRemoval records it. Views and grasps follow
/// the same seeds as RunClutterRemoval, so a session fed the same proposals
/// records the same round. Not copyable; one thread at a time.
class ClutterSession {
 public:
  /// `object_set` must outlive the session.
  /// @throws std::invalid_argument for bad options (ClutterOptions::Validate;
  /// `rounds` is not used) or an empty object set.
  ClutterSession(const std::vector<ObjectType>& object_set, const ClutterOptions& options);
  ~ClutterSession();
  ClutterSession(const ClutterSession&) = delete;
  ClutterSession& operator=(const ClutterSession&) = delete;

  const ClutterOptions& options() const { return options_; }

  /// Starts round `round_index` (>= 0) of the run seeded options().seed: its
  /// world generated from RoundSeed(seed, round_index) and settled, the
  /// previous round (if any) dropped. The round may be over at once (every
  /// object fell off the table: "cleared").
  /// @throws std::invalid_argument for a negative index.
  void Start(int round_index);

  /// A round is running or over (Start() was called).
  bool started() const { return world_ != nullptr; }
  /// The round is over (record().end_reason says why).
  bool done() const { return !record_.end_reason.empty(); }
  int round_index() const { return round_index_; }
  /// Views taken so far this round (the next view's index).
  int view_index() const { return view_index_; }

  /// The view of the next attempt: the camera on the viewing circle at the
  /// next azimuth of the round's view generator, the remaining objects
  /// rendered with noise seeded MixSeed(round seed + view index). The view
  /// stays the current one (Observe() returns it again) until Execute() or
  /// NoGrasp(). With options().views_dir it is written there as
  /// round_R_view_V.pcd and .json (view_pcd_path()).
  /// @throws std::logic_error when no round is running (not started, or done).
  const DepthView& Observe();
  /// The PCD the current view was written to; empty without views_dir.
  const std::string& view_pcd_path() const { return view_pcd_path_; }

  /// Executes `proposal` (X_WG in W; the hand pre-shaped to its width when
  /// proposal.pre_shape, else fully open) as the round's next attempt, planned
  /// in `planning_ms`, and updates the round: an attempt record (its target
  /// the object held or touched, else the remaining one nearest the TCP), the
  /// objects removed, and the end of the round after max_consecutive_failures
  /// failures in a row, a cleared table or max_attempts_per_round attempts.
  /// Without a current view, the view this attempt would have had is skipped
  /// (its azimuth drawn), so later views stay those of RunClutterRemoval.
  /// Returns the attempt; nothing when MuJoCo diverged (the round then ends as
  /// "simulation_unstable" and the attempt is not counted).
  /// @throws std::logic_error when no round is running; std::invalid_argument
  /// for a pose that is not a finite rigid transform or a bad width (as
  /// SimWorld::ExecuteGrasp), the round unchanged.
  std::optional<AttemptRecord> Execute(const GraspProposal& proposal, double planning_ms);
  /// The planner found no grasp on the current view, in `planning_ms`: the
  /// round ends as "no_grasp".
  /// @throws std::logic_error when no round is running.
  void NoGrasp(double planning_ms);

  /// The round so far (complete once done()).
  const RoundRecord& record() const { return record_; }
  /// The round's world (for inspection).
  /// @throws std::logic_error before Start().
  const SimWorld& world() const;

 private:
  void RequireRunning(const char* what) const;
  // Draws the camera pose of the next view.
  Eigen::Isometry3d NextCamera();
  // Ends the round when the table is clear or the attempt limit is reached.
  void CheckEnd();

  const std::vector<ObjectType>& object_set_;
  ClutterOptions options_;
  DepthRenderer renderer_;
  std::unique_ptr<SimWorld> world_;
  RoundRecord record_;
  int round_index_ = -1;
  int view_index_ = 0;
  int consecutive_failures_ = 0;
  std::mt19937_64 view_rng_;
  std::optional<DepthView> view_;
  std::string view_pcd_path_;
};

}  // namespace sqgrasp::sim
