#include "sqgrasp/sim/clutter_removal.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/format.h"
#include "sqgrasp/common/stopwatch.h"
#include "sqgrasp/perception/segmentation.h"
#include "sqgrasp/pipeline/planner.h"
#include "sqgrasp/pipeline/robot_filter.h"
#include "sqgrasp/sim/clutter_session.h"
#include "sqgrasp/sim/internal/grasp_moves.h"
#include "sqgrasp/sim/internal/pose_words.h"

namespace sqgrasp::sim {
namespace {

void ReplaceAll(std::string* text, const std::string& from, const std::string& to) {
  for (std::size_t at = text->find(from); at != std::string::npos;
       at = text->find(from, at + to.size())) {
    text->replace(at, from.size(), to);
  }
}

// With an arm: the ranked grasps whose motion is checked.
constexpr std::size_t kMotionChecked = 30;

}  // namespace

SimPlanner SqgraspPlanner(std::shared_ptr<const SimArm> ik_filter,
                          std::shared_ptr<const ReachabilityMap> reach) {
  // The defaults, but without the grasp stage's wall-time budget: a run is
  // then the same on any machine and under any load (shards merge into the
  // whole run, the Python run equals the CLI's). The budget cuts nothing on
  // these views anyway (docs/sim.md).
  PlannerOptions options;
  options.grasp_budget_ms = 0.0;
  if (reach && !ik_filter) {
    throw std::invalid_argument("SqgraspPlanner(): a reachability map needs the arm (ik_filter).");
  }
  if (reach &&
      (reach->robot() != ik_filter->robot().name() || reach->dof() != ik_filter->robot().dof())) {
    throw std::invalid_argument("SqgraspPlanner(): the reachability map is for " + reach->robot() +
                                ", not " + ik_filter->robot().name() +
                                "; build it for the same arm.");
  }
  auto planner = std::make_shared<const Planner>(options);
  return [planner, options, ik_filter, reach](const PlannerInput& input) {
    const DepthView& view = *input.view;
    PlanResult plan;
    if (ik_filter) {
      // The filter depends on the view: the planner's frame is the camera's.
      PlannerOptions filtered = options;
      std::optional<ReachabilityMap> map;
      if (reach) map = *reach;
      RobotFilter(ik_filter->robot(), ik_filter->X_WB().inverse() * view.X_WC, filtered.gripper,
                  std::move(map))
          .ApplyTo(&filtered.grasp);
      const PointCloud cloud_C = ViewCloud(view);
      plan = Planner(filtered).Plan(cloud_C);
      // Then the arm's motion for the ranked grasps, best first, as the
      // simulator will plan it (from home, against the observed points):
      // the grasps it finds no motion for are dropped.
      std::vector<Eigen::Vector3d> points_W;
      for (const Eigen::Vector3d& p_C : cloud_C.points) {
        if (p_C.allFinite()) points_W.push_back(view.X_WC * p_C);
      }
      const ObstaclePoints points(points_W);
      std::vector<GraspProposal> proposals;
      for (std::size_t r = 0; r < plan.ranking.size() && r < kMotionChecked; ++r) {
        const Grasp& grasp = plan.RankedGraspAt(r);
        const Eigen::Isometry3d X_WG = view.X_WC * grasp.X_WG;
        const internal::GraspMoves moves = internal::PlanMoves(X_WG, internal::kPregrasp_m);
        const ArmPlan motion =
            PlanArmAttempt(*ik_filter, ik_filter->home(), moves.X_WP, X_WG, moves.lift_W,
                           ik_filter->hand().max_opening_m, points, ArmMotionOptions());
        if (motion.failure == ArmPlanFailure::kNone) {
          proposals.push_back({X_WG, grasp.width_m, grasp.score});
        }
      }
      return proposals;
    }
    plan = planner->Plan(ViewCloud(view));
    std::vector<GraspProposal> proposals;
    for (std::size_t r = 0; r < plan.ranking.size(); ++r) {
      const Grasp& grasp = plan.RankedGraspAt(r);
      proposals.push_back({view.X_WC * grasp.X_WG, grasp.width_m, grasp.score});
    }
    return proposals;
  };
}

SimPlanner BaselinePlanner() {
  return [](const PlannerInput& input) {
    const DepthView& view = *input.view;
    const PointCloud cloud_C = ViewCloud(view);
    const std::vector<Eigen::Vector3d>& points_C = cloud_C.points;
    std::vector<GraspProposal> proposals;
    if (points_C.empty()) return proposals;
    const Segmentation segmentation = SegmentScene(cloud_C);
    for (const SceneObject& object : segmentation.objects) {
      // Centroid and horizontal spread in W.
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      for (const int i : object.point_indices) centroid += view.X_WC * points_C[i];
      centroid /= static_cast<double>(object.point_indices.size());
      Eigen::Matrix2d spread = Eigen::Matrix2d::Zero();
      for (const int i : object.point_indices) {
        const Eigen::Vector2d d = (view.X_WC * points_C[i]).head<2>() - centroid.head<2>();
        spread += d * d.transpose();
      }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> pca(spread);
      const Eigen::Vector2d narrow = pca.eigenvectors().col(0);  // smallest eigenvalue
      Eigen::Matrix3d R;
      R.col(2) = -Eigen::Vector3d::UnitZ();                     // straight down
      R.col(1) = Eigen::Vector3d(narrow.x(), narrow.y(), 0.0);  // closing
      R.col(0) = R.col(1).cross(R.col(2));
      Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
      X_WG.linear() = R;
      X_WG.translation() = centroid;
      proposals.push_back({X_WG, 0.08, static_cast<double>(object.point_indices.size())});
    }
    return proposals;
  };
}

SimPlanner ExternalPlanner(const std::string& command, const std::string& work_dir) {
  auto calls = std::make_shared<int>(0);
  return [command, work_dir, calls](const PlannerInput& input) {
    const DepthView& view = *input.view;
    const std::string stem = work_dir + "/planner_" + std::to_string((*calls)++);
    std::string pcd = input.pcd_path;
    if (pcd.empty()) {
      pcd = stem + ".pcd";
      WriteViewPcd(view, pcd);
    }
    const std::string out = stem + ".json";
    std::filesystem::remove(out);
    std::string line = command;
    ReplaceAll(&line, "{pcd}", pcd);
    ReplaceAll(&line, "{camera_pose}", internal::PoseWords(view.X_WC));
    ReplaceAll(&line, "{out_json}", out);
    const int status = std::system(line.c_str());
    if (status != 0) {
      throw std::invalid_argument("--planner-cmd '" + line + "' failed with status " +
                                  std::to_string(status) + ".");
    }
    std::ifstream in(out);
    if (!in) {
      throw std::invalid_argument("--planner-cmd '" + line + "' wrote no " + out + ".");
    }
    nlohmann::json doc;
    try {
      doc = nlohmann::json::parse(in);
      const bool camera = doc.value("frame", std::string("camera")) == "camera";
      std::vector<GraspProposal> proposals;
      for (const nlohmann::json& g : doc.at("grasps")) {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        const auto& q = g.at("orientation_wxyz");
        X.linear() = Eigen::Quaterniond(q.at(0).get<double>(), q.at(1).get<double>(),
                                        q.at(2).get<double>(), q.at(3).get<double>())
                         .normalized()
                         .toRotationMatrix();
        for (int k = 0; k < 3; ++k) X.translation()[k] = g.at("position_m").at(k).get<double>();
        if (!X.matrix().allFinite()) throw std::runtime_error("a grasp is not finite");
        proposals.push_back(
            {camera ? view.X_WC * X : X, g.value("width_m", 0.08), g.value("score", 0.0)});
      }
      return proposals;
    } catch (const std::exception& e) {
      throw std::invalid_argument("--planner-cmd output " + out + " is not sqgrasp/1 grasps (" +
                                  e.what() + ").");
    }
  };
}

void ClutterOptions::Validate() const {
  // The convention of CheckOption, with every digit of the value (its
  // messages have always shown them).
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    throw std::invalid_argument("ClutterOptions: " + field + " is " + FormatNumber(value, 17) +
                                "; " + rule + ".");
  };
  if (rounds < 1 || rounds > 100000) fail("rounds", rounds, "use 1-100000");
  if (objects_per_round < 1 || objects_per_round > 20) {
    fail("objects_per_round", objects_per_round, "use 1-20");
  }
  if (max_attempts_per_round < 1)
    fail("max_attempts_per_round", max_attempts_per_round, "use >= 1");
  if (max_consecutive_failures < 1) {
    fail("max_consecutive_failures", max_consecutive_failures, "use >= 1");
  }
  if (!(camera_distance_m > 0.2 && camera_distance_m < 3.0)) {
    fail("camera_distance_m", camera_distance_m, "use 0.2-3 m");
  }
  if (!(camera_elevation_rad > 0.1 && camera_elevation_rad <= 0.5 * kPi)) {
    fail("camera_elevation_rad", camera_elevation_rad, "use 0.1 to pi/2");
  }
  shard.Validate("ClutterOptions");
  if (shard.count > rounds) {
    throw std::invalid_argument("ClutterOptions: shard " + shard.Name() + ": " +
                                std::to_string(shard.count) + " shards for " +
                                std::to_string(rounds) +
                                " rounds leave some without a round; use at most as many shards "
                                "as rounds.");
  }
  physics.Validate();
  camera.Validate();
  noise.Validate();
}

