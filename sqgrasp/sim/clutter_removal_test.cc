#include "sqgrasp/sim/clutter_removal.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>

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

}  // namespace
}  // namespace sqgrasp::sim
