#include "sqgrasp/sim/results.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <utility>

#include "sqgrasp/geometry/pose.h"
#include "sqgrasp/sim/arm.h"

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

// The 3 rows of [R | p]: the pose exactly (JSON numbers read back as the
// same doubles), where the quaternion of PoseJson() is rounded.
Json MatrixJson(const Eigen::Isometry3d& X) {
  Json rows = Json::array();
  for (int i = 0; i < 3; ++i) {
    rows.push_back({X.matrix()(i, 0), X.matrix()(i, 1), X.matrix()(i, 2), X.matrix()(i, 3)});
  }
  return rows;
}

Json AttemptJson(const AttemptRecord& a, bool exact) {
  Json grasp = PoseJson(a.grasp.X_WG);
  grasp["width_m"] = a.grasp.width_m;
  grasp["score"] = a.grasp.score;
  if (exact) grasp["X_WG"] = MatrixJson(a.grasp.X_WG);
  return {{"target", a.target},
          {"grasp", grasp},
          {"outcome", GraspResultName(a.outcome.result)},
          {"opening_m", a.outcome.opening_m},
          {"approach_shortfall_m", a.outcome.approach_shortfall_m},
          {"planning_ms", a.planning_ms}};
}

// With an arm, what the attempt's motion planning said.
void AddArmFields(const AttemptRecord& a, Json* json) {
  (*json)["unreachable_reason"] = a.outcome.unreachable_reason;
  (*json)["detour"] = a.outcome.detour;
}

// A round; `exact` (a shard's document) adds what the summary needs and the
// document does not otherwise keep.
Json RoundJson(std::size_t r, const RoundRecord& round, bool exact, bool arm) {
  Json attempts = Json::array();
  for (const AttemptRecord& a : round.attempts) {
    attempts.push_back(AttemptJson(a, exact));
    if (arm) AddArmFields(a, &attempts.back());
  }
  Json json = {{"round", round.index >= 0 ? static_cast<std::size_t>(round.index) : r},
               {"seed", round.seed},
               {"objects", round.objects},
               {"scales", round.scales},
               {"removed", round.removed},
               {"end", round.end_reason}};
  if (exact) json["planning_ms_no_grasp"] = round.planning_ms_no_grasp;
  json["attempts"] = attempts;
  return json;
}

