#include "sqgrasp/bench/cross_validation.h"

#include <algorithm>
#include <limits>
#include <map>
#include <stdexcept>

namespace sqgrasp::bench {
namespace {

void CheckTable(const std::vector<std::vector<SegmentScore>>& scores, size_t num_scenes,
                const Selection& selection) {
  const std::vector<double>& preference = selection.preference;
  if (scores.empty()) throw std::invalid_argument("CrossValidate(): no candidates.");
  for (size_t c = 0; c < scores.size(); ++c) {
    if (scores[c].size() != num_scenes) {
      throw std::invalid_argument("CrossValidate(): candidate " + std::to_string(c) + " has " +
                                  std::to_string(scores[c].size()) + " scene scores, expected " +
                                  std::to_string(num_scenes) + ".");
    }
  }
  if (!preference.empty() && preference.size() != scores.size()) {
    throw std::invalid_argument("CrossValidate(): " + std::to_string(preference.size()) +
                                " preferences for " + std::to_string(scores.size()) +
                                " candidates.");
  }
  if (!selection.neighbours.empty() && selection.neighbours.size() != scores.size()) {
    throw std::invalid_argument("CrossValidate(): " + std::to_string(selection.neighbours.size()) +
                                " neighbour lists for " + std::to_string(scores.size()) +
                                " candidates.");
  }
  for (const std::vector<int>& list : selection.neighbours) {
    for (const int n : list) {
      if (n < 0 || static_cast<size_t>(n) >= scores.size()) {
        throw std::invalid_argument("CrossValidate(): neighbour " + std::to_string(n) +
                                    " is not a candidate.");
      }
    }
  }
}

// The best candidate on the scenes where use(s) is true: highest merit (F1
// of the summed counts, or its minimum over the grid neighbours), ties to
// the lower preference, then the lower index.
template <typename Use>
std::pair<int, double> Best(const std::vector<std::vector<SegmentScore>>& scores,
                            const Selection& selection, Use&& use) {
  std::vector<double> f1(scores.size());
  for (size_t c = 0; c < scores.size(); ++c) {
    SegmentScore sum;
    for (size_t s = 0; s < scores[c].size(); ++s) {
      if (use(s)) sum += scores[c][s];
    }
    f1[c] = sum.F1();
  }
  int best = -1;
  double best_merit = -1.0;
  double best_preference = std::numeric_limits<double>::infinity();
  for (size_t c = 0; c < scores.size(); ++c) {
    double merit = f1[c];
    if (!selection.neighbours.empty()) {
      for (const int n : selection.neighbours[c]) merit = std::min(merit, f1[n]);
    }
    const double p = selection.preference.empty() ? 0.0 : selection.preference[c];
    constexpr double kTie = 1e-12;
    if (merit > best_merit + kTie || (merit > best_merit - kTie && p < best_preference)) {
      best = static_cast<int>(c);
      best_merit = merit;
      best_preference = p;
    }
  }
  return {best, best_merit};
}

}  // namespace

std::vector<int> StratifiedFolds(const std::vector<std::string>& categories, int k) {
  if (k < 2 || static_cast<size_t>(k) > categories.size()) {
    throw std::invalid_argument("StratifiedFolds(): " + std::to_string(k) + " folds for " +
                                std::to_string(categories.size()) +
                                " scenes; pass 2 to the number of scenes.");
  }
  std::map<std::string, int> seen;
  std::vector<int> fold(categories.size());
  for (size_t s = 0; s < categories.size(); ++s) fold[s] = seen[categories[s]]++ % k;
  return fold;
}

std::vector<int> CategoryFolds(const std::vector<std::string>& categories,
                               std::vector<std::string>* names) {
  std::vector<std::string> order;
  std::vector<int> fold(categories.size());
  for (size_t s = 0; s < categories.size(); ++s) {
    auto it = std::find(order.begin(), order.end(), categories[s]);
    if (it == order.end()) it = order.insert(order.end(), categories[s]);
    fold[s] = static_cast<int>(it - order.begin());
  }
  if (names) *names = order;
  return fold;
}

CrossValidation CrossValidate(const std::vector<std::vector<SegmentScore>>& scores,
                              const std::vector<int>& fold_of_scene,
                              const std::vector<std::string>& categories,
                              const Selection& selection) {
  CheckTable(scores, fold_of_scene.size(), selection);
  if (categories.size() != fold_of_scene.size()) {
    throw std::invalid_argument("CrossValidate(): " + std::to_string(categories.size()) +
                                " categories for " + std::to_string(fold_of_scene.size()) +
                                " scenes.");
  }
  const int num_folds = *std::max_element(fold_of_scene.begin(), fold_of_scene.end()) + 1;
  CrossValidation cv;
  cv.worst_fold_f1 = std::numeric_limits<double>::infinity();
  double f1_sum = 0.0;
  for (int f = 0; f < num_folds; ++f) {
    FoldResult fold;
    const auto [chosen, train_f1] =
        Best(scores, selection, [&](size_t s) { return fold_of_scene[s] != f; });
    fold.chosen = chosen;
    fold.train_f1 = train_f1;
    std::map<std::string, SegmentScore> by_category;
    for (size_t s = 0; s < fold_of_scene.size(); ++s) {
      if (fold_of_scene[s] != f) continue;
      fold.test += scores[chosen][s];
      by_category[categories[s]] += scores[chosen][s];
    }
    fold.test_by_category.assign(by_category.begin(), by_category.end());
    cv.pooled += fold.test;
    const double f1 = fold.test.F1();
    f1_sum += f1;
    if (f1 < cv.worst_fold_f1) {
      cv.worst_fold_f1 = f1;
      cv.worst_fold = f;
    }
    cv.folds.push_back(std::move(fold));
  }
  cv.mean_fold_f1 = f1_sum / num_folds;
  return cv;
}

int ChooseOnAll(const std::vector<std::vector<SegmentScore>>& scores, const Selection& selection) {
  CheckTable(scores, scores.empty() ? 0 : scores[0].size(), selection);
  return Best(scores, selection, [](size_t) { return true; }).first;
}

}  // namespace sqgrasp::bench
