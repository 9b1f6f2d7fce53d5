#include "sqgrasp/pipeline/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "sqgrasp/common/format.h"
#include "sqgrasp/common/option_checks.h"
#include "sqgrasp/common/parallel.h"
#include "sqgrasp/common/stopwatch.h"
#include "sqgrasp/pipeline/internal/silhouette.h"

namespace sqgrasp {
namespace {

// Obstacle points: one centroid per occupied voxel of every non-table input
// point above the table and near the objects.
std::vector<Eigen::Vector3d> ObstaclePoints(Span<const Eigen::Vector3d> points,
                                            const Segmentation& segmentation,
                                            const PlannerOptions& options) {
  std::vector<Eigen::Vector3d> obstacles;
  if (!segmentation.table || segmentation.objects.empty()) return obstacles;
  Eigen::AlignedBox3d roi;
  for (const SceneObject& object : segmentation.objects) roi.extend(object.bounds);
  roi.min().array() -= options.obstacle_margin_m;
  roi.max().array() += options.obstacle_margin_m;
  const Plane& table = segmentation.table->plane;
  const double inv = 1.0 / options.obstacle_voxel_m;
  struct Sum {
    Eigen::Vector3d total = Eigen::Vector3d::Zero();
    int count = 0;
  };
  std::unordered_map<std::uint64_t, Sum> cells;
  cells.reserve(16384);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (segmentation.labels[i] == kTableLabel) continue;
    const Eigen::Vector3d& p = points[i];
    if (!roi.contains(p) || table.SignedDistance(p) <= options.obstacle_min_height_m) continue;
    // 21 bits per axis: 20 km at 1 cm, far beyond any crop.
    const Eigen::Array3d q = ((p - roi.min()) * inv).array().floor();
    const std::uint64_t key = (static_cast<std::uint64_t>(q.x()) << 42) |
                              (static_cast<std::uint64_t>(q.y()) << 21) |
                              static_cast<std::uint64_t>(q.z());
    Sum& sum = cells[key];
    sum.total += p;
    ++sum.count;
  }
  obstacles.reserve(cells.size());
  for (const auto& [key, sum] : cells) {
    if (sum.count >= options.obstacle_min_points_per_cell)
      obstacles.push_back(sum.total / sum.count);
  }
  // Hash order is not deterministic across library versions; sort.
  std::sort(obstacles.begin(), obstacles.end(),
            [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
              return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
            });
  return obstacles;
}

// The grasps of scene object k, whose model is `model` in the world: none
// when the model's centre lies outside the object's silhouette (the fit does
// not describe it), else the best top_per_object of PlanObjectGrasps().
void PlanOneObject(const CollisionWorld& world, int model, const SceneObject& segment,
                   const Eigen::Vector3d& sensor_origin, const PlannerOptions& options,
                   const GraspOptions& grasp_options, int k, PlannedObject* out) {
  if (options.max_centre_outside_silhouette_m >= 0.0) {
    const double outside = internal::CentreOutsideSilhouette(
        segment.cell_points, world.objects()[model].center_W(), sensor_origin);
    if (outside > options.max_centre_outside_silhouette_m) {
      out->no_grasp_reason =
          "the model's centre lies " + FormatNumber(outside) +
          " m outside the object's silhouette (more than max_centre_outside_silhouette_m " +
          FormatNumber(options.max_centre_outside_silhouette_m) +
          "): the fit does not describe the object (e.g. the concave inside of a cup), so it "
          "is not grasped";
      return;
    }
  }
  ObjectGrasps grasps = PlanObjectGrasps(world, model, options.gripper, grasp_options);
  out->num_grasps = static_cast<int>(grasps.grasps.size());
  out->num_hypotheses = grasps.num_hypotheses;
  out->num_skipped = grasps.num_skipped;
  out->rejected = grasps.rejected;
  out->no_grasp_reason = grasps.no_grasp_reason;
  if (options.top_per_object > 0 &&
      grasps.grasps.size() > static_cast<std::size_t>(options.top_per_object)) {
    grasps.grasps.resize(options.top_per_object);
  }
  for (Grasp& grasp : grasps.grasps) grasp.object_index = k;
  out->grasps = std::move(grasps.grasps);
}

// Every kept grasp in one ranking, best first (ties in object order), and
// the object to pick first: the best grasp's.
void RankGrasps(PlanResult* result) {
  for (std::size_t k = 0; k < result->objects.size(); ++k) {
    for (std::size_t g = 0; g < result->objects[k].grasps.size(); ++g) {
      result->ranking.push_back({static_cast<int>(k), static_cast<int>(g)});
    }
  }
  std::stable_sort(result->ranking.begin(), result->ranking.end(),
                   [&](const RankedGrasp& l, const RankedGrasp& r) {
                     return result->objects[l.object].grasps[l.grasp].score >
                            result->objects[r.object].grasps[r.grasp].score;
                   });
  if (!result->ranking.empty()) result->pick_first = result->ranking.front().object;
}

}  // namespace