// Attempts per outcome name, plus "no_grasp" for rounds that ended without one.
// The arm's outcomes are always present (0 when none), so that readers can
// tell a free hand's run from an arm's that never failed so.
std::map<std::string, int> OutcomeCounts(const std::vector<RoundRecord>& rounds) {
  std::map<std::string, int> counts = {{GraspResultName(GraspResult::kUnreachable), 0},
                                       {GraspResultName(GraspResult::kArmCollision), 0}};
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

// The arm of a run: null for the free hand.
Json ArmJson(const PhysicsOptions& physics) {
  if (!physics.arm) return nullptr;
  const SimArm& arm = *physics.arm;
  const Eigen::Vector4d q = QuaternionWxyz(arm.X_WB().linear());
  const Eigen::Vector3d p = arm.X_WB().translation();
  return {{"robot", arm.spec()},
          {"name", arm.robot().name()},
          {"base", {p.x(), p.y(), p.z(), q[0], q[1], q[2], q[3]}},
          {"X_WB", MatrixJson(arm.X_WB())},  // exactly, for the merge
          {"home_rad", std::vector<double>(arm.home().data(), arm.home().data() + arm.dof())}};
}

Json PhysicsJson(const PhysicsOptions& physics) {
  return {
      {"arm", ArmJson(physics)},
      {"timestep_s", physics.timestep_s},
      {"solver_iterations", physics.solver_iterations},
      {"sliding_friction", physics.sliding_friction},
      {"finger_force_n", physics.finger_force_n},
      {"max_opening_m", physics.max_opening_m},
      {"approach", physics.stop_approach_at_contact ? "stop_at_contact" : "push_until_blocked"}};
}

// Every option of a run but the shard and views_dir, for a shard's document:
// the merge checks that the shards agree on them and rebuilds the run's.
Json OptionsJson(const ClutterOptions& o) {
  const PhysicsOptions& p = o.physics;
  const PinholeCamera& k = o.camera.intrinsics;
  return {{"rounds", o.rounds},
          {"objects_per_round", o.objects_per_round},
          {"max_attempts_per_round", o.max_attempts_per_round},
          {"max_consecutive_failures", o.max_consecutive_failures},
          {"camera_distance_m", o.camera_distance_m},
          {"camera_elevation_rad", o.camera_elevation_rad},
          {"camera",
           {{"width", k.width},
            {"height", k.height},
            {"fx", k.fx},
            {"fy", k.fy},
            {"cx", k.cx},
            {"cy", k.cy},
            {"min_depth_m", o.camera.min_depth_m},
            {"max_depth_m", o.camera.max_depth_m}}},
          {"noise",
           {{"sigma_at_1m_m", o.noise.sigma_at_1m_m},
            {"edge_jump_m", o.noise.edge_jump_m},
            {"edge_dropout", o.noise.edge_dropout},
            {"grazing_angle_rad", o.noise.grazing_angle_rad}}},
          {"physics",
           {{"timestep_s", p.timestep_s},
            {"solver_iterations", p.solver_iterations},
            {"sliding_friction", p.sliding_friction},
            {"torsional_friction", p.torsional_friction},
            {"rolling_friction", p.rolling_friction},
            {"finger_force_n", p.finger_force_n},
            {"max_opening_m", p.max_opening_m},
            {"finger_depth_m", p.finger_depth_m},
            {"finger_width_m", p.finger_width_m},
            {"finger_thickness_m", p.finger_thickness_m},
            {"tcp_from_fingertip_m", p.tcp_from_fingertip_m},
            {"palm_size_m", {p.palm_size_m.x(), p.palm_size_m.y(), p.palm_size_m.z()}},
            {"hand_speed_m_s", p.hand_speed_m_s},
            {"stop_approach_at_contact", p.stop_approach_at_contact},
            {"arm", ArmJson(p)}}}};
}

// The inverse of OptionsJson(), with the scenario and seed of the document.
ClutterOptions OptionsFrom(const Json& doc) {
  ClutterOptions o;
  const std::string scenario = doc.at("scenario").get<std::string>();
  if (scenario != "packed" && scenario != "pile") {
    throw std::invalid_argument("scenario '" + scenario + "' is unknown");
  }
  o.scenario = scenario == "packed" ? Scenario::kPacked : Scenario::kPile;
  o.seed = doc.at("seed").get<std::uint64_t>();
  const Json& j = doc.at("shard").at("options");
  j.at("rounds").get_to(o.rounds);
  j.at("objects_per_round").get_to(o.objects_per_round);
  j.at("max_attempts_per_round").get_to(o.max_attempts_per_round);
  j.at("max_consecutive_failures").get_to(o.max_consecutive_failures);
  j.at("camera_distance_m").get_to(o.camera_distance_m);
  j.at("camera_elevation_rad").get_to(o.camera_elevation_rad);
  const Json& c = j.at("camera");
  PinholeCamera& k = o.camera.intrinsics;
  c.at("width").get_to(k.width);
  c.at("height").get_to(k.height);
  c.at("fx").get_to(k.fx);
  c.at("fy").get_to(k.fy);
  c.at("cx").get_to(k.cx);
  c.at("cy").get_to(k.cy);
  c.at("min_depth_m").get_to(o.camera.min_depth_m);
  c.at("max_depth_m").get_to(o.camera.max_depth_m);
  const Json& n = j.at("noise");
  n.at("sigma_at_1m_m").get_to(o.noise.sigma_at_1m_m);
  n.at("edge_jump_m").get_to(o.noise.edge_jump_m);
  n.at("edge_dropout").get_to(o.noise.edge_dropout);
  n.at("grazing_angle_rad").get_to(o.noise.grazing_angle_rad);
  const Json& p = j.at("physics");
  PhysicsOptions& ph = o.physics;
  p.at("timestep_s").get_to(ph.timestep_s);
  p.at("solver_iterations").get_to(ph.solver_iterations);
  p.at("sliding_friction").get_to(ph.sliding_friction);
  p.at("torsional_friction").get_to(ph.torsional_friction);
  p.at("rolling_friction").get_to(ph.rolling_friction);
  p.at("finger_force_n").get_to(ph.finger_force_n);
  p.at("max_opening_m").get_to(ph.max_opening_m);
  p.at("finger_depth_m").get_to(ph.finger_depth_m);
  p.at("finger_width_m").get_to(ph.finger_width_m);
  p.at("finger_thickness_m").get_to(ph.finger_thickness_m);
  p.at("tcp_from_fingertip_m").get_to(ph.tcp_from_fingertip_m);
  for (int i = 0; i < 3; ++i) p.at("palm_size_m").at(i).get_to(ph.palm_size_m[i]);
  p.at("hand_speed_m_s").get_to(ph.hand_speed_m_s);
  p.at("stop_approach_at_contact").get_to(ph.stop_approach_at_contact);
  if (p.contains("arm") && !p.at("arm").is_null()) {
    const Json& arm = p.at("arm");
    const Json& rows = arm.at("X_WB");
    if (rows.size() != 3) throw std::invalid_argument("the arm's X_WB does not have 3 rows");
    Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      if (rows.at(r).size() != 4) throw std::invalid_argument("a row of X_WB is not 4 numbers");
      for (int c = 0; c < 4; ++c) rows.at(r).at(c).get_to(X_WB.matrix()(r, c));
    }
    ph.arm = SimArm::Load(arm.at("robot").get<std::string>(), X_WB, HandBoxesOf(ph));
  }
  o.Validate();
  return o;
}