void WilsonInterval(int k, int n, double out[2]) {
  if (n <= 0) {
    out[0] = 0.0;
    out[1] = 1.0;
    return;
  }
  const double z = 1.96, p = static_cast<double>(k) / n;
  const double denominator = 1.0 + z * z / n;
  const double centre = (p + z * z / (2.0 * n)) / denominator;
  const double half = z * std::sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / denominator;
  out[0] = std::max(0.0, centre - half);
  out[1] = std::min(1.0, centre + half);
}

ClutterSummary Summarize(const std::vector<RoundRecord>& rounds) {
  ClutterSummary s;
  s.rounds = static_cast<int>(rounds.size());
  for (const RoundRecord& round : rounds) {
    s.placed += static_cast<int>(round.objects.size());
    s.removed += round.removed;
    for (const AttemptRecord& attempt : round.attempts) {
      ++s.attempts;
      s.successes += attempt.outcome.result == GraspResult::kSuccess;
    }
  }
  s.gsr = s.attempts > 0 ? static_cast<double>(s.successes) / s.attempts : 0.0;
  s.dr = s.placed > 0 ? static_cast<double>(s.removed) / s.placed : 0.0;
  WilsonInterval(s.successes, s.attempts, s.gsr_ci95);
  WilsonInterval(s.removed, s.placed, s.dr_ci95);
  return s;
}

