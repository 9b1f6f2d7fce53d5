#include "sqgrasp/perception/segmentation_score.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace sqgrasp {
namespace {

// n copies of a label.
std::vector<std::uint32_t> Repeat(std::uint32_t label, int n) {
  return std::vector<std::uint32_t>(n, label);
}

std::vector<std::uint32_t> Concat(std::initializer_list<std::vector<std::uint32_t>> parts) {
  std::vector<std::uint32_t> all;
  for (const auto& part : parts) all.insert(all.end(), part.begin(), part.end());
  return all;
}

TEST(ScoreSegmentation, CountsMatchesMissesAndSpuriousSegments) {
  // Truth: table, object 20 (200 points), object 30 (200), object 40 (200).
  const auto truth = Concat({Repeat(1, 100), Repeat(20, 200), Repeat(30, 200), Repeat(40, 200)});
  // Prediction: 20 exact; 30 and 40 merged (IoU 0.5 with each, then only one
  // can match); a spurious segment on the table.
  const auto predicted = Concat({Repeat(5, 100), Repeat(2, 200), Repeat(3, 400)});
  const SegmentScore score = ScoreSegmentation(truth, predicted);
  EXPECT_EQ(score.true_positives, 2);
  EXPECT_EQ(score.false_positives, 1);
  EXPECT_EQ(score.false_negatives, 1);
  EXPECT_DOUBLE_EQ(score.Precision(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(score.Recall(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(score.F1(), 2.0 / 3.0);
}

TEST(ScoreSegmentation, MergedObjectsBelowHalfIoUMatchNothing) {
  const auto truth = Concat({Repeat(20, 100), Repeat(30, 150), Repeat(40, 150)});
  const auto predicted = Repeat(2, 400);  // IoU 0.25, 0.375, 0.375
  const SegmentScore score = ScoreSegmentation(truth, predicted);
  EXPECT_EQ(score.true_positives, 0);
  EXPECT_EQ(score.false_positives, 1);
  EXPECT_EQ(score.false_negatives, 3);
  EXPECT_EQ(score.F1(), 0.0);
}

TEST(ScoreSegmentation, SmallTruthSegmentsAreNotScored) {
  const auto truth = Concat({Repeat(20, 300), Repeat(21, 50)});
  const auto predicted = Concat({Repeat(2, 300), Repeat(3, 50)});
  const SegmentScore score = ScoreSegmentation(truth, predicted);
  EXPECT_EQ(score.true_positives, 1);
  EXPECT_EQ(score.false_positives, 0);
  EXPECT_EQ(score.false_negatives, 0);
  EXPECT_EQ(score.ignored_predictions, 1);
  SegmentScore sum = score;
  sum += score;
  EXPECT_EQ(sum.true_positives, 2);
  EXPECT_EQ(sum.ignored_predictions, 2);
}

TEST(ScoreSegmentation, RejectsMismatchedSizes) {
  EXPECT_THROW(ScoreSegmentation({1, 2}, {1}), std::invalid_argument);
  SegmentScoreOptions options;
  options.min_iou = 0.0;
  EXPECT_THROW(ScoreSegmentation({1}, {1}, options), std::invalid_argument);
}

}  // namespace
}  // namespace sqgrasp
