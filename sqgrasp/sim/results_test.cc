#include "sqgrasp/sim/results.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/sim/arm.h"

namespace sqgrasp::sim {
namespace {

using Json = nlohmann::ordered_json;

AttemptRecord Attempt(const std::string& target, GraspResult result, double planning_ms) {
  AttemptRecord a;
  a.target = target;
  a.outcome.result = result;
  a.outcome.opening_m = 0.03;
  a.planning_ms = planning_ms;
  return a;
}

// Two rounds: one cleared (box: success, ball: slipped then success), one
// that found no grasp after missing the box.
std::vector<RoundRecord> TwoRounds() {
  RoundRecord cleared;
  cleared.seed = 11;
  cleared.objects = {"box", "ball"};
  cleared.scales = {0.8, 0.9};
  cleared.attempts = {Attempt("box", GraspResult::kSuccess, 5.0),
                      Attempt("ball", GraspResult::kSlipped, 7.0),
                      Attempt("ball", GraspResult::kSuccess, 6.0)};
  // Turned by 3 rad about x: the quaternion (cos 1.5, sin 1.5, 0, 0).
  cleared.attempts[0].grasp.X_WG.linear() =
      Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  cleared.attempts[0].grasp.X_WG.translation() = Eigen::Vector3d(0.01, -0.02, 0.05);
  cleared.attempts[0].grasp.width_m = 0.04;
  cleared.removed = 2;
  cleared.end_reason = "cleared";
  RoundRecord stuck;
  stuck.seed = 12;
  stuck.objects = {"box"};
  stuck.scales = {0.7};
  stuck.attempts = {Attempt("box", GraspResult::kMissed, 9.0)};
  stuck.end_reason = "no_grasp";
  stuck.planning_ms_no_grasp = 4.0;
  return {cleared, stuck};
}

ObjectSetInfo Set() {
  ObjectSetInfo set;
  set.dir = "primitives";
  set.max_object_width_m = 0.08;
  set.types = {"box", "ball"};
  set.excluded = {"plank"};
  return set;
}

TEST(SuccessPerObjectType, CountsAttemptsPerTargetSortedByName) {
  const std::vector<ObjectTypeTally> tallies = SuccessPerObjectType(TwoRounds());
  ASSERT_EQ(tallies.size(), 2u);
  EXPECT_EQ(tallies[0].object, "ball");
  EXPECT_EQ(tallies[0].successes, 1);
  EXPECT_EQ(tallies[0].attempts, 2);
  EXPECT_EQ(tallies[1].object, "box");
  EXPECT_EQ(tallies[1].successes, 1);
  EXPECT_EQ(tallies[1].attempts, 2);
  EXPECT_TRUE(SuccessPerObjectType({}).empty());
}

TEST(ResultsJson, RecordsTheSummaryTheRoundsAndTheRunInSchemaOrder) {
  ClutterOptions options;
  options.scenario = Scenario::kPile;
  options.seed = 7;
  options.physics.stop_approach_at_contact = false;
  const std::string text = ResultsJson(TwoRounds(), options, "baseline", Set(), 1.5);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  const Json doc = Json::parse(text);
  EXPECT_EQ(text, doc.dump(2) + "\n");  // indented by 2, nothing else

  std::vector<std::string> keys;
  for (const auto& item : doc.items()) keys.push_back(item.key());
  EXPECT_THAT(keys, testing::ElementsAre("schema", "scenario", "planner", "objects_dir", "seed",
                                         "rounds_run", "gsr", "dr", "gsr_ci95", "dr_ci95", "totals",
                                         "outcomes", "per_object", "planning_ms", "wall_time_s",
                                         "object_set", "physics", "rounds"));
  EXPECT_EQ(doc["schema"], "sqgrasp-sim/1");
  EXPECT_EQ(doc["scenario"], "pile");
  EXPECT_EQ(doc["planner"], "baseline");
  EXPECT_EQ(doc["objects_dir"], "primitives");
  EXPECT_EQ(doc["seed"], 7);
  EXPECT_EQ(doc["rounds_run"], 2);
  EXPECT_DOUBLE_EQ(doc["gsr"].get<double>(), 0.5);       // 2 of 4 attempts
  EXPECT_DOUBLE_EQ(doc["dr"].get<double>(), 2.0 / 3.0);  // 2 of 3 objects
  EXPECT_EQ(doc["gsr_ci95"].size(), 2u);
  EXPECT_EQ(doc["totals"], Json::parse(R"({"attempts": 4, "successes": 2, "objects_placed": 3,
                                           "objects_removed": 2})"));
  EXPECT_EQ(doc["outcomes"],
            Json::parse(R"({"arm_collision": 0, "missed": 1, "no_grasp": 1, "slipped": 1,
                             "success": 2, "unreachable": 0})"));
  EXPECT_EQ(doc["per_object"], Json::parse(R"([{"object": "ball", "successes": 1, "attempts": 2},
                                               {"object": "box", "successes": 1, "attempts": 2}])"));
  // Views: 5, 7, 6, 9 and the round without a grasp, 4.
  EXPECT_EQ(doc["planning_ms"], Json::parse(R"({"median": 6.0, "max": 9.0, "views": 5})"));
  EXPECT_EQ(doc["wall_time_s"], 1.5);
  EXPECT_EQ(doc["object_set"], Json::parse(R"({"dir": "primitives", "max_object_width_m": 0.08,
                            "types": ["box", "ball"], "excluded": ["plank"]})"));
  EXPECT_EQ(doc["physics"]["approach"], "push_until_blocked");
  EXPECT_EQ(doc["physics"]["finger_force_n"], options.physics.finger_force_n);

  const Json& rounds = doc["rounds"];
  ASSERT_EQ(rounds.size(), 2u);
  EXPECT_EQ(rounds[0]["round"], 0);
  EXPECT_EQ(rounds[0]["seed"], 11);
  EXPECT_EQ(rounds[0]["objects"], Json::parse(R"(["box", "ball"])"));
  EXPECT_EQ(rounds[0]["removed"], 2);
  EXPECT_EQ(rounds[0]["end"], "cleared");
  ASSERT_EQ(rounds[0]["attempts"].size(), 3u);
  const Json& first = rounds[0]["attempts"][0];
  EXPECT_EQ(first["target"], "box");
  EXPECT_EQ(first["outcome"], "success");
  EXPECT_EQ(first["planning_ms"], 5.0);
  EXPECT_EQ(first["grasp"]["position_m"], Json::parse("[0.01, -0.02, 0.05]"));
  EXPECT_EQ(first["grasp"]["width_m"], 0.04);
  const Json& q = first["grasp"]["orientation_wxyz"];
  ASSERT_EQ(q.size(), 4u);
  EXPECT_GE(q[0].get<double>(), 0.0);
  EXPECT_NEAR(q[1].get<double>(), std::sin(1.5), 1e-12);
  EXPECT_EQ(rounds[1]["end"], "no_grasp");
  EXPECT_EQ(rounds[1]["attempts"][0]["outcome"], "missed");
}

TEST(ResultsJson, WritesAnEmptyRunWithZeroPlanningTimes) {
  const Json doc = Json::parse(ResultsJson({}, ClutterOptions{}, "sqgrasp", ObjectSetInfo{}, 0.0));
  EXPECT_EQ(doc["scenario"], "packed");
  EXPECT_EQ(doc["rounds_run"], 0);
  // The arm's outcomes are always there.
  EXPECT_EQ(doc["outcomes"], Json::parse(R"({"arm_collision": 0, "unreachable": 0})"));
  EXPECT_FALSE(doc.contains("arm_motion"));
  EXPECT_TRUE(doc["physics"]["arm"].is_null());
  EXPECT_EQ(doc["per_object"], Json::array());
  EXPECT_EQ(doc["planning_ms"], Json::parse(R"({"median": 0.0, "max": 0.0, "views": 0})"));
  EXPECT_EQ(doc["object_set"]["types"], Json::array());
  EXPECT_EQ(doc["physics"]["approach"], "stop_at_contact");
  EXPECT_EQ(doc["rounds"], Json::array());
}

// Four rounds (TwoRounds() twice, indices 0-3, the second pair with other
// seeds), and the documents of `count` shards of them.
std::vector<RoundRecord> FourRounds() {
  std::vector<RoundRecord> rounds = TwoRounds();
  for (RoundRecord round : TwoRounds()) {
    round.seed += 100;
    rounds.push_back(round);
  }
  for (int r = 0; r < 4; ++r) rounds[r].index = r;
  // A grasp pose whose quaternion does not give the matrix back bit for bit.
  rounds[3].attempts[0].grasp.X_WG.linear() =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, 3.0).normalized()).toRotationMatrix();
  return rounds;
}

