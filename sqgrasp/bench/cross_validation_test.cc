#include "sqgrasp/bench/cross_validation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace sqgrasp::bench {
namespace {

SegmentScore Counts(int tp, int fp, int fn) {
  SegmentScore s;
  s.true_positives = tp;
  s.false_positives = fp;
  s.false_negatives = fn;
  return s;
}

TEST(StratifiedFolds, SpreadsEveryCategoryOverTheFolds) {
  const std::vector<std::string> categories = {"a", "a", "a", "a", "a", "b", "b",
                                               "b", "c", "c", "a", "b", "c", "c"};
  const std::vector<int> folds = StratifiedFolds(categories, 3);
  ASSERT_EQ(folds.size(), categories.size());
  std::map<std::string, std::map<int, int>> count;
  for (size_t s = 0; s < folds.size(); ++s) {
    ASSERT_GE(folds[s], 0);
    ASSERT_LT(folds[s], 3);
    ++count[categories[s]][folds[s]];
  }
  for (const auto& [category, per_fold] : count) {
    int lo = 1 << 30, hi = 0;
    for (int f = 0; f < 3; ++f) {
      const auto it = per_fold.find(f);
      const int n = it == per_fold.end() ? 0 : it->second;
      lo = std::min(lo, n);
      hi = std::max(hi, n);
    }
    EXPECT_LE(hi - lo, 1) << category;
  }
  EXPECT_THROW(StratifiedFolds(categories, 1), std::invalid_argument);
  EXPECT_THROW(StratifiedFolds({"a", "b"}, 3), std::invalid_argument);
}

TEST(CategoryFolds, OneFoldPerCategoryInOrderOfAppearance) {
  std::vector<std::string> names;
  EXPECT_THAT(CategoryFolds({"x", "y", "x", "z"}, &names), testing::ElementsAre(0, 1, 0, 2));
  EXPECT_THAT(names, testing::ElementsAre("x", "y", "z"));
}

// Candidate 1 is perfect on fold 0's scenes and useless on fold 1's;
// candidate 0 is middling everywhere. Choosing on the training folds must
// not see the held-out one: with fold 0 held out, training on fold 1 picks
// candidate 0, so fold 0 is scored by candidate 0, not by the candidate that
// is perfect there; with fold 1 held out, training on fold 0 picks the
// overfitted candidate 1, and its held-out score shows it.
TEST(CrossValidate, ChoosesOnTheTrainingFoldsOnly) {
  const SegmentScore middling = Counts(3, 1, 1);
  const SegmentScore perfect = Counts(4, 0, 0);
  const SegmentScore useless = Counts(0, 4, 4);
  const std::vector<int> folds = {0, 0, 1, 1};
  const std::vector<std::string> categories = {"a", "b", "a", "b"};
  const std::vector<std::vector<SegmentScore>> scores = {
      {middling, middling, middling, middling},
      {perfect, perfect, useless, useless},
  };
  const CrossValidation cv = CrossValidate(scores, folds, categories);
  ASSERT_EQ(cv.folds.size(), 2u);
  EXPECT_EQ(cv.folds[0].chosen, 0);
  EXPECT_DOUBLE_EQ(cv.folds[0].train_f1, middling.F1());
  EXPECT_EQ(cv.folds[1].chosen, 1);
  EXPECT_DOUBLE_EQ(cv.folds[1].train_f1, 1.0);
  EXPECT_EQ(cv.pooled.true_positives, 6);
  EXPECT_EQ(cv.pooled.false_positives, 10);
  EXPECT_EQ(cv.pooled.false_negatives, 10);
  EXPECT_DOUBLE_EQ(cv.mean_fold_f1, 0.5 * middling.F1());
  EXPECT_EQ(cv.worst_fold, 1);
  EXPECT_DOUBLE_EQ(cv.worst_fold_f1, 0.0);
  ASSERT_EQ(cv.folds[0].test_by_category.size(), 2u);
  EXPECT_EQ(cv.folds[0].test_by_category[0].first, "a");
  EXPECT_EQ(cv.folds[0].test_by_category[0].second.true_positives, 3);
  // Given all scenes, candidate 1 (F1 0.5 pooled) loses to candidate 0 (0.75).
  EXPECT_EQ(ChooseOnAll(scores), 0);
}

TEST(CrossValidate, ReportsTheWorstFoldAndBreaksTiesByPreference) {
  const std::vector<int> folds = {0, 1, 2};
  const std::vector<std::string> categories = {"a", "a", "a"};
  // Both candidates score the same everywhere; fold 2's scene is hard.
  const std::vector<SegmentScore> row = {Counts(5, 0, 0), Counts(5, 0, 0), Counts(1, 2, 2)};
  const std::vector<std::vector<SegmentScore>> scores = {row, row};
  const CrossValidation cv = CrossValidate(scores, folds, categories, {{1.0, 0.0}, {}});
  for (const FoldResult& fold : cv.folds) EXPECT_EQ(fold.chosen, 1);
  EXPECT_EQ(cv.worst_fold, 2);
  EXPECT_DOUBLE_EQ(cv.worst_fold_f1, Counts(1, 2, 2).F1());
  EXPECT_EQ(ChooseOnAll(scores, {{1.0, 0.0}, {}}), 1);
  EXPECT_EQ(ChooseOnAll(scores, {{0.0, 1.0}, {}}), 0);
}

// Four candidates in a row of the grid: 0 and 1 a plateau, 2 the best
// alone but next to a cliff (its neighbour 3 fails). Without neighbours the
// spike wins; with them, the plateau does (0 and 1 tie, the lower index).
TEST(CrossValidate, WithNeighboursPrefersAPlateauToASpikeByACliff) {
  const std::vector<std::string> categories = {"a", "a"};
  const std::vector<int> folds = {0, 1};
  const SegmentScore good = Counts(9, 1, 1), best = Counts(10, 0, 0), bad = Counts(2, 8, 8);
  const std::vector<std::vector<SegmentScore>> scores = {
      {good, good}, {good, good}, {best, best}, {bad, bad}};
  Selection selection;
  selection.neighbours = {{1}, {0, 2}, {1, 3}, {2}};
  EXPECT_EQ(ChooseOnAll(scores), 2);
  EXPECT_EQ(ChooseOnAll(scores, selection), 0);
  const CrossValidation cv = CrossValidate(scores, folds, categories, selection);
  for (const FoldResult& fold : cv.folds) {
    EXPECT_EQ(fold.chosen, 0);
    EXPECT_DOUBLE_EQ(fold.train_f1, good.F1());
  }
}

TEST(CrossValidate, RefusesTablesThatDoNotFit) {
  const std::vector<std::vector<SegmentScore>> ragged = {{Counts(1, 0, 0), Counts(1, 0, 0)},
                                                         {Counts(1, 0, 0)}};
  EXPECT_THROW(CrossValidate(ragged, {0, 1}, {"a", "a"}), std::invalid_argument);
  EXPECT_THROW(CrossValidate({}, {0, 1}, {"a", "a"}), std::invalid_argument);
  const std::vector<std::vector<SegmentScore>> square = {{Counts(1, 0, 0), Counts(1, 0, 0)}};
  EXPECT_THROW(CrossValidate(square, {0, 1}, {"a"}), std::invalid_argument);
  EXPECT_THROW(CrossValidate(square, {0, 1}, {"a", "a"}, {{0.0, 1.0}, {}}), std::invalid_argument);
  EXPECT_THROW(CrossValidate(square, {0, 1}, {"a", "a"}, {{}, {{3}}}), std::invalid_argument);
}

}  // namespace
}  // namespace sqgrasp::bench
