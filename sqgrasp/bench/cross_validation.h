#pragma once

// `sqgrasp-bench-segment --cv K` (issue 14): parameters chosen on training
// folds only, scored on the held-out fold. The selection works on a table of
// per-scene scores (candidate × scene), computed once, so every fold split
// costs only sums.

#include <string>
#include <vector>

#include "sqgrasp/perception/segmentation_score.h"

namespace sqgrasp::bench {

/// Category-stratified K folds: within each category, the scenes in the
/// order given go to folds 0, 1, …, K−1, 0, … (so every fold holds about
/// 1/K of every category). Returns the fold of each scene.
/// @throws std::invalid_argument for k < 2 or more folds than scenes.
std::vector<int> StratifiedFolds(const std::vector<std::string>& categories, int k);

/// Leave-one-category-out: the fold of a scene is its category's index in
/// order of first appearance. `*names` (when given) receives the categories
/// in fold order.
std::vector<int> CategoryFolds(const std::vector<std::string>& categories,
                               std::vector<std::string>* names = nullptr);

/// One held-out fold.
struct FoldResult {
  /// The candidate chosen on the other folds.
  int chosen = -1;
  /// Its merit on the other folds (F1 of the counts summed over their
  /// scenes; with neighbours, the lowest over it and its neighbours).
  double train_f1 = 0.0;
  /// Its counts on this fold's scenes.
  SegmentScore test;
  /// Its counts on this fold's scenes, per category.
  std::vector<std::pair<std::string, SegmentScore>> test_by_category;
};

struct CrossValidation {
  std::vector<FoldResult> folds;
  /// Held-out counts pooled over the folds: every scene scored once, by the
  /// candidate chosen without it. This is the cross-validated F1.
  SegmentScore pooled;
  double mean_fold_f1 = 0.0;
  double worst_fold_f1 = 0.0;
  int worst_fold = -1;
};

/// How candidates are compared on the training scenes.
struct Selection {
  /// Ties go to the lower preference (e.g. the distance from the defaults;
  /// empty: the lower index).
  std::vector<double> preference;
  /// Empty, or per candidate its grid neighbours (one parameter one grid
  /// step away). Then a candidate's merit is the lowest F1 among itself and
  /// its neighbours: a plateau beats a spike next to a cliff, so the
  /// parameter chosen does not sit on an edge that new data would push it
  /// over.
  std::vector<std::vector<int>> neighbours;
};

/// Cross-validates the choice among candidates. `scores[c][s]` is candidate
/// c's score on scene s; a fold's candidate is the one of highest merit (see
/// Selection) on the scenes outside the fold.
/// @throws std::invalid_argument for an empty or ragged table, or sizes that
/// disagree.
CrossValidation CrossValidate(const std::vector<std::vector<SegmentScore>>& scores,
                              const std::vector<int>& fold_of_scene,
                              const std::vector<std::string>& categories,
                              const Selection& selection = {});

/// The candidate of highest merit over all scenes: what the procedure picks
/// given every scene, i.e. the default it justifies.
int ChooseOnAll(const std::vector<std::vector<SegmentScore>>& scores,
                const Selection& selection = {});

}  // namespace sqgrasp::bench
