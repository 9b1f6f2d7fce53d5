#include "sqgrasp/sim/results.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <utility>

#include "sqgrasp/geometry/pose.h"

namespace sqgrasp::sim {
namespace {

// Keys keep the order they are written in, so the document reads like the schema.
using Json = nlohmann::ordered_json;

const char* ScenarioName(Scenario scenario) {
  return scenario == Scenario::kPacked ? "packed" : "pile";
}

// {"position_m": [x, y, z], "orientation_wxyz": [w, x, y, z]} with w >= 0
// (q and −q are the same rotation; one of them keeps the output stable).
Json PoseJson(const Eigen::Isometry3d& X) {
  const Eigen::Vector4d q = QuaternionWxyz(X.linear());
  const Eigen::Vector3d p = X.translation();
  return {{"position_m", Json::array({p.x(), p.y(), p.z()})},
          {"orientation_wxyz", Json::array({q[0], q[1], q[2], q[3]})}};
}

Json AttemptJson(const AttemptRecord& a) {
  Json grasp = PoseJson(a.grasp.X_WG);
  grasp["width_m"] = a.grasp.width_m;
  grasp["score"] = a.grasp.score;
  return {{"target", a.target},
          {"grasp", grasp},
          {"outcome", GraspResultName(a.outcome.result)},
          {"opening_m", a.outcome.opening_m},
          {"approach_shortfall_m", a.outcome.approach_shortfall_m},
          {"planning_ms", a.planning_ms}};
}

Json RoundJson(std::size_t r, const RoundRecord& round) {
  Json attempts = Json::array();
  for (const AttemptRecord& a : round.attempts) attempts.push_back(AttemptJson(a));
  return {{"round", r},
          {"seed", round.seed},
          {"objects", round.objects},
          {"scales", round.scales},
          {"removed", round.removed},
          {"end", round.end_reason},
          {"attempts", attempts}};
}

// Attempts per outcome name, plus "no_grasp" for rounds that ended without one.
std::map<std::string, int> OutcomeCounts(const std::vector<RoundRecord>& rounds) {
  std::map<std::string, int> counts;
  for (const RoundRecord& round : rounds) {
    for (const AttemptRecord& a : round.attempts) ++counts[GraspResultName(a.outcome.result)];
    if (round.end_reason == "no_grasp") ++counts["no_grasp"];
  }
  return counts;
}

// {"median", "max", "views"} of the planning time per view, ms: every
// attempt's, and the last call of a round that found no grasp.
Json PlanningMsJson(const std::vector<RoundRecord>& rounds) {
  std::vector<double> planning_ms;
  for (const RoundRecord& round : rounds) {
    for (const AttemptRecord& a : round.attempts) planning_ms.push_back(a.planning_ms);
    if (round.end_reason == "no_grasp") planning_ms.push_back(round.planning_ms_no_grasp);
  }
  std::sort(planning_ms.begin(), planning_ms.end());
  return {{"median", planning_ms.empty() ? 0.0 : planning_ms[planning_ms.size() / 2]},
          {"max", planning_ms.empty() ? 0.0 : planning_ms.back()},
          {"views", planning_ms.size()}};
}

Json PhysicsJson(const PhysicsOptions& physics) {
  return {
      {"timestep_s", physics.timestep_s},
      {"solver_iterations", physics.solver_iterations},
      {"sliding_friction", physics.sliding_friction},
      {"finger_force_n", physics.finger_force_n},
      {"max_opening_m", physics.max_opening_m},
      {"approach", physics.stop_approach_at_contact ? "stop_at_contact" : "push_until_blocked"}};
}

}  // namespace

std::vector<ObjectTypeTally> SuccessPerObjectType(const std::vector<RoundRecord>& rounds) {
  std::map<std::string, std::pair<int, int>> per_type;  // successes, attempts
  for (const RoundRecord& round : rounds) {
    for (const AttemptRecord& a : round.attempts) {
      auto& counts = per_type[a.target];
      counts.first += a.outcome.result == GraspResult::kSuccess;
      ++counts.second;
    }
  }
  std::vector<ObjectTypeTally> tallies;
  for (const auto& [name, counts] : per_type)
    tallies.push_back({name, counts.first, counts.second});
  return tallies;
}

std::string ResultsJson(const std::vector<RoundRecord>& rounds, const ClutterOptions& options,
                        const std::string& planner, const ObjectSetInfo& object_set,
                        double wall_time_s) {
  const ClutterSummary summary = Summarize(rounds);
  Json doc;
  doc["schema"] = kResultsSchema;
  doc["scenario"] = ScenarioName(options.scenario);
  doc["planner"] = planner;
  doc["objects_dir"] = object_set.dir;
  doc["seed"] = options.seed;
  doc["rounds_run"] = summary.rounds;
  doc["gsr"] = summary.gsr;
  doc["dr"] = summary.dr;
  doc["gsr_ci95"] = {summary.gsr_ci95[0], summary.gsr_ci95[1]};
  doc["dr_ci95"] = {summary.dr_ci95[0], summary.dr_ci95[1]};
  doc["totals"] = {{"attempts", summary.attempts},
                   {"successes", summary.successes},
                   {"objects_placed", summary.placed},
                   {"objects_removed", summary.removed}};
  doc["outcomes"] = OutcomeCounts(rounds);
  Json types = Json::array();
  for (const ObjectTypeTally& tally : SuccessPerObjectType(rounds)) {
    types.push_back(
        {{"object", tally.object}, {"successes", tally.successes}, {"attempts", tally.attempts}});
  }
  doc["per_object"] = types;
  doc["planning_ms"] = PlanningMsJson(rounds);
  doc["wall_time_s"] = wall_time_s;
  doc["object_set"] = {{"dir", object_set.dir},
                       {"max_object_width_m", object_set.max_object_width_m},
                       {"types", object_set.types},
                       {"excluded", object_set.excluded}};
  doc["physics"] = PhysicsJson(options.physics);
  Json round_list = Json::array();
  for (std::size_t r = 0; r < rounds.size(); ++r) round_list.push_back(RoundJson(r, rounds[r]));
  doc["rounds"] = round_list;
  return doc.dump(2) + "\n";
}

}  // namespace sqgrasp::sim
