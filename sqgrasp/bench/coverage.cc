#include "sqgrasp/bench/coverage.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/bench/statistics.h"
#include "sqgrasp/bench/view_files.h"
#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/atomic_file.h"
#include "sqgrasp/perception/cloud_io.h"
#include "sqgrasp/pipeline/planner.h"

namespace sqgrasp::bench {
namespace {

using Json = nlohmann::json;

// The rejection stages in the order PlanObjectGrasps checks them.
std::vector<std::pair<const char*, int>> Stages(const GraspRejections& r) {
  return {{"too_wide", r.too_wide},     {"too_narrow", r.too_narrow},
          {"from_below", r.from_below}, {"table", r.table},
          {"shallow", r.shallow},       {"contacts", r.contacts},
          {"friction", r.friction},     {"models", r.models},
          {"points", r.points},         {"unreachable", r.unreachable}};
}

// The last stage in check order that rejected anything: where the last
// surviving hypotheses were removed. "no_hypotheses" when nothing was
// rejected: the object got no hypothesis at all (no_grasp_reason says why,
// e.g. a model outside its silhouette).
std::string LastStage(const GraspRejections& r) {
  std::string last = "no_hypotheses";
  for (const auto& [name, count] : Stages(r)) {
    if (count > 0) last = name;
  }
  return last;
}

// The scenes of a directory: its .pcd and .ply files, but not the label
// clouds sqgrasp-sim --views-dir writes beside its views (*_labels.pcd, the
// same points: they would count every view twice).
std::vector<std::string> SceneFiles(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string ext = entry.path().extension().string();
    if (entry.is_regular_file() && !IsViewLabelsFile(entry.path()) &&
        (ext == ".pcd" || ext == ".ply")) {
      files.push_back(entry.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Applies one `--set KEY=VALUE`; false (with a message) for an unknown key
// or a value that is not a number.
bool SetOption(const std::string& key, const std::string& value, PlannerOptions* options) {
  char* end = nullptr;
  const double number = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != '\0' || !std::isfinite(number)) {
    std::fprintf(stderr, "sqgrasp-bench-plan: --set %s=%s: the value is not a number.\n",
                 key.c_str(), value.c_str());
    return false;
  }
  GraspOptions& grasp = options->grasp;
  const bool is_integer_key = key == "extra_heights" || key == "sampled_headings";
  if (is_integer_key && !(number == std::floor(number) && std::abs(number) <= 1e6)) {
    std::fprintf(stderr,
                 "sqgrasp-bench-plan: --set %s=%s: give a whole number (the planner's range "
                 "applies).\n",
                 key.c_str(), value.c_str());
    return false;
  }
  if (key == "grasp_budget_ms") {
    options->grasp_budget_ms = number;
  } else if (key == "exact_collision") {
    grasp.exact_collision = number != 0.0;
  } else if (key == "free_space_margin_m") {
    grasp.free_space_margin_m = number;
  } else if (key == "neighbour_clearance_m") {
    grasp.neighbour_clearance_m = number;
  } else if (key == "extra_heights") {
    grasp.extra_heights = static_cast<int>(number);
  } else if (key == "sampled_headings") {
    grasp.sampled_headings = static_cast<int>(number);
  } else {
    std::fprintf(stderr,
                 "sqgrasp-bench-plan: --set %s: unknown option; use grasp_budget_ms, "
                 "exact_collision, free_space_margin_m, neighbour_clearance_m, extra_heights or "
                 "sampled_headings.\n",
                 key.c_str());
    return false;
  }
  return true;
}

}  // namespace

double NarrowestHorizontalWidth(const Superquadric& model, const Plane& table, int directions) {
  const Eigen::Vector3d n = table.normal();
  // An orthonormal basis (a, b) of the table's plane.
  const Eigen::Vector3d a = n.unitOrthogonal();
  const Eigen::Vector3d b = n.cross(a);
  double narrowest = std::numeric_limits<double>::infinity();
  // Headings over a half turn: width(u) = width(−u).
  for (int k = 0; k < directions; ++k) {
    const double angle = kPi * k / directions;
    const Eigen::Vector3d u = std::cos(angle) * a + std::sin(angle) * b;
    narrowest = std::min(narrowest, model.Support(u) + model.Support(-u));
  }
  return narrowest;
}

int RunCoverage(const CoverageArgs& args) {
  if (args.threads < 0 || args.repeats < 1) {
    std::fprintf(stderr, "sqgrasp-bench-plan: --threads must be >= 0 and --repeats >= 1.\n");
    return 2;
  }
  std::vector<std::string> files;
  try {
    files = SceneFiles(args.dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sqgrasp-bench-plan: --coverage '%s' is not a readable directory (%s).\n",
                 args.dir.c_str(), e.what());
    return 2;
  }
  if (files.empty()) {
    std::fprintf(stderr, "sqgrasp-bench-plan: --coverage '%s' holds no .pcd or .ply scene.\n",
                 args.dir.c_str());
    return 2;
  }
  PlannerOptions options;
  options.scene.num_threads = args.threads;
  Json set = Json::object();
  for (const auto& [key, value] : args.set) {
    if (!SetOption(key, value, &options)) return 2;
    set[key] = value;
  }
  std::optional<Planner> planner;
  try {
    planner.emplace(options);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "sqgrasp-bench-plan: --set: %s\n", e.what());
    return 2;
  }

  Json scenes = Json::array();
  std::vector<double> plan_ms, grasp_ms;
  int skipped_total = 0;
  int objects_total = 0, hand_sized = 0, hand_sized_covered = 0;
  std::map<std::string, int> rejections_uncovered, last_stage_uncovered;
  for (const std::string& path : files) {
    PointCloud cloud;
    try {
      cloud = ReadPointCloud(path);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "sqgrasp-bench-plan: %s\n", e.what());
      return 2;
    }
    cloud.labels.clear();  // evaluation data; the planner never reads it anyway
    PlanResult plan;
    std::vector<double> times, grasp_times;
    for (int r = 0; r < args.repeats; ++r) {
      plan = planner->Plan(cloud);
      times.push_back(plan.total_ms);
      grasp_times.push_back(plan.grasps_ms);
    }
    const double scene_ms = Median(times);
    plan_ms.push_back(scene_ms);
    grasp_ms.push_back(Median(grasp_times));
    skipped_total += plan.NumSkipped();
    const std::optional<TableEstimate>& table = plan.scene.segmentation.table;
    Json objects = Json::array();
    for (std::size_t k = 0; k < plan.objects.size(); ++k) {
      const SceneObjectFit& fit = plan.scene.objects[k];
      const PlannedObject& planned = plan.objects[k];
      Json object;
      object["id"] = fit.label;
      object["num_points"] = fit.num_points;
      object["fitted"] = fit.fitted;
      bool is_hand_sized = false;
      if (fit.fitted && table) {
        const Superquadric& sq = fit.fit.superquadric;
        const Plane& plane = table->plane;
        const double width = NarrowestHorizontalWidth(sq, plane);
        const double bottom = plane.offset() - sq.Support(-plane.normal());
        const double top = plane.offset() + sq.Support(plane.normal());
        object["narrowest_width_m"] = width;
        object["bottom_above_table_m"] = bottom;
        object["top_above_table_m"] = top;
        is_hand_sized = width >= args.hand_sized.min_width_m &&
                        width <= args.hand_sized.max_width_m &&
                        fit.num_points >= args.hand_sized.min_points;
      }
      object["hand_sized"] = is_hand_sized;
      object["num_grasps"] = planned.num_grasps;
      object["num_hypotheses"] = planned.num_hypotheses;
      object["hypotheses_skipped"] = planned.num_skipped;
      if (planned.num_grasps == 0) {
        object["no_grasp_reason"] = planned.no_grasp_reason;
        Json rejected;
        for (const auto& [name, count] : Stages(planned.rejected)) rejected[name] = count;
        object["rejected"] = rejected;
        object["last_stage"] = LastStage(planned.rejected);
      }
      ++objects_total;
      if (is_hand_sized) {
        ++hand_sized;
        if (planned.num_grasps > 0) {
          ++hand_sized_covered;
        } else {
          for (const auto& [name, count] : Stages(planned.rejected)) {
            rejections_uncovered[name] += count;
          }
          ++last_stage_uncovered[LastStage(planned.rejected)];
        }
      }
      objects.push_back(object);
    }
    scenes.push_back({{"scene", std::filesystem::path(path).filename().string()},
                      {"points", cloud.points.size()},
                      {"table", table.has_value()},
                      {"plan_ms", scene_ms},
                      {"grasp_stage_ms", grasp_ms.back()},
                      {"objects", objects}});
    std::fprintf(stderr, "%s: %zu objects, %.1f ms\n",
                 std::filesystem::path(path).filename().string().c_str(), plan.objects.size(),
                 scene_ms);
  }
  Json doc;
  doc["benchmark"] = "coverage";
  doc["dir"] = args.dir;
  doc["threads"] = args.threads;
  doc["repeats"] = args.repeats;
  doc["hand_sized_definition"] = {{"min_narrowest_width_m", args.hand_sized.min_width_m},
                                  {"max_narrowest_width_m", args.hand_sized.max_width_m},
                                  {"min_points", args.hand_sized.min_points}};
  doc["scenes"] = scenes.size();
  doc["objects"] = objects_total;
  doc["hand_sized"] = hand_sized;
  doc["hand_sized_with_grasp"] = hand_sized_covered;
  doc["coverage"] = hand_sized > 0 ? static_cast<double>(hand_sized_covered) / hand_sized : 0.0;
  doc["uncovered_rejections"] = rejections_uncovered;
  doc["uncovered_last_stage"] = last_stage_uncovered;
  doc["plan_ms"] = {{"median", Median(plan_ms)},
                    {"p90", Quantile(plan_ms, 0.9)},
                    {"max", *std::max_element(plan_ms.begin(), plan_ms.end())}};
  doc["grasp_stage_ms"] = {{"median", Median(grasp_ms)},
                           {"p90", Quantile(grasp_ms, 0.9)},
                           {"max", *std::max_element(grasp_ms.begin(), grasp_ms.end())}};
  doc["hypotheses_skipped"] = skipped_total;
  doc["set"] = set;
  doc["per_scene"] = scenes;
  const std::string text = doc.dump(2) + "\n";
  if (args.output.empty()) {
    std::cout << text;
  } else {
    try {
      WriteFileAtomically("sqgrasp-bench-plan", args.output, text);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 2;
    }
  }
  std::fprintf(stderr,
               "coverage: %d of %d hand-sized objects have a grasp (%.1f %%); plan time median "
               "%.1f ms, p90 %.1f ms, max %.1f ms over %zu scenes\n",
               hand_sized_covered, hand_sized, 100.0 * doc["coverage"].get<double>(),
               Median(plan_ms), Quantile(plan_ms, 0.9),
               *std::max_element(plan_ms.begin(), plan_ms.end()), plan_ms.size());
  return 0;
}

}  // namespace sqgrasp::bench