void PlannerOptions::Validate() const {
  scene.Validate();
  gripper.Validate();
  grasp.Validate();
  CheckGripperReach(gripper, grasp);
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    CheckOption(false, "PlannerOptions", field, value, rule);
  };
  if (top_per_object < 0) fail("top_per_object", top_per_object, "it must be >= 0 (0: all)");
  if (!(obstacle_voxel_m >= 1e-3 && obstacle_voxel_m <= 0.05)) {
    fail("obstacle_voxel_m", obstacle_voxel_m, "it must be in [0.001, 0.05] m");
  }
  if (!(obstacle_margin_m >= 0.0 && obstacle_margin_m <= 5.0)) {
    fail("obstacle_margin_m", obstacle_margin_m, "it must be in [0, 5] m");
  }
  if (!(obstacle_min_height_m >= 0.0 && obstacle_min_height_m <= 0.1)) {
    fail("obstacle_min_height_m", obstacle_min_height_m, "it must be in [0, 0.1] m");
  }
  if (!std::isfinite(max_centre_outside_silhouette_m)) {
    fail("max_centre_outside_silhouette_m", max_centre_outside_silhouette_m,
         "it must be finite (negative: no check)");
  }
  if (!(grasp_budget_ms >= 0.0 && grasp_budget_ms <= 1e6)) {
    fail("grasp_budget_ms", grasp_budget_ms, "it must be in [0, 1e6] ms (0: no budget)");
  }
  if (obstacle_min_points_per_cell < 1) {
    fail("obstacle_min_points_per_cell", obstacle_min_points_per_cell, "it must be >= 1");
  }
}

