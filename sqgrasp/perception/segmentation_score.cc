#include "sqgrasp/perception/segmentation_score.h"

#include <map>
#include <stdexcept>
#include <string>
#include <utility>

namespace sqgrasp {

double SegmentScore::Precision() const {
  const int predicted = true_positives + false_positives;
  return predicted > 0 ? static_cast<double>(true_positives) / predicted : 0.0;
}

double SegmentScore::Recall() const {
  const int truth = true_positives + false_negatives;
  return truth > 0 ? static_cast<double>(true_positives) / truth : 0.0;
}

double SegmentScore::F1() const {
  const double p = Precision(), r = Recall();
  return p + r > 0.0 ? 2.0 * p * r / (p + r) : 0.0;
}

SegmentScore& SegmentScore::operator+=(const SegmentScore& other) {
  true_positives += other.true_positives;
  false_positives += other.false_positives;
  false_negatives += other.false_negatives;
  ignored_predictions += other.ignored_predictions;
  return *this;
}

SegmentScore ScoreSegmentation(const std::vector<std::uint32_t>& truth,
                               const std::vector<std::uint32_t>& predicted,
                               const SegmentScoreOptions& options) {
  if (truth.size() != predicted.size()) {
    throw std::invalid_argument("ScoreSegmentation(): " + std::to_string(truth.size()) +
                                " true labels but " + std::to_string(predicted.size()) +
                                " predicted; pass one of each per point.");
  }
  if (!(options.min_iou > 0.0 && options.min_iou <= 1.0)) {
    throw std::invalid_argument("ScoreSegmentation(): min_iou = " +
                                std::to_string(options.min_iou) + "; it must be in (0, 1].");
  }
  std::map<std::uint32_t, int> truth_size, predicted_size;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> overlap;  // (predicted, truth)
  for (size_t i = 0; i < truth.size(); ++i) {
    const bool is_truth = truth[i] >= options.min_truth_object_label;
    const bool is_predicted = predicted[i] >= options.min_predicted_object_label;
    if (is_truth) ++truth_size[truth[i]];
    if (is_predicted) ++predicted_size[predicted[i]];
    if (is_truth && is_predicted) ++overlap[{predicted[i], truth[i]}];
  }
  std::map<std::uint32_t, bool> matched;
  SegmentScore score;
  for (const auto& [label, size] : predicted_size) {
    // Above IoU 0.5 with two different truths is impossible, so the best one
    // decides (a tie at exactly 0.5 goes to the lower truth label).
    double best_iou = 0.0;
    std::uint32_t best_truth = 0;
    for (auto it = overlap.lower_bound({label, 0}); it != overlap.end() && it->first.first == label;
         ++it) {
      const int shared = it->second;
      const double iou =
          static_cast<double>(shared) / (size + truth_size[it->first.second] - shared);
      if (iou > best_iou) {
        best_iou = iou;
        best_truth = it->first.second;
      }
    }
    if (best_iou < options.min_iou) {
      ++score.false_positives;
    } else if (truth_size[best_truth] < options.min_truth_points) {
      ++score.ignored_predictions;
    } else if (!matched[best_truth]) {
      matched[best_truth] = true;
      ++score.true_positives;
    } else {
      ++score.false_positives;  // a second prediction on an already matched truth
    }
  }
  for (const auto& [label, size] : truth_size) {
    if (size >= options.min_truth_points && !matched[label]) ++score.false_negatives;
  }
  return score;
}

}  // namespace sqgrasp