ClutterOptions FourRoundOptions() {
  ClutterOptions options;
  options.rounds = 4;
  options.seed = 9;
  return options;
}

using Documents = std::vector<std::pair<std::string, std::string>>;

Documents ShardDocuments(int count, const ClutterOptions& options = FourRoundOptions(),
                         const std::string& planner = "baseline") {
  Documents documents;
  for (int index = 0; index < count; ++index) {
    ClutterOptions shard_options = options;
    shard_options.shard = Shard{index, count};
    std::vector<RoundRecord> rounds;
    for (const RoundRecord& round : FourRounds()) {
      if (round.index % count == index) rounds.push_back(round);
    }
    documents.push_back({"shard_" + std::to_string(index) + ".json",
                         ResultsJson(rounds, shard_options, planner, Set(), 0.5 + index)});
  }
  return documents;
}

std::string MergeError(const Documents& documents) {
  try {
    MergeShardResults(documents);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ResultsJson, WritesTheRoundIndexAndMarksAShard) {
  const Json whole =
      Json::parse(ResultsJson(FourRounds(), FourRoundOptions(), "baseline", Set(), 1.0));
  EXPECT_FALSE(whole.contains("shard"));
  EXPECT_FALSE(whole["rounds"][0].contains("planning_ms_no_grasp"));
  EXPECT_FALSE(whole["rounds"][0]["attempts"][0]["grasp"].contains("X_WG"));
  const Json shard = Json::parse(ShardDocuments(2)[1].second);
  EXPECT_EQ(shard["shard"]["index"], 1);
  EXPECT_EQ(shard["shard"]["count"], 2);
  EXPECT_EQ(shard["shard"]["options"]["rounds"], 4);
  EXPECT_EQ(shard["rounds_run"], 2);
  ASSERT_EQ(shard["rounds"].size(), 2u);
  EXPECT_EQ(shard["rounds"][0]["round"], 1);
  EXPECT_EQ(shard["rounds"][1]["round"], 3);
  EXPECT_EQ(shard["rounds"][0]["planning_ms_no_grasp"], 4.0);
  EXPECT_EQ(shard["rounds"][1]["attempts"][0]["grasp"]["X_WG"].size(), 3u);
}

TEST(ResultsJson, AWholeRunsRoundIndicesAreTheirPositionsAsBefore) {
  // RunClutterRemoval() numbers a whole run's rounds 0, 1, ...: the document
  // is the one that numbered them by position (records made by hand, -1).
  std::vector<RoundRecord> by_position = FourRounds();
  for (RoundRecord& round : by_position) round.index = -1;
  EXPECT_EQ(ResultsJson(FourRounds(), FourRoundOptions(), "baseline", Set(), 1.0),
            ResultsJson(by_position, FourRoundOptions(), "baseline", Set(), 1.0));
  std::vector<RoundRecord> renumbered = FourRounds();
  renumbered[0].index = 7;
  EXPECT_EQ(Json::parse(ResultsJson(renumbered, FourRoundOptions(), "baseline", Set(), 1.0))
                .at("rounds")[0]
                .at("round"),
            7);
}

TEST(MergeShardResults, WritesTheWholeRunsDocumentByteForByte) {
  const std::string whole = ResultsJson(FourRounds(), FourRoundOptions(), "baseline", Set(), 0.0);
  for (const int count : {2, 3, 4}) {
    Documents documents = ShardDocuments(count);
    std::reverse(documents.begin(), documents.end());  // any order
    const MergedRun run = MergeShardResults(documents);
    double wall_time_s = 0.0;
    for (int i = 0; i < count; ++i) wall_time_s += 0.5 + i;
    EXPECT_EQ(run.wall_time_s, wall_time_s);
    EXPECT_TRUE(run.options.shard.whole());
    EXPECT_EQ(ResultsJson(run.rounds, run.options, run.planner, run.object_set, 0.0), whole)
        << count << " shards";
  }
  // Options that only a shard's document records come back too.
  ClutterOptions options = FourRoundOptions();
  options.objects_per_round = 3;
  options.noise.sigma_at_1m_m = 0.001;
  options.physics.palm_size_m.y() = 0.2;
  options.physics.stop_approach_at_contact = false;
  const MergedRun run = MergeShardResults(ShardDocuments(2, options));
  EXPECT_EQ(run.options.objects_per_round, 3);
  EXPECT_EQ(run.options.noise.sigma_at_1m_m, 0.001);
  EXPECT_EQ(run.options.physics.palm_size_m.y(), 0.2);
  EXPECT_FALSE(run.options.physics.stop_approach_at_contact);
}

TEST(ResultsJson, AnArmsRunRecordsTheArmItsOutcomesAndMergesBack) {
  ClutterOptions options = FourRoundOptions();
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() = Eigen::Vector3d(-0.45, 0.1, 0.0);
  X_WB.linear() = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  options.physics.arm = SimArm::Load("ur5", X_WB, HandBoxesOf(options.physics));
  std::vector<RoundRecord> rounds = FourRounds();
  rounds[0].attempts[1].outcome.result = GraspResult::kUnreachable;
  rounds[0].attempts[1].outcome.unreachable_reason = "no_path";
  rounds[0].attempts[2].outcome.result = GraspResult::kArmCollision;
  rounds[2].attempts[0].outcome.detour = true;
  const std::string text = ResultsJson(rounds, options, "sqgrasp+ik-filter", Set(), 0.0);
  const Json doc = Json::parse(text);
  EXPECT_EQ(doc["outcomes"]["unreachable"], 1);
  EXPECT_EQ(doc["outcomes"]["arm_collision"], 1);
  EXPECT_EQ(doc["arm_motion"],
            Json::parse(R"({"detours": 1, "unreachable_reasons": {"no_path": 1}})"));
  const Json& arm = doc["physics"]["arm"];
  EXPECT_EQ(arm["robot"], "ur5");
  ASSERT_EQ(arm["base"].size(), 7u);
  EXPECT_DOUBLE_EQ(arm["base"][0].get<double>(), -0.45);
  EXPECT_EQ(arm["home_rad"].size(), 6u);
  const Json& attempt = doc["rounds"][0]["attempts"][1];
  EXPECT_EQ(attempt["outcome"], "unreachable");
  EXPECT_EQ(attempt["unreachable_reason"], "no_path");
  EXPECT_EQ(attempt["detour"], false);

  // Shards of the run merge into it byte for byte, the arm loaded again.
  Documents documents;
  for (int index = 0; index < 2; ++index) {
    ClutterOptions shard_options = options;
    shard_options.shard = Shard{index, 2};
    std::vector<RoundRecord> part;
    for (const RoundRecord& round : rounds) {
      if (round.index % 2 == index) part.push_back(round);
    }
    documents.push_back({"arm_" + std::to_string(index) + ".json",
                         ResultsJson(part, shard_options, "sqgrasp+ik-filter", Set(), 0.0)});
  }
  const MergedRun run = MergeShardResults(documents);
  ASSERT_NE(run.options.physics.arm, nullptr);
  EXPECT_TRUE(run.options.physics.arm->X_WB().isApprox(X_WB, 1e-12));
  EXPECT_EQ(ResultsJson(run.rounds, run.options, run.planner, run.object_set, 0.0), text);
}

TEST(MergeShardResults, RefusesShardsThatAreNotAllOfOneRun) {
  const Documents two = ShardDocuments(2);
  EXPECT_THAT(MergeError({}), testing::HasSubstr("none given"));
  EXPECT_THAT(MergeError({two[0]}),
              testing::HasSubstr("shard 1/2 is missing; pass the results of all 2 shards."));
  EXPECT_THAT(MergeError({two[0], two[1], {"again.json", two[1].second}}),
              testing::HasSubstr("'shard_1.json' and 'again.json' are both shard 1/2; pass each "
                                 "shard once."));
  EXPECT_THAT(MergeError({two[0], ShardDocuments(3)[1]}),
              testing::HasSubstr("are of different runs: their shard count is 3 and 2"));
  ClutterOptions other = FourRoundOptions();
  other.seed = 10;
  EXPECT_THAT(MergeError({two[0], ShardDocuments(2, other)[1]}),
              testing::HasSubstr("'shard_1.json' and 'shard_0.json' are of different runs: "
                                 "their seed is 10 and 9; merge the shards of one run."));
  other = FourRoundOptions();
  other.objects_per_round = 4;
  EXPECT_THAT(MergeError({two[0], ShardDocuments(2, other)[1]}),
              testing::HasSubstr("their option objects_per_round is 4 and 5"));
  EXPECT_THAT(MergeError({two[0], ShardDocuments(2, FourRoundOptions(), "sqgrasp")[1]}),
              testing::HasSubstr("their planner is \"sqgrasp\" and \"baseline\""));
  // Not a shard's document, or not the shard's rounds.
  const std::string whole = ResultsJson(FourRounds(), FourRoundOptions(), "baseline", Set(), 0.0);
  EXPECT_THAT(MergeError({{"RESULTS.json", whole}}),
              testing::HasSubstr("'RESULTS.json': the results of a whole run, not of a shard"));
  EXPECT_THAT(MergeError({{"x.json", "{not json"}}), testing::HasSubstr("'x.json': not JSON"));
  EXPECT_THAT(MergeError({{"x.json", R"({"schema": "sqgrasp/1"})"}}),
              testing::HasSubstr("'x.json': not an sqgrasp-sim/1 results document"));
  Json cut = Json::parse(two[1].second);
  cut["rounds"].erase(cut["rounds"].begin());
  EXPECT_THAT(MergeError({two[0], {"cut.json", cut.dump(2)}}),
              testing::HasSubstr("'cut.json': 1 rounds, not the 2 rounds r % 2 == 1 of shard 1/2 "
                                 "of 4; the file is incomplete or edited"));
  Json moved = Json::parse(two[1].second);
  moved["rounds"][1]["round"] = 2;
  EXPECT_THAT(MergeError({two[0], {"moved.json", moved.dump(2)}}),
              testing::HasSubstr("'moved.json': 2 rounds, not the 2 rounds r % 2 == 1"));
  Json broken = Json::parse(two[1].second);
  broken["rounds"][0]["attempts"][0].erase("outcome");
  EXPECT_THAT(MergeError({two[0], {"broken.json", broken.dump(2)}}),
              testing::HasSubstr("'broken.json': a round is unreadable"));
  Json bad_index = Json::parse(two[1].second);
  bad_index["shard"]["index"] = 2;
  EXPECT_THAT(MergeError({two[0], {"bad.json", bad_index.dump(2)}}),
              testing::HasSubstr("shard 2 of 2 does not exist"));
}

}  // namespace
}  // namespace sqgrasp::sim