GraspResult GraspResultFrom(const std::string& name) {
  for (const GraspResult result : kAllGraspResults) {
    if (name == GraspResultName(result)) return result;
  }
  throw std::invalid_argument("outcome '" + name + "' is unknown");
}

// The inverse of RoundJson(r, round, true).
RoundRecord RoundFrom(const Json& j) {
  RoundRecord round;
  j.at("round").get_to(round.index);
  j.at("seed").get_to(round.seed);
  j.at("objects").get_to(round.objects);
  j.at("scales").get_to(round.scales);
  j.at("removed").get_to(round.removed);
  j.at("end").get_to(round.end_reason);
  j.at("planning_ms_no_grasp").get_to(round.planning_ms_no_grasp);
  for (const Json& a : j.at("attempts")) {
    AttemptRecord attempt;
    a.at("target").get_to(attempt.target);
    const Json& grasp = a.at("grasp");
    const Json& rows = grasp.at("X_WG");
    if (rows.size() != 3) throw std::invalid_argument("X_WG does not have 3 rows");
    for (int r = 0; r < 3; ++r) {
      if (rows.at(r).size() != 4) throw std::invalid_argument("a row of X_WG is not 4 numbers");
      for (int c = 0; c < 4; ++c) rows.at(r).at(c).get_to(attempt.grasp.X_WG.matrix()(r, c));
    }
    grasp.at("width_m").get_to(attempt.grasp.width_m);
    grasp.at("score").get_to(attempt.grasp.score);
    attempt.outcome.result = GraspResultFrom(a.at("outcome").get<std::string>());
    a.at("opening_m").get_to(attempt.outcome.opening_m);
    a.at("approach_shortfall_m").get_to(attempt.outcome.approach_shortfall_m);
    a.at("planning_ms").get_to(attempt.planning_ms);
    if (a.contains("unreachable_reason")) {
      a.at("unreachable_reason").get_to(attempt.outcome.unreachable_reason);
      a.at("detour").get_to(attempt.outcome.detour);
    }
    round.attempts.push_back(attempt);
  }
  return round;
}

// What the shards of one run share: every field that does not depend on the
// rounds a shard played.
Json RunIdentity(const Json& doc) {
  Json id;
  for (const char* key :
       {"schema", "scenario", "planner", "objects_dir", "seed", "object_set", "physics"}) {
    id[key] = doc.at(key);
  }
  id["shard count"] = doc.at("shard").at("count");
  for (const auto& item : doc.at("shard").at("options").items()) {
    id["option " + item.key()] = item.value();
  }
  return id;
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
  const bool shard = !options.shard.whole();
  if (shard) {
    doc["shard"] = {{"index", options.shard.index},
                    {"count", options.shard.count},
                    {"options", OptionsJson(options)}};
  }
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
  if (options.physics.arm) {
    // How the arm's motions went: detours taken, and why attempts were
    // unreachable.
    int detours = 0;
    std::map<std::string, int> reasons;
    for (const RoundRecord& round : rounds) {
      for (const AttemptRecord& a : round.attempts) {
        detours += a.outcome.detour;
        if (a.outcome.result == GraspResult::kUnreachable) ++reasons[a.outcome.unreachable_reason];
      }
    }
    doc["arm_motion"] = {{"detours", detours}, {"unreachable_reasons", reasons}};
  }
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
  for (std::size_t r = 0; r < rounds.size(); ++r) {
    round_list.push_back(RoundJson(r, rounds[r], shard, options.physics.arm != nullptr));
  }
  doc["rounds"] = round_list;
  return doc.dump(2) + "\n";
}

