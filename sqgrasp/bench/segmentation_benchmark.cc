// sqgrasp-bench-segment: the segmentation benchmark of DESIGN.md §7. Runs
// SegmentScene on the mOSD scenes (../shared/data/mosd/learn by default) in
// every mode asked for, scores each against the scene's per-point labels
// (object-level precision, recall and F1 at point IoU ≥ 0.5; mOSD labels 1–9
// are the table, ≥ 20 objects), overall and per scene category, and times
// each segmentation (file loading excluded). Writes JSON.

#include <tbb/parallel_for.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "sqgrasp/bench/cross_validation.h"
#include "sqgrasp/bench/pcl_lccp.h"
#include "sqgrasp/bench/statistics.h"
#include "sqgrasp/bench/view_files.h"
#include "sqgrasp/common/atomic_file.h"
#include "sqgrasp/common/stopwatch.h"
#include "sqgrasp/perception/cloud_io.h"
#include "sqgrasp/perception/segmentation.h"
#include "sqgrasp/perception/segmentation_score.h"
#include "sqgrasp/pipeline/scene.h"
#include "sqgrasp/synthetic/clutter.h"
#include "sqgrasp/synthetic/view.h"

namespace sqgrasp {
namespace {

// mOSD learn scenes by index (data README): 0–16 boxes, 17–24 stacked
// boxes, 25–32 occluded objects, 33–44 cylinders.
std::string Category(int index) {
  if (index <= 16) return "boxes";
  if (index <= 24) return "stacked_boxes";
  if (index <= 32) return "occluded";
  return "cylinders";
}

using bench::CategoryFolds;
using bench::ChooseOnAll;
using bench::CrossValidate;
using bench::CrossValidation;
using bench::FoldResult;
using bench::Median;
using bench::StratifiedFolds;

nlohmann::json ScoreJson(const SegmentScore& s) {
  return {{"true_positives", s.true_positives},
          {"false_positives", s.false_positives},
          {"false_negatives", s.false_negatives},
          {"precision", s.Precision()},
          {"recall", s.Recall()},
          {"f1", s.F1()}};
}

// Prints, for every true object, its size and the predicted segments that
// cover it (label: shared points / segment size).
void ExplainMisses(const std::vector<std::uint32_t>& truth,
                   const std::vector<std::uint32_t>& predicted,
                   const std::vector<Eigen::Vector3d>& points,
                   const std::optional<TableEstimate>& table) {
  std::map<std::uint32_t, std::map<std::uint32_t, int>> cover;
  std::map<std::uint32_t, int> truth_size, predicted_size;
  std::map<std::uint32_t, std::vector<double>> heights;
  for (size_t i = 0; i < truth.size(); ++i) {
    ++predicted_size[predicted[i]];
    if (truth[i] < 20) continue;
    ++truth_size[truth[i]];
    if (table) heights[truth[i]].push_back(table->plane.SignedDistance(points[i]));
    ++cover[truth[i]][predicted[i]];
  }
  for (const auto& [label, parts] : cover) {
    if (truth_size[label] < 100) continue;
    std::fprintf(stderr, "    truth %u (%d, height median %.1f max %.1f mm):", label,
                 truth_size[label], 1e3 * Median(heights[label]),
                 heights[label].empty()
                     ? 0.0
                     : 1e3 * *std::max_element(heights[label].begin(), heights[label].end()));
    for (const auto& [p, shared] : parts) {
      if (shared * 20 >= truth_size[label]) {
        std::fprintf(stderr, " %u:%d/%d", p, shared, predicted_size[p]);
      }
    }
    std::fprintf(stderr, "\n");
  }
}

// Synthetic clutter: rendered views of packed random objects (RandomClutter),
// every object one true segment. Prints and returns the scores per mode.
nlohmann::json RunSynthetic(int num_scenes, int num_objects, double noise_m, double max_gap_m,
                            const std::vector<std::string>& modes,
                            const SegmentationOptions& base) {
  std::map<std::string, SegmentScore> totals;
  std::map<std::string, std::vector<double>> times;
  std::mt19937_64 rng(2026);
  for (int scene = 0; scene < num_scenes; ++scene) {
    ClutterOptions clutter;
    clutter.num_objects = num_objects;
    clutter.max_gap_m = max_gap_m;
    const std::vector<Superquadric> objects = RandomClutter(rng, clutter);
    Eigen::Vector3d center = Eigen::Vector3d::Zero();
    for (const Superquadric& object : objects) center += object.center_W();
    center /= static_cast<double>(objects.size());
    CameraPlacementOptions camera;
    camera.min_distance_m = 0.7;
    camera.max_distance_m = 1.0;
    const Eigen::Isometry3d X_WC = RandomCameraPose(rng, center, camera);
    ViewOptions view_options;
    // About a Kinect's density: 1.7 mm between rays at 1 m.
    view_options.target_points = 2500 * num_objects;
    view_options.depth_noise_m = noise_m;
    view_options.include_table_points = true;
    view_options.table_margin_m = 0.15;
    const SyntheticView view = RenderView(objects, X_WC, view_options, rng);
    std::vector<std::uint32_t> truth(view.labels.size());
    for (size_t i = 0; i < truth.size(); ++i) {
      truth[i] = view.labels[i] >= 0 ? 20 + view.labels[i] : (view.labels[i] == -1 ? 1 : 0);
    }
    for (const std::string& mode_name : modes) {
      SegmentationOptions options = base;
      options.mode = ParseSegmentationMode(mode_name);
      const Segmentation segmentation =
          SegmentScene(view.points_C, Eigen::Vector3d::Zero(), options);
      totals[mode_name] += ScoreSegmentation(truth, segmentation.labels);
      times[mode_name].push_back(segmentation.time_ms);
    }
  }
  nlohmann::json report = {{"scenes", num_scenes},
                           {"objects_per_scene", num_objects},
                           {"depth_noise_m", noise_m},
                           {"modes", nlohmann::json::object()}};
  for (const std::string& mode_name : modes) {
    report["modes"][mode_name] = ScoreJson(totals[mode_name]);
    report["modes"][mode_name]["median_time_ms"] = Median(times[mode_name]);
    std::fprintf(
        stderr,
        "synthetic clutter (%d scenes x %d objects, noise %.1f mm) %-10s F1 %.3f (P %.3f R %.3f)\n",
        num_scenes, num_objects, noise_m * 1e3, mode_name.c_str(), totals[mode_name].F1(),
        totals[mode_name].Precision(), totals[mode_name].Recall());
  }
  return report;
}

// Distinct object labels (lccp replaces the labels, not the objects).
size_t CountObjects(const std::vector<std::uint32_t>& labels) {
  std::vector<std::uint32_t> objects;
  for (const std::uint32_t label : labels) {
    if (label >= kFirstObjectLabel) objects.push_back(label);
  }
  std::sort(objects.begin(), objects.end());
  return static_cast<size_t>(std::unique(objects.begin(), objects.end()) - objects.begin());
}

// The library mode a benchmark mode runs on: "lccp" (PCL's supervoxels and
// LCCP, pcl_lccp.h) splits what the euclidean mode finds above the table.
SegmentationMode ModeOf(const std::string& mode_name) {
  return mode_name == "lccp" ? SegmentationMode::kEuclidean : ParseSegmentationMode(mode_name);
}

// A segmentation of `cloud` in mode `mode_name`, run `repeats` times: the
// last result and the median time. With `models` (--model-based) the labels
// are FitScene's after its model-based split and merge with those options,
// and the time is FitScene's total (segmentation, fits, split, merge).
struct TimedSegmentation {
  Segmentation segmentation;
  double median_ms = 0.0;
};
TimedSegmentation SegmentRepeatedly(const PointCloud& cloud, const SegmentationOptions& base,
                                    const std::string& mode_name, int repeats,
                                    const std::optional<SceneOptions>& models,
                                    const bench::LccpOptions& lccp = {}) {
  SegmentationOptions options = base;
  options.mode = ModeOf(mode_name);
  TimedSegmentation timed;
  std::vector<double> run_times;
  for (int r = 0; r < repeats; ++r) {
    if (models) {
      SceneOptions scene = *models;
      scene.segmentation = options;
      SceneResult fitted = FitScene(cloud, scene);
      timed.segmentation = std::move(fitted.segmentation);
      run_times.push_back(fitted.total_ms);
    } else if (mode_name == "lccp") {
      const Stopwatch stopwatch;
      timed.segmentation = SegmentScene(cloud, options);
      timed.segmentation.labels =
          bench::LccpLabels(cloud, timed.segmentation, lccp, options.min_object_points);
      run_times.push_back(stopwatch.ElapsedMs());
    } else {
      timed.segmentation = SegmentScene(cloud, options);
      run_times.push_back(timed.segmentation.time_ms);
    }
  }
  timed.median_ms = Median(run_times);
  return timed;
}

// Rendered views with exact labels (`sqgrasp-sim --views-dir`: every
// round_R_view_V_labels.pcd, the view's points with a label field, 0 no
// return, 1 table, 2 + i object i). Each object is one true segment; the
// matcher is the mOSD one's (IoU >= 0.5, true segments under 100 points not
// scored). Prints and returns the scores per mode; nullopt without views.
std::optional<nlohmann::json> RunViews(const std::string& dir,
                                       const std::vector<std::string>& modes,
                                       const SegmentationOptions& base, int repeats,
                                       const std::optional<SceneOptions>& models,
                                       const bench::LccpOptions& lccp_options) {
  std::vector<std::string> paths;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (bench::IsViewLabelsFile(entry.path())) paths.push_back(entry.path().string());
  }
  if (paths.empty()) return std::nullopt;
  std::sort(paths.begin(), paths.end());
  SegmentScoreOptions score_options;
  score_options.min_truth_object_label = 2;
  std::map<std::string, SegmentScore> totals;
  std::map<std::string, std::vector<double>> times;
  std::map<std::string, nlohmann::json> per_view;
  for (const std::string& path : paths) {
    const PointCloud cloud = ReadPointCloud(path);
    if (cloud.labels.size() != cloud.points.size()) {
      throw std::invalid_argument("'" + path +
                                  "' has no label field; write views with "
                                  "sqgrasp-sim --views-dir.");
    }
    for (const std::string& mode_name : modes) {
      const TimedSegmentation timed =
          SegmentRepeatedly(cloud, base, mode_name, repeats, models, lccp_options);
      const Segmentation& segmentation = timed.segmentation;
      const SegmentScore score =
          ScoreSegmentation(cloud.labels, segmentation.labels, score_options);
      totals[mode_name] += score;
      times[mode_name].push_back(timed.median_ms);
      per_view[mode_name].push_back({{"view", std::filesystem::path(path).filename().string()},
                                     {"true_positives", score.true_positives},
                                     {"false_positives", score.false_positives},
                                     {"false_negatives", score.false_negatives},
                                     {"time_ms", times[mode_name].back()}});
    }
  }
  nlohmann::json report = {{"benchmark", "segmentation of rendered views"},
                           {"views_dir", dir},
                           {"views", paths.size()},
                           {"modes", nlohmann::json::object()}};
  for (const std::string& mode_name : modes) {
    report["modes"][mode_name] = ScoreJson(totals[mode_name]);
    report["modes"][mode_name]["median_time_ms"] = Median(times[mode_name]);
    report["modes"][mode_name]["views"] = per_view[mode_name];
    std::fprintf(stderr, "rendered views (%zu) %-10s F1 %.3f (P %.3f R %.3f)  median %.1f ms\n",
                 paths.size(), mode_name.c_str(), totals[mode_name].F1(),
                 totals[mode_name].Precision(), totals[mode_name].Recall(),
                 Median(times[mode_name]));
  }
  return report;
}

// A numeric parameter of SegmentationOptions that --cv chooses and the
// sensitivity table varies.
struct Parameter {
  const char* name;
  double SegmentationOptions::*member;
  /// Factor to the unit printed (1e3: mm).
  double display_scale;
  const char* unit;
};

std::vector<Parameter> TouchingParameters() {
  return {{"concavity_depth_m", &SegmentationOptions::concavity_depth_m, 1e3, "mm"},
          {"normal_radius_m", &SegmentationOptions::normal_radius_m, 1e3, "mm"},
          {"adjacency_m", &SegmentationOptions::adjacency_m, 1e3, "mm"},
          {"concavity_tolerance_deg", &SegmentationOptions::concavity_tolerance_deg, 1.0, "deg"}};
}

// A loaded scene with its labels: an mOSD learn scene, or a rendered view
// (--cv-views) with the views' label convention.
struct LearnScene {
  std::string name;
  std::string category;
  PointCloud cloud;
  SegmentScoreOptions score;
};

// Every scene's score under `options` (scenes segmented in parallel; the
// segmentation itself is single-threaded and deterministic).
std::vector<SegmentScore> ScoreScenes(const std::vector<LearnScene>& scenes,
                                      const SegmentationOptions& options) {
  std::vector<SegmentScore> scores(scenes.size());
  tbb::parallel_for(size_t{0}, scenes.size(), [&](size_t s) {
    scores[s] = ScoreSegmentation(scenes[s].cloud.labels,
                                  SegmentScene(scenes[s].cloud, options).labels, scenes[s].score);
  });
  return scores;
}

SegmentScore Sum(const std::vector<SegmentScore>& scores) {
  SegmentScore total;
  for (const SegmentScore& s : scores) total += s;
  return total;
}

nlohmann::json ParametersJson(const SegmentationOptions& options,
                              const std::vector<Parameter>& parameters) {
  nlohmann::json out = {{"mode", ToString(options.mode)}};
  for (const Parameter& p : parameters) out[p.name] = options.*p.member;
  return out;
}

std::string ParametersText(const SegmentationOptions& options,
                           const std::vector<Parameter>& parameters) {
  std::string text;
  char buffer[96];
  for (const Parameter& p : parameters) {
    std::snprintf(buffer, sizeof(buffer), "%s%s %.3g %s", text.empty() ? "" : ", ", p.name,
                  options.*p.member * p.display_scale, p.unit);
    text += buffer;
  }
  return text;
}

nlohmann::json CrossValidationJson(const CrossValidation& cv,
                                   const std::vector<SegmentationOptions>& candidates,
                                   const std::vector<Parameter>& parameters,
                                   const std::vector<std::string>& fold_names) {
  nlohmann::json folds = nlohmann::json::array();
  for (size_t f = 0; f < cv.folds.size(); ++f) {
    const FoldResult& fold = cv.folds[f];
    nlohmann::json categories = nlohmann::json::object();
    for (const auto& [category, score] : fold.test_by_category) {
      categories[category] = ScoreJson(score);
    }
    folds.push_back({{"fold", fold_names.empty() ? std::to_string(f) : fold_names[f]},
                     {"chosen", ParametersJson(candidates[fold.chosen], parameters)},
                     {"train_f1", fold.train_f1},
                     {"test", ScoreJson(fold.test)},
                     {"test_categories", categories}});
  }
  return {{"pooled", ScoreJson(cv.pooled)},
          {"mean_fold_f1", cv.mean_fold_f1},
          {"worst_fold_f1", cv.worst_fold_f1},
          {"worst_fold",
           fold_names.empty() ? std::to_string(cv.worst_fold) : fold_names[cv.worst_fold]},
          {"folds", folds}};
}

// One row of the ablation: a variant of the options (a mode, a cue on or
// off) whose parameters are chosen by cross-validation over a grid.
struct Variant {
  std::string name;
  SegmentationOptions base;
  std::vector<Parameter> parameters;
};

// --cv K: for every variant, the grid of its parameters (each at the
// multiples `levels` of its base value) is scored on every scene once; then
// category-stratified K-fold and leave-one-category-out cross-validation
// choose a grid point on the training folds and score it on the held-out
// one. Then the sensitivity of the first variant's base: F1 with one
// parameter at ±25 % and ±50 %.
//
// With `robust`, a grid point's merit is its lowest F1 over itself and its
// grid neighbours (bench::Selection), so the choice avoids cliff edges.
nlohmann::json RunCrossValidation(const std::vector<LearnScene>& scenes, int k,
                                  const std::vector<Variant>& variants,
                                  const std::vector<double>& levels, bool robust) {
  std::vector<std::string> categories;
  for (const LearnScene& scene : scenes) categories.push_back(scene.category);
  const std::vector<int> k_folds = StratifiedFolds(categories, k);
  std::vector<std::string> category_names;
  const std::vector<int> category_folds = CategoryFolds(categories, &category_names);
  nlohmann::json report = {{"benchmark", "segmentation cross-validation"},
                           {"scenes", scenes.size()},
                           {"k", k},
                           {"grid_levels", levels},
                           {"selection", robust ? "lowest F1 over the grid point and its "
                                                  "neighbours (plateau)"
                                                : "highest F1"},
                           {"variants", nlohmann::json::array()}};
  std::fprintf(stderr,
               "| variant | grid | CV F1 (%d-fold, pooled) | mean fold | worst fold | "
               "leave-one-category-out F1 | worst category | chosen on all |\n",
               k);
  for (const Variant& variant : variants) {
    std::vector<SegmentationOptions> candidates;
    std::vector<double> preference;
    std::vector<std::vector<size_t>> grid_index;  // per candidate, its level per parameter
    const size_t n = variant.parameters.size();
    std::vector<size_t> index(n, 0);
    for (;;) {
      SegmentationOptions options = variant.base;
      double distance = 0.0;
      for (size_t p = 0; p < n; ++p) {
        options.*variant.parameters[p].member *= levels[index[p]];
        distance += std::abs(std::log(levels[index[p]]));
      }
      bool valid = true;
      try {
        options.Validate();
      } catch (const std::invalid_argument&) {
        valid = false;  // e.g. adjacency above the normal radius
      }
      if (valid) {
        candidates.push_back(options);
        preference.push_back(distance);
        grid_index.push_back(index);
      }
      size_t p = 0;
      while (p < n && ++index[p] == levels.size()) index[p++] = 0;
      if (p == n) break;
    }
    std::vector<std::vector<SegmentScore>> table;
    table.reserve(candidates.size());
    for (const SegmentationOptions& candidate : candidates) {
      table.push_back(ScoreScenes(scenes, candidate));
    }
    // Grid neighbours: one parameter one level away (an invalid neighbour,
    // e.g. adjacency above the normal radius, is simply missing).
    bench::Selection selection;
    selection.preference = preference;
    if (robust) {
      selection.neighbours.resize(candidates.size());
      for (size_t a = 0; a < candidates.size(); ++a) {
        for (size_t b = 0; b < candidates.size(); ++b) {
          int steps = 0;
          bool one_apart = true;
          for (size_t p = 0; p < n; ++p) {
            const size_t d = grid_index[a][p] > grid_index[b][p]
                                 ? grid_index[a][p] - grid_index[b][p]
                                 : grid_index[b][p] - grid_index[a][p];
            steps += static_cast<int>(d);
            one_apart = one_apart && d <= 1;
          }
          if (steps == 1 && one_apart) selection.neighbours[a].push_back(static_cast<int>(b));
        }
      }
    }
    const CrossValidation cv = CrossValidate(table, k_folds, categories, selection);
    const CrossValidation loco = CrossValidate(table, category_folds, categories, selection);
    const int on_all = ChooseOnAll(table, selection);
    // The base itself, scored on all scenes (not cross-validated).
    const SegmentScore base_score = Sum(ScoreScenes(scenes, variant.base));
    report["variants"].push_back(
        {{"variant", variant.name},
         {"base", ParametersJson(variant.base, variant.parameters)},
         {"base_f1_all_scenes", base_score.F1()},
         {"grid_points", candidates.size()},
         {"k_fold", CrossValidationJson(cv, candidates, variant.parameters, {})},
         {"leave_one_category_out",
          CrossValidationJson(loco, candidates, variant.parameters, category_names)},
         {"chosen_on_all", ParametersJson(candidates[on_all], variant.parameters)},
         {"chosen_on_all_f1", Sum(table[on_all]).F1()}});
    std::fprintf(stderr, "| %s | %zu | %.3f | %.3f | %.3f | %.3f | %.3f (%s) | %s |\n",
                 variant.name.c_str(), candidates.size(), cv.pooled.F1(), cv.mean_fold_f1,
                 cv.worst_fold_f1, loco.pooled.F1(), loco.worst_fold_f1,
                 category_names[loco.worst_fold].c_str(),
                 ParametersText(candidates[on_all], variant.parameters).c_str());
    for (size_t f = 0; f < cv.folds.size(); ++f) {
      std::fprintf(stderr, "    fold %zu: train F1 %.3f, held-out F1 %.3f, chosen %s\n", f,
                   cv.folds[f].train_f1, cv.folds[f].test.F1(),
                   ParametersText(candidates[cv.folds[f].chosen], variant.parameters).c_str());
    }
  }

  // Sensitivity of the first variant's base (the defaults).
  const Variant& defaults = variants.front();
  const std::vector<double> factors = {0.5, 0.75, 1.25, 1.5};
  const std::vector<SegmentScore> base_scores = ScoreScenes(scenes, defaults.base);
  const double base_f1 = Sum(base_scores).F1();
  auto worst_fold_f1 = [&](const std::vector<SegmentScore>& scores) {
    double worst = 1.0;
    for (int f = 0; f < k; ++f) {
      SegmentScore sum;
      for (size_t s = 0; s < scores.size(); ++s) {
        if (k_folds[s] == f) sum += scores[s];
      }
      worst = std::min(worst, sum.F1());
    }
    return worst;
  };
  nlohmann::json sensitivity = nlohmann::json::array();
  std::fprintf(stderr,
               "\nsensitivity of the defaults (F1 on all %zu scenes %.3f, worst fold %.3f):\n"
               "| parameter | default | x0.5 | x0.75 | x1.25 | x1.5 | on a cliff |\n",
               scenes.size(), base_f1, worst_fold_f1(base_scores));
  for (const Parameter& p : defaults.parameters) {
    nlohmann::json row = {{"parameter", p.name}, {"default", defaults.base.*p.member}};
    std::string cells;
    bool cliff = false;
    for (const double factor : factors) {
      SegmentationOptions options = defaults.base;
      options.*p.member *= factor;
      char cell[48];
      try {
        options.Validate();
      } catch (const std::invalid_argument&) {
        row["f1_at"].push_back({{"factor", factor}, {"f1", nullptr}});
        cells += " | invalid";
        continue;
      }
      const std::vector<SegmentScore> scores = ScoreScenes(scenes, options);
      const double f1 = Sum(scores).F1();
      if (std::abs(factor - 1.0) <= 0.25 + 1e-9 && base_f1 - f1 > 0.03) cliff = true;
      row["f1_at"].push_back(
          {{"factor", factor}, {"f1", f1}, {"worst_fold_f1", worst_fold_f1(scores)}});
      std::snprintf(cell, sizeof(cell), " | %.3f", f1);
      cells += cell;
    }
    row["cliff"] = cliff;
    sensitivity.push_back(row);
    std::fprintf(stderr, "| %s | %.3g %s%s | %s |\n", p.name,
                 defaults.base.*p.member * p.display_scale, p.unit, cells.c_str(),
                 cliff ? "yes" : "no");
  }
  report["sensitivity"] = {{"base_f1", base_f1}, {"rows", sensitivity}};
  return report;
}

// The JSON report to stdout, or atomically to `output`.
void WriteReport(const nlohmann::json& report, const std::string& output) {
  const std::string text = report.dump(2) + "\n";
  if (output.empty()) {
    std::cout << text << std::flush;
  } else {
    WriteFileAtomically("sqgrasp-bench-segment", output, text);
  }
}

int Run(int argc, char** argv) {
  CLI::App app{"sqgrasp-bench-segment: segmentation on mOSD scenes (DESIGN.md §7)"};
  std::string data_dir = std::string(SQGRASP_SHARED_DATA_DIR) + "/mosd/learn";
  std::vector<std::string> modes = {"euclidean", "touching"};
  std::string output;
  int repeats = 5;
  int first = 0, last = -1;
  bool unorganised = false;
  bool verbose = false;
  bool fit = false;
  int synthetic_scenes = 0, synthetic_objects = 10;
  double synthetic_noise_m = 0.0015, synthetic_gap_m = 0.005;
  app.add_option("--data", data_dir, "Folder with learnN.pcd scenes")->capture_default_str();
  app.add_option("--mode", modes,
                 "Modes to run: euclidean, touching, lccp (PCL's supervoxels + LCCP on what "
                 "euclidean finds above the table, PCL's example settings; labels only)")
      ->check(CLI::IsMember({"euclidean", "touching", "lccp"}))
      ->capture_default_str();
  bench::LccpOptions lccp_options;
  app.add_option("--lccp-min-segment", lccp_options.min_segment_supervoxels,
                 "With --mode lccp: LCCP's min_segment_size, supervoxels (0 to 100000)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  app.add_option("--repeats", repeats, "Timed runs per scene (the median is reported)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--first", first, "First scene index")->capture_default_str();
  app.add_option("--last", last, "Last scene index (-1: all)")->capture_default_str();
  app.add_flag("--unorganised", unorganised,
               "Shuffle the points of every scene before segmenting (as an unorganised cloud)");
  SegmentationOptions base;
  app.add_option("--voxel", base.voxel_size_m, "voxel_size_m")->capture_default_str();
  app.add_option("--table-distance", base.table_distance_m, "table_distance_m")
      ->capture_default_str();
  app.add_option("--min-height", base.object_min_height_m, "object_min_height_m")
      ->capture_default_str();
  app.add_option("--min-top", base.object_min_top_m, "object_min_top_m")->capture_default_str();
  app.add_option("--tolerance", base.cluster_tolerance_m, "cluster_tolerance_m")
      ->capture_default_str();
  app.add_option("--normal-radius", base.normal_radius_m, "normal_radius_m")->capture_default_str();
  app.add_option("--adjacency", base.adjacency_m, "adjacency_m")->capture_default_str();
  app.add_option("--concavity-tolerance", base.concavity_tolerance_deg, "concavity_tolerance_deg")
      ->capture_default_str();
  app.add_option("--concavity-depth", base.concavity_depth_m, "concavity_depth_m")
      ->capture_default_str();
  app.add_option("--depth-discontinuities", base.depth_discontinuities,
                 "depth_discontinuities (organised clouds): true or false")
      ->capture_default_str();
  app.add_option("--depth-noise", base.depth_noise_at_1m_m, "depth_noise_at_1m_m")
      ->capture_default_str();
  app.add_option("--jump-sigmas", base.depth_jump_sigmas, "depth_jump_sigmas")
      ->capture_default_str();
  app.add_option("--colour-seams", base.colour_seams,
                 "colour_seams (clouds with colour): true or false")
      ->capture_default_str();
  app.add_option("--colour-max-chroma", base.colour_max_chroma_distance,
                 "colour_max_chroma_distance (CIELAB a*b* units)")
      ->capture_default_str();
  app.add_flag("--fit", fit,
               "Also time the whole `sqgrasp fit` pipeline (FitScene: segmentation, then all "
               "objects fitted in parallel) per scene");
  app.add_option("--synthetic", synthetic_scenes,
                 "Instead of mOSD: this many rendered scenes of packed random objects")
      ->capture_default_str();
  app.add_option("--synthetic-objects", synthetic_objects, "Objects per synthetic scene")
      ->capture_default_str();
  app.add_option("--synthetic-noise", synthetic_noise_m, "Depth noise of the synthetic views, m")
      ->capture_default_str();
  app.add_option("--synthetic-gap", synthetic_gap_m,
                 "Largest gap between neighbouring footprints, m (0: all touching)")
      ->capture_default_str();
  std::string views_dir;
  CLI::Option* views_option = app.add_option(
      "--views", views_dir,
      "Instead of mOSD: the rendered views of `sqgrasp-sim --views-dir DIR` with their "
      "exact instance labels (every *_labels.pcd in DIR)");
  int cv_folds = 0;
  CLI::Option* cv_option =
      app.add_option(
             "--cv", cv_folds,
             "Cross-validate the parameters on the learn scenes: category-stratified K folds "
             "and leave-one-category-out, with the ablation and sensitivity tables (0: off)")
          ->check(CLI::NonNegativeNumber)
          ->capture_default_str();
  std::vector<double> cv_levels = {0.5, 0.75, 1.0, 1.25, 1.5};
  app.add_option("--cv-levels", cv_levels,
                 "Multiples of each parameter's default the --cv grid takes")
      ->capture_default_str();
  std::vector<std::string> cv_views;
  app.add_option("--cv-views", cv_views,
                 "With --cv: also these folders of rendered views (sqgrasp-sim --views-dir), each "
                 "a category of its own");
  std::vector<std::string> cv_variants;
  app.add_option("--cv-variants", cv_variants,
                 "With --cv: the ablation rows besides the defaults (discontinuities, colour, "
                 "pairwise, "
                 "euclidean; default: all)")
      ->check(CLI::IsMember({"discontinuities", "colour", "pairwise", "euclidean"}));
  bool model_based = false, no_split = false, no_merge = false;
  SceneOptions model_options;
  CLI::Option* split_option = app.add_flag(
      "--model-based", model_based,
      "Score the labels after FitScene's model-based split and merge (and time FitScene); not "
      "with --cv or --synthetic");
  split_option->excludes(cv_option);
  app.add_flag("--no-split", no_split, "With --model-based: no model-based split")
      ->needs(split_option);
  app.add_flag("--no-merge", no_merge, "With --model-based: no model-based merge")
      ->needs(split_option);
  app.add_option("--split-min-rms", model_options.split_min_rms_m,
                 "With --model-based: split_min_rms_m")
      ->needs(split_option)
      ->capture_default_str();
  app.add_option("--split-max-ratio", model_options.split_max_rms_ratio,
                 "With --model-based: split_max_rms_ratio")
      ->needs(split_option)
      ->capture_default_str();
  app.add_option("--merge-min-explained", model_options.merge_min_explained,
                 "With --model-based: merge_min_explained")
      ->needs(split_option)
      ->capture_default_str();
  cv_option->excludes(views_option);
  bool cv_peak = false;
  app.add_flag("--cv-peak", cv_peak,
               "Choose the grid point of highest training F1 (default: of highest lowest F1 over "
               "it and its grid neighbours, which avoids cliff edges)");
  app.add_flag("--verbose", verbose,
               "Explain every missed object: which predicted segment covers it");
  app.add_option("-o,--output", output, "JSON output file (default: stdout)");
  CLI11_PARSE(app, argc, argv);
  const bool lccp = std::find(modes.begin(), modes.end(), "lccp") != modes.end();
  if (lccp && (model_based || fit || synthetic_scenes > 0 || cv_folds > 0)) {
    std::cerr << "sqgrasp-bench-segment: --mode lccp scores labels only; drop --model-based, "
                 "--fit, --synthetic and --cv, or run lccp on its own.\n";
    return 2;
  }
  if (!lccp && app.count("--lccp-min-segment") > 0) {
    std::cerr << "sqgrasp-bench-segment: --lccp-min-segment needs --mode lccp.\n";
    return 2;
  }
  if (no_split && no_merge) {
    std::cerr << "sqgrasp-bench-segment: --no-split with --no-merge leaves nothing model-based; "
                 "drop --model-based to score the segmentation alone.\n";
    return 2;
  }
  if (synthetic_scenes > 0 && (model_based || cv_folds > 0 || !views_dir.empty())) {
    std::cerr << "sqgrasp-bench-segment: --synthetic runs on its own; drop --model-based, --cv "
                 "and --views.\n";
    return 2;
  }
  std::optional<SceneOptions> models;
  if (model_based) {
    models = model_options;
    models->model_split = !no_split;
    models->model_merge = !no_merge;
    models->Validate();  // a bad --split-* or --merge-* value is named before any scene is read
  }
  if (const std::filesystem::path out(output); !output.empty() && out.has_parent_path() &&
                                               !std::filesystem::is_directory(out.parent_path())) {
    std::cerr << "sqgrasp-bench-segment: the directory of -o '" << output
              << "' does not exist; create it first.\n";
    return 2;
  }

  if (!views_dir.empty()) {
    if (!std::filesystem::is_directory(views_dir)) {
      std::cerr << "sqgrasp-bench-segment: --views '" << views_dir
                << "' is not a directory; pass the folder of sqgrasp-sim --views-dir.\n";
      return 2;
    }
    const std::optional<nlohmann::json> report =
        RunViews(views_dir, modes, base, repeats, models, lccp_options);
    if (!report) {
      std::cerr << "sqgrasp-bench-segment: no *_labels.pcd in --views '" << views_dir
                << "'; write the views with sqgrasp-sim --views-dir.\n";
      return 2;
    }
    WriteReport(*report, output);
    return 0;
  }
  if (synthetic_scenes > 0) {
    const nlohmann::json report = RunSynthetic(synthetic_scenes, synthetic_objects,
                                               synthetic_noise_m, synthetic_gap_m, modes, base);
    WriteReport(report, output);
    return 0;
  }
  std::vector<std::pair<int, std::string>> scenes;
  for (int index = first; last < 0 || index <= last; ++index) {
    const std::string path = data_dir + "/learn" + std::to_string(index) + ".pcd";
    if (!std::filesystem::exists(path)) break;
    scenes.emplace_back(index, path);
  }
  if (scenes.empty()) {
    std::cerr << "sqgrasp-bench-segment: no scene learn" << first << ".pcd in '" << data_dir
              << "'; pass --data with the mOSD learn folder.\n";
    return 2;
  }

  if (cv_folds > 0) {
    std::vector<LearnScene> learn;
    for (const auto& [index, path] : scenes) {
      PointCloud cloud = ReadPointCloud(path);
      if (cloud.labels.size() != cloud.points.size()) {
        std::cerr << "sqgrasp-bench-segment: '" << path << "' has no label field.\n";
        return 2;
      }
      learn.push_back({"learn" + std::to_string(index), Category(index), std::move(cloud), {}});
    }
    for (const std::string& dir : cv_views) {
      std::vector<std::string> paths;
      if (std::filesystem::is_directory(dir)) {
        for (const auto& entry : std::filesystem::directory_iterator(dir)) {
          if (bench::IsViewLabelsFile(entry.path())) paths.push_back(entry.path().string());
        }
      }
      if (paths.empty()) {
        std::cerr << "sqgrasp-bench-segment: --cv-views '" << dir
                  << "' holds no *_labels.pcd; write views with sqgrasp-sim --views-dir.\n";
        return 2;
      }
      std::sort(paths.begin(), paths.end());
      const std::string category =
          "rendered_" + std::filesystem::path(dir).lexically_normal().filename().string();
      for (const std::string& path : paths) {
        PointCloud cloud = ReadPointCloud(path);
        if (cloud.labels.size() != cloud.points.size()) {
          std::cerr << "sqgrasp-bench-segment: '" << path << "' has no label field.\n";
          return 2;
        }
        SegmentScoreOptions score;
        score.min_truth_object_label = 2;
        learn.push_back(
            {std::filesystem::path(path).filename().string(), category, std::move(cloud), score});
      }
    }
    for (const double level : cv_levels) {
      if (!(level > 0.0) || !std::isfinite(level)) {
        std::cerr << "sqgrasp-bench-segment: --cv-levels " << level
                  << " is not a positive multiple; pass factors such as 0.5 1 1.5.\n";
        return 2;
      }
    }
    if (cv_folds < 2 || static_cast<size_t>(cv_folds) > learn.size()) {
      std::cerr << "sqgrasp-bench-segment: --cv " << cv_folds << " needs 2 to " << learn.size()
                << " folds for the " << learn.size() << " scenes found.\n";
      return 2;
    }
    std::vector<Variant> variants;
    auto wanted = [&](const char* name) {
      return cv_variants.empty() ||
             std::find(cv_variants.begin(), cv_variants.end(), name) != cv_variants.end();
    };
    SegmentationOptions touching = base;
    touching.mode = SegmentationMode::kTouching;
    // The first variant is always the defaults' (the sensitivity table's).
    variants.push_back({"touching (defaults)", touching, TouchingParameters()});
    SegmentationOptions discontinuities = touching;
    discontinuities.depth_discontinuities = !touching.depth_discontinuities;
    if (wanted("discontinuities")) {
      variants.push_back({discontinuities.depth_discontinuities
                              ? "touching + depth discontinuities"
                              : "touching - depth discontinuities",
                          discontinuities, TouchingParameters()});
    }
    SegmentationOptions colour = touching;
    colour.colour_seams = !touching.colour_seams;
    if (wanted("colour")) {
      // The colour threshold with the concavity depth, the cue it competes
      // with; the other parameters at their defaults (mOSD has colour, the
      // rendered views have none).
      variants.push_back({colour.colour_seams ? "touching + colour" : "touching - colour",
                          colour,
                          {TouchingParameters().front(),
                           {"colour_max_chroma_distance",
                            &SegmentationOptions::colour_max_chroma_distance, 1.0, "a*b*"}}});
    }
    SegmentationOptions pairwise = touching;
    pairwise.concavity_depth_m = 1.0;  // no cell is ever a seam: the pairwise criterion alone
    std::vector<Parameter> pairwise_parameters = TouchingParameters();
    pairwise_parameters.erase(pairwise_parameters.begin());
    if (wanted("pairwise")) {
      variants.push_back(
          {"touching without concavity depth (pairwise LCCP only)", pairwise, pairwise_parameters});
    }
    SegmentationOptions euclidean = base;
    euclidean.mode = SegmentationMode::kEuclidean;
    if (wanted("euclidean")) {
      variants.push_back(
          {"euclidean",
           euclidean,
           {{"cluster_tolerance_m", &SegmentationOptions::cluster_tolerance_m, 1e3, "mm"}}});
    }
    nlohmann::json report = RunCrossValidation(learn, cv_folds, variants, cv_levels, !cv_peak);
    report["data"] = data_dir;
    WriteReport(report, output);
    return 0;
  }

  nlohmann::json report = {{"benchmark", "segmentation"},
                           {"data", data_dir},
                           {"unorganised", unorganised},
                           {"modes", nlohmann::json::object()}};
  std::map<std::string, std::map<std::string, SegmentScore>> by_category;
  std::map<std::string, SegmentScore> overall;
  std::map<std::string, std::vector<double>> times;
  std::map<std::string, nlohmann::json> per_scene;
  // FitScene total times by the number of objects fitted.
  std::map<std::string, std::map<int, std::vector<double>>> fit_times;
  for (const auto& [index, path] : scenes) {
    PointCloud cloud = ReadPointCloud(path);
    if (cloud.labels.size() != cloud.points.size()) {
      std::cerr << "sqgrasp-bench-segment: '" << path << "' has no label field.\n";
      return 2;
    }
    if (unorganised) {  // same points, seeded shuffle
      std::vector<size_t> order(cloud.points.size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::mt19937_64 rng(static_cast<std::uint64_t>(index));
      std::shuffle(order.begin(), order.end(), rng);
      // An unorganised cloud: no pixel grid (so no grid cues), the points in
      // the shuffled order with their labels and colours.
      PointCloud shuffled = cloud;
      for (size_t i = 0; i < order.size(); ++i) {
        shuffled.points[i] = cloud.points[order[i]];
        shuffled.labels[i] = cloud.labels[order[i]];
        if (!cloud.rgb.empty()) shuffled.rgb[i] = cloud.rgb[order[i]];
        shuffled.source_indices[i] = static_cast<int>(i);
      }
      shuffled.width = static_cast<int>(order.size());
      shuffled.height = 1;
      shuffled.num_source_points = static_cast<int>(order.size());
      cloud = std::move(shuffled);
    }
    for (const std::string& mode_name : modes) {
      SegmentationOptions options = base;
      options.mode = ModeOf(mode_name);
      const TimedSegmentation timed =
          SegmentRepeatedly(cloud, base, mode_name, repeats, models, lccp_options);
      const Segmentation& segmentation = timed.segmentation;
      const double time_ms = timed.median_ms;
      double fit_total_ms = 0.0;
      if (fit) {
        // With --model-based, its options; otherwise neither split nor merge.
        SceneOptions scene_options = models.value_or(SceneOptions{});
        scene_options.model_split = models.has_value() && models->model_split;
        scene_options.model_merge = models.has_value() && models->model_merge;
        scene_options.segmentation = options;
        std::vector<double> totals;
        int fitted = 0;
        for (int r = 0; r < repeats; ++r) {
          const SceneResult scene = FitScene(cloud, scene_options);
          totals.push_back(scene.total_ms);
          fitted = static_cast<int>(scene.objects.size());
        }
        fit_total_ms = Median(totals);
        fit_times[mode_name][fitted].push_back(fit_total_ms);
      }
      const SegmentScore score = ScoreSegmentation(cloud.labels, segmentation.labels);
      overall[mode_name] += score;
      by_category[mode_name][Category(index)] += score;
      times[mode_name].push_back(time_ms);
      per_scene[mode_name].push_back({{"scene", "learn" + std::to_string(index)},
                                      {"category", Category(index)},
                                      {"objects", CountObjects(segmentation.labels)},
                                      {"true_positives", score.true_positives},
                                      {"false_positives", score.false_positives},
                                      {"false_negatives", score.false_negatives},
                                      {"time_ms", time_ms},
                                      {"fit_scene_total_ms", fit_total_ms}});
      std::fprintf(stderr, "learn%-3d %-10s TP %2d FP %2d FN %2d  %6.1f ms\n", index,
                   mode_name.c_str(), score.true_positives, score.false_positives,
                   score.false_negatives, time_ms);
      if (verbose) {
        ExplainMisses(cloud.labels, segmentation.labels, cloud.points, segmentation.table);
      }
    }
  }
  for (const std::string& mode_name : modes) {
    nlohmann::json mode = {
        {"overall", ScoreJson(overall[mode_name])},
        {"median_time_ms", Median(times[mode_name])},
        {"max_time_ms", *std::max_element(times[mode_name].begin(), times[mode_name].end())},
        {"categories", nlohmann::json::object()},
        {"scenes", per_scene[mode_name]}};
    for (const auto& [category, score] : by_category[mode_name]) {
      mode["categories"][category] = ScoreJson(score);
    }
    if (fit) {
      nlohmann::json by_count = nlohmann::json::object();
      for (const auto& [count, totals] : fit_times[mode_name]) {
        by_count[std::to_string(count)] = {{"scenes", totals.size()},
                                           {"median_total_ms", Median(totals)}};
        std::fprintf(stderr, "%-10s fit scene, %d objects: %zu scenes, median total %.1f ms\n",
                     mode_name.c_str(), count, totals.size(), Median(totals));
      }
      mode["fit_scene_by_object_count"] = by_count;
    }
    report["modes"][mode_name] = mode;
    std::fprintf(stderr, "%-10s F1 %.3f (P %.3f R %.3f)  median %.1f ms |", mode_name.c_str(),
                 overall[mode_name].F1(), overall[mode_name].Precision(),
                 overall[mode_name].Recall(), Median(times[mode_name]));
    for (const auto& [category, score] : by_category[mode_name]) {
      std::fprintf(stderr, " %s %.3f", category.c_str(), score.F1());
    }
    std::fprintf(stderr, "\n");
  }
  WriteReport(report, output);
  return 0;
}

}  // namespace
}  // namespace sqgrasp

int main(int argc, char** argv) {
  try {
    return sqgrasp::Run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "sqgrasp-bench-segment: " << e.what() << "\n";
    return 2;
  }
}
