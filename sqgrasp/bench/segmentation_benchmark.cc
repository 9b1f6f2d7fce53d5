// sqgrasp-bench-segment: the segmentation benchmark of DESIGN.md §7. Runs
// SegmentScene on the mOSD scenes (../shared/data/mosd/learn by default) in
// every mode asked for, scores each against the scene's per-point labels
// (object-level precision, recall and F1 at point IoU ≥ 0.5; mOSD labels 1–9
// are the table, ≥ 20 objects), overall and per scene category, and times
// each segmentation (file loading excluded). Writes JSON.

#include <CLI/CLI.hpp>
#include <algorithm>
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

#include "sqgrasp/bench/statistics.h"
#include "sqgrasp/bench/view_files.h"
#include "sqgrasp/common/atomic_file.h"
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

using bench::Median;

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

// A segmentation of `cloud` in mode `mode_name`, run `repeats` times: the
// last result and the median time.
struct TimedSegmentation {
  Segmentation segmentation;
  double median_ms = 0.0;
};
TimedSegmentation SegmentRepeatedly(const PointCloud& cloud, const SegmentationOptions& base,
                                    const std::string& mode_name, int repeats) {
  SegmentationOptions options = base;
  options.mode = ParseSegmentationMode(mode_name);
  TimedSegmentation timed;
  std::vector<double> run_times;
  for (int r = 0; r < repeats; ++r) {
    timed.segmentation = SegmentScene(cloud.points, cloud.sensor_origin, options);
    run_times.push_back(timed.segmentation.time_ms);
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
                                       const SegmentationOptions& base, int repeats) {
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
      const TimedSegmentation timed = SegmentRepeatedly(cloud, base, mode_name, repeats);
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
  app.add_option("--mode", modes, "Modes to run: euclidean, touching")->capture_default_str();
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
  app.add_option("--views", views_dir,
                 "Instead of mOSD: the rendered views of `sqgrasp-sim --views-dir DIR` with their "
                 "exact instance labels (every *_labels.pcd in DIR)");
  app.add_flag("--verbose", verbose,
               "Explain every missed object: which predicted segment covers it");
  app.add_option("-o,--output", output, "JSON output file (default: stdout)");
  CLI11_PARSE(app, argc, argv);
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
    const std::optional<nlohmann::json> report = RunViews(views_dir, modes, base, repeats);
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
      PointCloud shuffled = cloud;
      for (size_t i = 0; i < order.size(); ++i) {
        shuffled.points[i] = cloud.points[order[i]];
        shuffled.labels[i] = cloud.labels[order[i]];
      }
      cloud = std::move(shuffled);
    }
    for (const std::string& mode_name : modes) {
      SegmentationOptions options = base;
      options.mode = ParseSegmentationMode(mode_name);
      const TimedSegmentation timed = SegmentRepeatedly(cloud, base, mode_name, repeats);
      const Segmentation& segmentation = timed.segmentation;
      const double time_ms = timed.median_ms;
      double fit_total_ms = 0.0;
      if (fit) {
        SceneOptions scene_options;
        scene_options.segmentation = options;
        std::vector<double> totals;
        int fitted = 0;
        for (int r = 0; r < repeats; ++r) {
          const SceneResult scene = FitScene(cloud.points, cloud.sensor_origin, scene_options);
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
                                      {"objects", segmentation.objects.size()},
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