MergedRun MergeShardResults(const std::vector<std::pair<std::string, std::string>>& documents) {
  if (documents.empty()) {
    throw std::invalid_argument("shard results: none given; pass the results of every shard.");
  }
  struct Part {
    std::string name;
    Json doc;
    Shard shard;
  };
  std::vector<Part> parts;
  for (const auto& [name, text] : documents) {
    auto bad = [&name](const std::string& problem) {
      return std::invalid_argument("shard results '" + name + "': " + problem);
    };
    Part part{name, {}, {}};
    try {
      part.doc = Json::parse(text);
    } catch (const Json::exception& e) {
      throw bad(std::string("not JSON (") + e.what() + ").");
    }
    if (!part.doc.is_object() || part.doc.value("schema", "") != std::string(kResultsSchema)) {
      throw bad("not an sqgrasp-sim/1 results document.");
    }
    if (!part.doc.contains("shard")) {
      throw bad(
          "the results of a whole run, not of a shard (no \"shard\"); run the shards with "
          "--shard I/N and merge their results.");
    }
    try {
      part.doc.at("shard").at("index").get_to(part.shard.index);
      part.doc.at("shard").at("count").get_to(part.shard.count);
      part.shard.Validate("shard results '" + name + "'");
      RunIdentity(part.doc);
    } catch (const Json::exception& e) {
      throw bad(std::string("a field is missing or of the wrong type (") + e.what() + ").");
    }
    parts.push_back(std::move(part));
  }
  // One run: the same identity; each shard once; all of them.
  const Part& first = parts.front();
  const Json identity = RunIdentity(first.doc);
  std::vector<const Part*> by_index(first.shard.count, nullptr);
  for (const Part& part : parts) {
    const Json other = RunIdentity(part.doc);
    for (const auto& item : identity.items()) {
      if (other.at(item.key()) != item.value()) {
        throw std::invalid_argument("shard results '" + part.name + "' and '" + first.name +
                                    "' are of different runs: their " + item.key() + " is " +
                                    other.at(item.key()).dump() + " and " + item.value().dump() +
                                    "; merge the shards of one run.");
      }
    }
    const Part*& slot = by_index[part.shard.index];
    if (slot != nullptr) {
      throw std::invalid_argument("shard results '" + slot->name + "' and '" + part.name +
                                  "' are both shard " + part.shard.Name() +
                                  "; pass each shard once.");
    }
    slot = &part;
  }
  for (int i = 0; i < first.shard.count; ++i) {
    if (by_index[i] == nullptr) {
      throw std::invalid_argument("shard results: shard " + Shard{i, first.shard.count}.Name() +
                                  " is missing; pass the results of all " +
                                  std::to_string(first.shard.count) + " shards.");
    }
  }
  MergedRun run;
  try {
    run.options = OptionsFrom(first.doc);
    first.doc.at("planner").get_to(run.planner);
    const Json& set = first.doc.at("object_set");
    set.at("dir").get_to(run.object_set.dir);
    set.at("max_object_width_m").get_to(run.object_set.max_object_width_m);
    set.at("types").get_to(run.object_set.types);
    set.at("excluded").get_to(run.object_set.excluded);
  } catch (const std::exception& e) {
    throw std::invalid_argument("shard results '" + first.name + "': bad run options (" + e.what() +
                                ").");
  }
  // The rounds, each where it belongs; a shard must hold exactly its own.
  run.rounds.resize(run.options.rounds);
  for (const Part* part : by_index) {
    std::vector<RoundRecord> rounds;
    try {
      for (const Json& round : part->doc.at("rounds")) rounds.push_back(RoundFrom(round));
      run.wall_time_s += part->doc.at("wall_time_s").get<double>();
    } catch (const std::exception& e) {
      throw std::invalid_argument("shard results '" + part->name + "': a round is unreadable (" +
                                  e.what() + "); the file is damaged, run the shard again.");
    }
    const Shard& shard = part->shard;
    bool own = rounds.size() == shard.Size(run.options.rounds);
    for (std::size_t k = 0; own && k < rounds.size(); ++k) {
      own = rounds[k].index == shard.index + static_cast<int>(k) * shard.count;
    }
    if (!own) {
      throw std::invalid_argument(
          "shard results '" + part->name + "': " + std::to_string(rounds.size()) +
          " rounds, not the " + std::to_string(shard.Size(run.options.rounds)) + " rounds r % " +
          std::to_string(shard.count) + " == " + std::to_string(shard.index) + " of shard " +
          shard.Name() + " of " + std::to_string(run.options.rounds) +
          "; the file is incomplete or edited, run the shard again.");
    }
    for (RoundRecord& round : rounds) {
      const int index = round.index;
      run.rounds[index] = std::move(round);
    }
  }
  run.options.shard = Shard{};
  return run;
}

}  // namespace sqgrasp::sim