namespace internal {

double CentreOutsideSilhouette(const std::vector<Eigen::Vector3d>& points,
                               const Eigen::Vector3d& centre, const Eigen::Vector3d& sensor) {
  if (points.empty()) return 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  const double distance = (mean - sensor).norm();
  if (!(distance > 1e-9)) return 0.0;
  // Gnomonic projection onto the plane one unit along the mean direction.
  const Eigen::Vector3d r = (mean - sensor) / distance;
  const Eigen::Vector3d e1 = r.unitOrthogonal(), e2 = r.cross(e1);
  const auto project = [&](const Eigen::Vector3d& p, Eigen::Vector2d* q) {
    const Eigen::Vector3d d = p - sensor;
    const double along = d.dot(r);
    if (!(along > 1e-9)) return false;
    *q = Eigen::Vector2d(d.dot(e1), d.dot(e2)) / along;
    return true;
  };
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo, q;
  for (const Eigen::Vector3d& p : points) {
    if (!project(p, &q)) continue;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  if (!(lo.x() <= hi.x())) return 0.0;
  // A centre behind the sensor is as far outside as can be measured.
  if (!project(centre, &q)) return std::numeric_limits<double>::infinity();
  const Eigen::Vector2d outside = (lo - q).cwiseMax(q - hi).cwiseMax(0.0);
  return outside.maxCoeff() * distance;
}

}  // namespace internal

Planner::Planner(PlannerOptions options) : options_(std::move(options)) { options_.Validate(); }

PlanResult Planner::Plan(const std::vector<Eigen::Vector3d>& points,
                         const Eigen::Vector3d& sensor_origin) const {
  return Plan(CloudView(points, sensor_origin));
}

PlanResult Planner::Plan(const CloudView& cloud) const {
  const Span<const Eigen::Vector3d> points = cloud.points;
  const Eigen::Vector3d& sensor_origin = cloud.sensor_origin;
  const Stopwatch stopwatch;
  PlanResult result;
  result.scene = FitScene(cloud, options_.scene);
  const Stopwatch::Clock::time_point fitted = Stopwatch::Clock::now();
  const std::vector<SceneObjectFit>& fits = result.scene.objects;
  result.objects.resize(fits.size());
  std::vector<Superquadric> models;
  std::vector<int> model_of(fits.size(), -1);
  for (std::size_t k = 0; k < fits.size(); ++k) {
    result.objects[k].scene_index = static_cast<int>(k);
    if (fits[k].fitted) {
      model_of[k] = static_cast<int>(models.size());
      models.push_back(fits[k].fit.superquadric);
    } else {
      result.objects[k].no_grasp_reason = "no superquadric: " + fits[k].error;
    }
  }
  if (result.scene.segmentation.table && !models.empty()) {
    // Samples closer than the thinnest body, so that no body crosses a
    // model's surface between them.
    const GripperSpec& g = options_.gripper;
    const double thinnest =
        std::min({g.finger_width_m, g.finger_thickness_m, g.palm_size_m.minCoeff()});
    CollisionWorldOptions world_options;
    world_options.exact_models = options_.grasp.exact_collision;
    world_options.model_sample_spacing_m =
        std::max(1e-3, std::min(options_.grasp.model_sample_spacing_m, 0.4 * thinnest));
    world_options.num_threads = options_.scene.num_threads;
    world_options.view_points_W = points;
    world_options.free_space_margin_m = options_.grasp.free_space_margin_m;
    const CollisionWorld world(models, result.scene.segmentation.table->plane,
                               ObstaclePoints(points, result.scene.segmentation, options_),
                               sensor_origin, world_options);
    GraspOptions grasp_options = options_.grasp;
    if (options_.grasp_budget_ms > 0.0) {
      grasp_options.deadline =
          fitted + std::chrono::duration_cast<Stopwatch::Clock::duration>(
                       std::chrono::duration<double, std::milli>(options_.grasp_budget_ms));
    }
    auto plan_one = [&](std::size_t k) {
      if (model_of[k] < 0) return;
      PlanOneObject(world, model_of[k], result.scene.segmentation.objects[k], sensor_origin,
                    options_, grasp_options, static_cast<int>(k), &result.objects[k]);
    };
    ParallelForEach(fits.size(), options_.scene.num_threads, plan_one);
  }
  RankGrasps(&result);
  const Stopwatch::Clock::time_point done = Stopwatch::Clock::now();
  result.grasps_ms = Stopwatch::MillisecondsBetween(fitted, done);
  result.total_ms = Stopwatch::MillisecondsBetween(stopwatch.start(), done);
  return result;
}

NextPick Planner::PlanNext(const std::vector<Eigen::Vector3d>& points,
                           const Eigen::Vector3d& sensor_origin) const {
  return PlanNext(CloudView(points, sensor_origin));
}

NextPick Planner::PlanNext(const CloudView& cloud) const {
  NextPick next;
  next.plan = Plan(cloud);
  if (!next.plan.scene.segmentation.table) {
    next.reason = "no table found: " + next.plan.scene.segmentation.message;
  } else if (next.plan.objects.empty()) {
    next.reason = "the table is clear: no object was found on it";
  } else if (!next.plan.pick_first) {
    next.reason = "no object on the table has an admissible grasp (" +
                  std::to_string(next.plan.objects.size()) + " objects; see each one's reason)";
  } else {
    next.found = true;
    next.object = *next.plan.pick_first;
    next.label = next.plan.scene.objects[next.object].label;
    next.grasp = next.plan.objects[next.object].grasps.front();
  }
  return next;
}

}  // namespace sqgrasp
