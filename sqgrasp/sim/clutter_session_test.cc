#include "sqgrasp/sim/clutter_session.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "sqgrasp/common/hash.h"

namespace sqgrasp::sim {
namespace {

using testing::HasSubstr;

ClutterOptions SmallOptions() {
  ClutterOptions options;
  options.rounds = 2;
  options.seed = 3;
  return options;
}

TEST(RoundSeed, IsTheRunSeedMixedWithTheRoundIndex) {
  EXPECT_EQ(RoundSeed(1, 0), MixSeed(1000003ull));
  EXPECT_EQ(RoundSeed(7, 12), MixSeed(7ull * 1000003ull + 12ull));
  EXPECT_NE(RoundSeed(1, 1), RoundSeed(2, 0));
}

// Stepping a session by hand with the baseline's proposals records the rounds
// RunClutterRemoval records (planning times aside).
TEST(ClutterSession, SteppedByHandRecordsTheRoundsOfRunClutterRemoval) {
  const std::vector<ObjectType> set = PrimitiveObjectSet();
  const ClutterOptions options = SmallOptions();
  const SimPlanner planner = BaselinePlanner();
  const std::vector<RoundRecord> expected = RunClutterRemoval(set, planner, options);
  ClutterSession session(set, options);
  EXPECT_FALSE(session.started());
  for (int r = 0; r < options.rounds; ++r) {
    session.Start(r);
    EXPECT_TRUE(session.started());
    EXPECT_EQ(session.round_index(), r);
    while (!session.done()) {
      const DepthView& view = session.Observe();
      // The current view until it is used.
      EXPECT_EQ(&session.Observe(), &view);
      const std::vector<GraspProposal> proposals = planner({&view, ""});
      if (proposals.empty()) {
        session.NoGrasp(1.0);
      } else {
        session.Execute(proposals.front(), 1.0);
      }
    }
    const RoundRecord& got = session.record();
    const RoundRecord& want = expected[r];
    EXPECT_EQ(got.seed, want.seed);
    EXPECT_EQ(got.seed, RoundSeed(options.seed, r));
    EXPECT_EQ(got.objects, want.objects);
    EXPECT_EQ(got.scales, want.scales);
    EXPECT_EQ(got.removed, want.removed);
    EXPECT_EQ(got.end_reason, want.end_reason);
    ASSERT_EQ(got.attempts.size(), want.attempts.size());
    for (std::size_t k = 0; k < got.attempts.size(); ++k) {
      EXPECT_TRUE(got.attempts[k].grasp.X_WG.isApprox(want.attempts[k].grasp.X_WG));
      EXPECT_EQ(got.attempts[k].outcome.result, want.attempts[k].outcome.result);
      EXPECT_EQ(got.attempts[k].target, want.attempts[k].target);
      EXPECT_DOUBLE_EQ(got.attempts[k].outcome.opening_m, want.attempts[k].outcome.opening_m);
    }
  }
}

// Executing without looking skips that view, so the next view is the one a
// round that looked every time would see.
TEST(ClutterSession, ExecuteWithoutAViewKeepsTheViewSequence) {
  const std::vector<ObjectType> set = PrimitiveObjectSet();
  ClutterOptions options = SmallOptions();
  options.max_consecutive_failures = 5;
  Eigen::Isometry3d miss = Eigen::Isometry3d::Identity();  // high above the table, closing on air
  miss.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  miss.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  ClutterSession looking(set, options), blind(set, options);
  looking.Start(1);
  blind.Start(1);
  looking.Observe();
  const std::optional<AttemptRecord> a = looking.Execute({miss, 0.08, 0.0}, 0.0);
  const std::optional<AttemptRecord> b = blind.Execute({miss, 0.08, 0.0}, 0.0);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->outcome.result, GraspResult::kMissed);
  EXPECT_EQ(b->outcome.result, GraspResult::kMissed);
  EXPECT_EQ(looking.view_index(), 1);
  EXPECT_EQ(blind.view_index(), 1);
  const DepthView& seen = looking.Observe();
  const DepthView& next = blind.Observe();
  EXPECT_TRUE(seen.X_WC.isApprox(next.X_WC));
  EXPECT_EQ(seen.depth_m, next.depth_m);
}

TEST(ClutterSession, RefusesStepsOutsideARoundAndBadInput) {
  const std::vector<ObjectType> set = PrimitiveObjectSet();
  EXPECT_THAT([&] { ClutterSession({}, SmallOptions()); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("object set is empty")));
  ClutterOptions bad = SmallOptions();
  bad.objects_per_round = 0;
  EXPECT_THAT([&] { ClutterSession(set, bad); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("objects_per_round is 0")));
  ClutterSession session(set, SmallOptions());
  EXPECT_THAT([&] { session.Observe(); },
              testing::ThrowsMessage<std::logic_error>(HasSubstr("no round was started")));
  EXPECT_THROW(session.world(), std::logic_error);
  EXPECT_THROW(session.Start(-1), std::invalid_argument);
  session.Start(0);
  Eigen::Isometry3d sheared = Eigen::Isometry3d::Identity();
  sheared.matrix()(0, 1) = 0.5;
  EXPECT_THAT(
      [&] {
        session.Execute({sheared, 0.08, 0.0}, 0.0);
      },
      testing::ThrowsMessage<std::invalid_argument>(HasSubstr("not a finite rigid")));
  GraspProposal no_width;
  no_width.pre_shape = true;
  EXPECT_THAT([&] { session.Execute(no_width, 0.0); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("pre-shape width_m is")));
  EXPECT_TRUE(session.record().attempts.empty());
  EXPECT_EQ(session.view_index(), 0);
  session.NoGrasp(2.5);
  EXPECT_TRUE(session.done());
  EXPECT_EQ(session.record().end_reason, "no_grasp");
  EXPECT_DOUBLE_EQ(session.record().planning_ms_no_grasp, 2.5);
  EXPECT_THAT([&] { session.Execute({}, 0.0); },
              testing::ThrowsMessage<std::logic_error>(HasSubstr("round 0 is over (no_grasp)")));
}

}  // namespace
}  // namespace sqgrasp::sim
