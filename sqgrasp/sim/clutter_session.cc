#include "sqgrasp/sim/clutter_session.h"

#include <cmath>
#include <fstream>
#include <stdexcept>
#include <utility>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/hash.h"
#include "sqgrasp/geometry/pose.h"
#include "sqgrasp/sim/internal/grasp_moves.h"
#include "sqgrasp/sim/internal/pose_words.h"

namespace sqgrasp::sim {

std::uint64_t RoundSeed(std::uint64_t run_seed, int round_index) {
  return MixSeed(run_seed * 1000003ull + static_cast<std::uint64_t>(round_index));
}

ClutterSession::ClutterSession(const std::vector<ObjectType>& object_set,
                               const ClutterOptions& options)
    : object_set_(object_set), options_(options) {
  options_.Validate();
  if (object_set_.empty()) {
    throw std::invalid_argument(
        "ClutterSession: the object set is empty; load one (LoadObjectSet, PrimitiveObjectSet).");
  }
}

ClutterSession::~ClutterSession() = default;

void ClutterSession::Start(int round_index) {
  if (round_index < 0) {
    throw std::invalid_argument("ClutterSession::Start(): round_index is " +
                                std::to_string(round_index) + "; use >= 0.");
  }
  world_.reset();
  view_.reset();
  view_pcd_path_.clear();
  record_ = RoundRecord();
  round_index_ = round_index;
  view_index_ = 0;
  consecutive_failures_ = 0;
  record_.seed = RoundSeed(options_.seed, round_index);
  world_ = SimWorld::Generate(options_.scenario, object_set_, options_.objects_per_round,
                              record_.seed, options_.physics);
  for (const int i : world_->RemainingObjects()) {
    record_.objects.push_back(world_->object(i).name);
    record_.scales.push_back(world_->object(i).scale);
  }
  view_rng_.seed(MixSeed(record_.seed));
  CheckEnd();
}

const SimWorld& ClutterSession::world() const {
  if (!world_) throw std::logic_error("ClutterSession::world(): no round was started.");
  return *world_;
}

void ClutterSession::RequireRunning(const char* what) const {
  if (!world_) {
    throw std::logic_error(std::string("ClutterSession::") + what +
                           "(): no round was started; call Start() first.");
  }
  if (done()) {
    throw std::logic_error(std::string("ClutterSession::") + what + "(): round " +
                           std::to_string(round_index_) + " is over (" + record_.end_reason +
                           "); start the next round.");
  }
}

Eigen::Isometry3d ClutterSession::NextCamera() {
  // A random azimuth on GIGA's viewing circle.
  const double azimuth = std::uniform_real_distribution<double>(0.0, 2.0 * kPi)(view_rng_);
  return LookAtCamera(Eigen::Vector3d(0.0, 0.0, 0.05), options_.camera_distance_m,
                      options_.camera_elevation_rad, azimuth);
}

const DepthView& ClutterSession::Observe() {
  RequireRunning("Observe");
  if (view_) return *view_;
  const Eigen::Isometry3d X_WC = NextCamera();
  std::vector<std::pair<const TriangleMesh*, Eigen::Isometry3d>> meshes;
  for (const int i : world_->RemainingObjects()) {
    meshes.push_back({&world_->object(i).visual, world_->ObjectPose(i)});
  }
  view_ = renderer_.Render(meshes, X_WC, options_.camera, options_.noise,
                           MixSeed(record_.seed + static_cast<std::uint64_t>(view_index_)));
  if (options_.physics.arm) {
    // The arm's motions are checked against what the camera saw.
    std::vector<Eigen::Vector3d> points_W;
    for (const Eigen::Vector3d& p_C : ViewCloud(*view_).points) {
      if (p_C.allFinite()) points_W.push_back(view_->X_WC * p_C);
    }
    world_->SetObservedPoints(points_W);
  }
  if (!options_.views_dir.empty()) {
    const std::string stem = options_.views_dir + "/round_" + std::to_string(round_index_) +
                             "_view_" + std::to_string(view_index_);
    view_pcd_path_ = stem + ".pcd";
    WriteViewPcd(*view_, view_pcd_path_);
    WriteViewLabelsPcd(*view_, stem + "_labels.pcd");
    std::ofstream(stem + ".json") << "{\"camera_pose\": \"" << internal::PoseWords(X_WC) << "\"}\n";
  }
  return *view_;
}

std::optional<AttemptRecord> ClutterSession::Execute(const GraspProposal& proposal,
                                                     double planning_ms) {
  RequireRunning("Execute");
  if (!IsRigidTransform(proposal.X_WG)) {
    throw std::invalid_argument("SimWorld::ExecuteGrasp(): X_WG is not a finite rigid transform.");
  }
  if (proposal.pre_shape && !(proposal.width_m > 0.0 && std::isfinite(proposal.width_m))) {
    throw std::invalid_argument("ClutterSession::Execute(): the pre-shape width_m is " +
                                std::to_string(proposal.width_m) + "; it must be > 0 m.");
  }
  if (!view_) NextCamera();  // the view this attempt skipped
  const std::vector<int> remaining = world_->RemainingObjects();
  AttemptRecord attempt;
  attempt.grasp = proposal;
  attempt.planning_ms = planning_ms;
  // The object aimed at: the one nearest the TCP.
  double nearest = 1e9;
  for (const int i : remaining) {
    const double d =
        (world_->ObjectPose(i).translation() - attempt.grasp.X_WG.translation()).norm();
    if (d < nearest) {
      nearest = d;
      attempt.target = world_->object(i).name;
    }
  }
  view_.reset();
  view_pcd_path_.clear();
  ++view_index_;
  try {
    attempt.outcome = world_->ExecuteGrasp(attempt.grasp.X_WG, internal::kPregrasp_m,
                                           proposal.pre_shape ? proposal.width_m : 0.0);
  } catch (const std::runtime_error&) {
    // MuJoCo went unstable: the attempt says nothing of the grasp, and the
    // round cannot go on.
    record_.end_reason = "simulation_unstable";
    return std::nullopt;
  }
  if (attempt.outcome.object >= 0) attempt.target = world_->object(attempt.outcome.object).name;
  const bool success = attempt.outcome.result == GraspResult::kSuccess;
  record_.removed += success;
  record_.attempts.push_back(attempt);
  consecutive_failures_ = success ? 0 : consecutive_failures_ + 1;
  world_->Settle();
  if (consecutive_failures_ >= options_.max_consecutive_failures) {
    record_.end_reason = "consecutive_failures";
  } else {
    CheckEnd();
  }
  return attempt;
}

void ClutterSession::NoGrasp(double planning_ms) {
  RequireRunning("NoGrasp");
  view_.reset();
  view_pcd_path_.clear();
  ++view_index_;
  record_.end_reason = "no_grasp";
  record_.planning_ms_no_grasp = planning_ms;
}

void ClutterSession::CheckEnd() {
  if (world_->RemainingObjects().empty()) {
    record_.end_reason = "cleared";
  } else if (static_cast<int>(record_.attempts.size()) >= options_.max_attempts_per_round) {
    record_.end_reason = "attempt_limit";
  }
}

}  // namespace sqgrasp::sim
