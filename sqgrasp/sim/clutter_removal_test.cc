#include "sqgrasp/sim/clutter_removal.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/sim/results.h"

namespace sqgrasp::sim {
namespace {

TEST(WilsonInterval, MatchesTheClosedForm) {
  double ci[2];
  WilsonInterval(8, 10, ci);  // 0.8: [0.490, 0.943]
  EXPECT_NEAR(ci[0], 0.4902, 1e-3);
  EXPECT_NEAR(ci[1], 0.9433, 1e-3);
  WilsonInterval(0, 0, ci);
  EXPECT_EQ(ci[0], 0.0);
  EXPECT_EQ(ci[1], 1.0);
  WilsonInterval(50, 50, ci);
  EXPECT_EQ(ci[1], 1.0);
  EXPECT_GT(ci[0], 0.9);
}

TEST(Summarize, CountsAttemptsAndObjects) {
  RoundRecord a, b;
  a.objects = {"box", "ball", "can"};
  a.removed = 2;
  a.attempts.resize(3);
  a.attempts[0].outcome.result = GraspResult::kSuccess;
  a.attempts[1].outcome.result = GraspResult::kSlipped;
  a.attempts[2].outcome.result = GraspResult::kSuccess;
  b.objects = {"box"};
  b.removed = 0;
  const ClutterSummary s = Summarize({a, b});
  EXPECT_EQ(s.rounds, 2);
  EXPECT_EQ(s.attempts, 3);
  EXPECT_EQ(s.successes, 2);
  EXPECT_EQ(s.placed, 4);
  EXPECT_EQ(s.removed, 2);
  EXPECT_DOUBLE_EQ(s.gsr, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.dr, 0.5);
  EXPECT_LT(s.gsr_ci95[0], s.gsr);
  EXPECT_GT(s.gsr_ci95[1], s.gsr);
}

// The CI smoke run: 2 rounds with primitives, each planner; the records add
// up, the rules of a round hold, and a seed gives the same rounds.
void CheckRounds(const std::vector<RoundRecord>& rounds, const ClutterOptions& options) {
  ASSERT_EQ(static_cast<int>(rounds.size()), options.rounds);
  const std::set<std::string> ends = {"cleared", "no_grasp", "consecutive_failures",
                                      "attempt_limit", "simulation_unstable"};
  for (const RoundRecord& round : rounds) {
    EXPECT_TRUE(ends.count(round.end_reason)) << round.end_reason;
    EXPECT_GE(static_cast<int>(round.objects.size()), 1);
    EXPECT_LE(static_cast<int>(round.objects.size()), options.objects_per_round);
    int successes = 0, run = 0, longest_failure_run = 0;
    for (const AttemptRecord& a : round.attempts) {
      const bool ok = a.outcome.result == GraspResult::kSuccess;
      successes += ok;
      run = ok ? 0 : run + 1;
      longest_failure_run = std::max(longest_failure_run, run);
      EXPECT_FALSE(a.target.empty());
      EXPECT_GE(a.planning_ms, 0.0);
    }
    EXPECT_EQ(successes, round.removed);
    EXPECT_LE(round.removed, static_cast<int>(round.objects.size()));
    EXPECT_LE(longest_failure_run, options.max_consecutive_failures);
    if (round.end_reason == "consecutive_failures") {
      EXPECT_EQ(run, options.max_consecutive_failures);
    }
  }
}

TEST(RunClutterRemoval, SmokeRunWithPrimitivesIsConsistentAndDeterministic) {
  ClutterOptions options;
  options.rounds = 2;
  options.seed = 3;
  const std::vector<ObjectType> set = PrimitiveObjectSet();
  for (const bool sqgrasp : {true, false}) {
    const SimPlanner planner = sqgrasp ? SqgraspPlanner() : BaselinePlanner();
    const std::vector<RoundRecord> rounds = RunClutterRemoval(set, planner, options);
    CheckRounds(rounds, options);
    const std::vector<RoundRecord> again = RunClutterRemoval(set, planner, options);
    ASSERT_EQ(again.size(), rounds.size());
    for (std::size_t r = 0; r < rounds.size(); ++r) {
      EXPECT_EQ(again[r].objects, rounds[r].objects);
      EXPECT_EQ(again[r].removed, rounds[r].removed);
      ASSERT_EQ(again[r].attempts.size(), rounds[r].attempts.size());
      for (std::size_t k = 0; k < rounds[r].attempts.size(); ++k) {
        EXPECT_TRUE(again[r].attempts[k].grasp.X_WG.isApprox(rounds[r].attempts[k].grasp.X_WG));
        EXPECT_EQ(again[r].attempts[k].outcome.result, rounds[r].attempts[k].outcome.result);
      }
    }
    const ClutterSummary summary = Summarize(rounds);
    std::printf("[ smoke ] %s: GSR %d/%d, DR %d/%d\n", sqgrasp ? "sqgrasp" : "baseline",
                summary.successes, summary.attempts, summary.removed, summary.placed);
  }
}

// The rounds of `run` as documents, planning times zeroed: they are measured,
// and differ from run to run; nothing else may.
std::vector<RoundRecord> WithoutTimes(std::vector<RoundRecord> rounds) {
  for (RoundRecord& round : rounds) {
    round.planning_ms_no_grasp = 0.0;
    for (AttemptRecord& a : round.attempts) a.planning_ms = 0.0;
  }
  return rounds;
}

TEST(RunClutterRemoval, TheShardsOfARunAreTheRunRecordForRecord) {
  ClutterOptions options;
  options.rounds = 3;
  options.seed = 4;
  options.objects_per_round = 3;
  const std::vector<ObjectType> set = PrimitiveObjectSet();
  const SimPlanner planner = BaselinePlanner();
  const std::vector<RoundRecord> whole = WithoutTimes(RunClutterRemoval(set, planner, options));
  ASSERT_EQ(whole.size(), 3u);
  for (int r = 0; r < 3; ++r) EXPECT_EQ(whole[r].index, r);

  ObjectSetInfo info;
  info.dir = "primitives";
  for (const ObjectType& type : set) info.types.push_back(type.name);
  std::vector<std::pair<std::string, std::string>> documents;
  std::vector<RoundRecord> played;
  for (const int index : {1, 0}) {
    ClutterOptions shard_options = options;
    shard_options.shard = Shard{index, 2};
    std::vector<std::pair<int, int>> progress;
    const std::vector<RoundRecord> rounds =
        WithoutTimes(RunClutterRemoval(set, planner, shard_options, [&](int done, int total) {
          progress.push_back({done, total});
        }));
    // Shard 0 of 2 plays rounds 0 and 2, shard 1 round 1.
    ASSERT_EQ(rounds.size(), index == 0 ? 2u : 1u);
    EXPECT_EQ(progress.back(),
              std::make_pair(static_cast<int>(rounds.size()), static_cast<int>(rounds.size())));
    for (const RoundRecord& round : rounds) {
      EXPECT_EQ(round.index % 2, index);
      played.push_back(round);
    }
    documents.push_back({"shard" + std::to_string(index),
                         ResultsJson(rounds, shard_options, "baseline", info, 1.25)});
  }
  // Record for record the whole run's, pose for pose to the last bit.
  ASSERT_EQ(played.size(), 3u);
  for (const RoundRecord& round : played) {
    const RoundRecord& same = whole.at(round.index);
    EXPECT_EQ(round.seed, same.seed);
    EXPECT_EQ(round.objects, same.objects);
    EXPECT_EQ(round.scales, same.scales);
    EXPECT_EQ(round.removed, same.removed);
    EXPECT_EQ(round.end_reason, same.end_reason);
    ASSERT_EQ(round.attempts.size(), same.attempts.size());
    for (std::size_t k = 0; k < round.attempts.size(); ++k) {
      const AttemptRecord &a = round.attempts[k], &b = same.attempts[k];
      EXPECT_TRUE(a.grasp.X_WG.matrix() == b.grasp.X_WG.matrix()) << round.index << "/" << k;
      EXPECT_EQ(a.grasp.width_m, b.grasp.width_m);
      EXPECT_EQ(a.grasp.score, b.grasp.score);
      EXPECT_EQ(a.target, b.target);
      EXPECT_EQ(a.outcome.result, b.outcome.result);
      EXPECT_EQ(a.outcome.opening_m, b.outcome.opening_m);
      EXPECT_EQ(a.outcome.approach_shortfall_m, b.outcome.approach_shortfall_m);
    }
  }
  // The merge of the shards' documents writes the whole run's, byte for
  // byte, with the wall times added up.
  const MergedRun merged = MergeShardResults(documents);
  EXPECT_EQ(merged.wall_time_s, 2.5);
  EXPECT_EQ(ResultsJson(merged.rounds, merged.options, merged.planner, merged.object_set, 2.5),
            ResultsJson(whole, options, "baseline", info, 2.5));
}

TEST(ClutterOptions, ValidateNamesTheField) {
  ClutterOptions options;
  options.rounds = 0;
  try {
    options.Validate();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("rounds is 0"));
  }
}

TEST(ClutterOptions, ValidateRefusesAShardThatDoesNotExistOrHoldsNoRound) {
  ClutterOptions options;
  options.rounds = 3;
  for (const auto& [shard, problem] : std::vector<std::pair<Shard, std::string>>{
           {{0, 0}, "shard 0 of 0 does not exist"},
           {{3, 2}, "shard 3 of 2 does not exist"},
           {{-1, 2}, "shard -1 of 2 does not exist"},
           {{3, 4}, "shard 3/4: 4 shards for 3 rounds leave some without a round"}}) {
    options.shard = shard;
    try {
      options.Validate();
      ADD_FAILURE() << problem;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(problem));
    }
  }
  options.shard = Shard{2, 3};
  EXPECT_NO_THROW(options.Validate());
}

}  // namespace
}  // namespace sqgrasp::sim