std::vector<RoundRecord> RunClutterRemoval(const std::vector<ObjectType>& object_set,
                                           const SimPlanner& planner, const ClutterOptions& options,
                                           const std::function<void(int, int)>& progress) {
  options.Validate();
  if (object_set.empty()) {
    throw std::invalid_argument("RunClutterRemoval(): the object set is empty.");
  }
  ClutterSession session(object_set, options);
  std::vector<RoundRecord> rounds;
  const int shard_rounds = static_cast<int>(options.shard.Size(options.rounds));
  for (int r = 0; r < options.rounds; ++r) {
    if (!options.shard.Holds(r)) continue;
    session.Start(r);
    while (!session.done()) {
      const PlannerInput input{&session.Observe(), session.view_pcd_path()};
      const Stopwatch stopwatch;
      const std::vector<GraspProposal> proposals = planner(input);
      const double planning_ms = stopwatch.ElapsedMs();
      if (proposals.empty()) {
        session.NoGrasp(planning_ms);
      } else {
        session.Execute(proposals.front(), planning_ms);
      }
    }
    rounds.push_back(session.record());
    rounds.back().index = r;
    if (progress) progress(static_cast<int>(rounds.size()), shard_rounds);
  }
  return rounds;
}

}  // namespace sqgrasp::sim
