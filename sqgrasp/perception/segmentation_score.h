#pragma once

#include <cstdint>
#include <vector>

namespace sqgrasp {

/// How a segmentation is scored against per-point ground truth (DESIGN.md §7).
struct SegmentScoreOptions {
  /// Ground-truth labels at or above this are objects, each label its own
  /// segment (mOSD: 20, 21, ... ; 1–9 are the table, 0 invalid).
  std::uint32_t min_truth_object_label = 20;
  /// Predicted labels at or above this are objects (sqgrasp: 2, 3, ...).
  std::uint32_t min_predicted_object_label = 2;
  /// Ground-truth segments with fewer points are not scored: a prediction
  /// matching one counts neither way.
  int min_truth_points = 100;
  /// A prediction matches a ground-truth segment at point IoU ≥ this.
  double min_iou = 0.5;
};

/// Object-level counts. Above IoU 0.5 a segment can match at most one other;
/// at exactly 0.5 a prediction may tie between two truths, and the truth with
/// the lower label is taken.
struct SegmentScore {
  int true_positives = 0;
  int false_positives = 0;
  int false_negatives = 0;
  /// Predictions matching an unscored (too small) ground-truth segment.
  int ignored_predictions = 0;

  double Precision() const;
  double Recall() const;
  double F1() const;
  SegmentScore& operator+=(const SegmentScore& other);
};

/// Scores predicted labels against true labels, one of each per point.
/// @throws std::invalid_argument when the sizes differ or min_iou is not in (0, 1].
SegmentScore ScoreSegmentation(const std::vector<std::uint32_t>& truth,
                               const std::vector<std::uint32_t>& predicted,
                               const SegmentScoreOptions& options = {});

}  // namespace sqgrasp
