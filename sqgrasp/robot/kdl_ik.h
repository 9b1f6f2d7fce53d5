#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sqgrasp/robot/kinematic_chain.h"

namespace sqgrasp {

/// Settings of KdlIkSolver.
struct KdlIkOptions {
  /// Random in-limit starting configurations tried after the seed (without
  /// a seed, the only starts); at least 1. An unreachable target inside the
  /// reach sphere costs all of them (UR5: about 6 ms with the defaults).
  int restarts = 32;
  /// Levenberg–Marquardt iterations per start.
  int max_iterations = 100;
  /// KDL's stop: norm of the (unit-weighted) pose error twist, metres and
  /// radians mixed.
  double eps = 1e-10;
  /// A solution is accepted when its forward kinematics is this close to the
  /// target: tip position, metres, and rotation angle, radians.
  double position_tolerance_m = 1e-6;
  double orientation_tolerance_rad = 1e-6;
  /// Stop once this many distinct solutions are found.
  int max_solutions = 1;
  /// Seed of the random starts; the same seed gives the same starts on every
  /// call, so Solve() is deterministic.
  std::uint64_t seed = 1;

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Why KdlIkSolver::Solve() stopped.
enum class KdlIkTermination {
  kSolved,              ///< max_solutions distinct solutions found
  kStartsExhausted,     ///< every start tried; fewer solutions (maybe none)
  kOutsideReachSphere,  ///< the target is beyond MaxReach(): no solver run
};

/// What one KdlIkSolver::Solve() call did.
struct KdlIkSummary {
  KdlIkTermination termination = KdlIkTermination::kStartsExhausted;
  int solutions = 0;       ///< distinct solutions returned
  int starts = 0;          ///< LMA runs
  int iterations = 0;      ///< LMA iterations over all runs
  int not_converged = 0;   ///< runs whose result missed the pose tolerances
  int outside_limits = 0;  ///< converged runs outside the joint limits
  int duplicates = 0;      ///< converged in-limit runs that repeated a solution
  int rejected = 0;        ///< new solutions the caller's `accept` turned down
  std::string Message() const;
};

/// Generic numerical inverse kinematics of a KinematicChain: KDL's
/// Levenberg–Marquardt solver (ChainIkSolverPos_LMA, unit weights on
/// position and orientation) from the seed and from random in-limit starts,
/// with a reach-sphere prefilter and a joint-limit post-check (DESIGN.md §6;
/// the closed forms in ur_kinematics.h are far faster for UR arms).
///
/// Immutable after construction; Solve() may be called from several threads
/// at once. The KDL chain is shared read-only (its joints are all RotZ, TransZ
/// or fixed, which keep no cache, unlike KDL's RotAxis joints), and each call
/// builds its own LMA solver, whose workspace it mutates: a few allocations,
/// measured at 0.2–0.3 µs for 6–7 joints, against about 0.15 ms per LMA run
/// (bench/robot_benchmark.cc: BM_KdlIkSeeded, a call that needs no
/// iteration, bounds the whole per-call overhead at about 5 µs, most of it
/// inside KDL).
class KdlIkSolver {
 public:
  /// @throws std::invalid_argument when the options are invalid.
  explicit KdlIkSolver(KinematicChain chain, KdlIkOptions options = {});

  const KinematicChain& chain() const { return chain_; }
  const KdlIkOptions& options() const { return options_; }

  /// Joint solutions q with chain().TipPose(q) = X_BT (tip in the base
  /// frame B) within the tolerances and inside the joint limits, revolute
  /// angles moved by multiples of 2π to their in-limit value nearest the
  /// solver's (continuous joints into [−π, π]). Distinct: any two differ by
  /// more than 1e-6 in some joint, revolute angles compared modulo 2π.
  /// Targets farther than chain().MaxReach() from chain().ReachCenter() are
  /// rejected without running the solver. Starts: `seed` if given, then
  /// options().restarts random ones; stops after options().max_solutions.
  /// With `accept`, only solutions it returns true for count (and are
  /// returned); the others are skipped and the search goes on, e.g. past
  /// solutions in collision.
  /// @throws std::invalid_argument when X_BT is not finite or seed has the
  /// wrong size or is not finite.
  std::vector<Eigen::VectorXd> Solve(
      const Eigen::Isometry3d& X_BT, const Eigen::VectorXd* seed = nullptr,
      KdlIkSummary* summary = nullptr,
      const std::function<bool(const Eigen::VectorXd&)>& accept = {}) const;

 private:
  struct Kdl;  // the KDL chain, shared by copies; KDL types stay out of this header

  KinematicChain chain_;
  KdlIkOptions options_;
  std::shared_ptr<const Kdl> kdl_;
};

}  // namespace sqgrasp
