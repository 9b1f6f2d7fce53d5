#include "sqgrasp/pipeline/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "sqgrasp/common/disjoint_sets.h"
#include "sqgrasp/common/option_checks.h"
#include "sqgrasp/common/parallel.h"
#include "sqgrasp/common/stopwatch.h"
#include "sqgrasp/geometry/neighbour_grid.h"

namespace sqgrasp {
void SceneOptions::Validate() const {
  segmentation.Validate();
  try {
    fit.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("SceneOptions: fit: ") + e.what());
  }
  CheckOption(num_threads >= 0, "SceneOptions", "num_threads", num_threads,
              "it must be >= 0 (0: all cores)");
  CheckOption(max_fit_points >= 10, "SceneOptions", "max_fit_points", max_fit_points,
              "it must be >= 10");
  CheckOption(min_cells_for_fit >= 0, "SceneOptions", "min_cells_for_fit", min_cells_for_fit,
              "it must be >= 0");
  CheckOption(split_min_rms_m > 0.0 && std::isfinite(split_min_rms_m), "SceneOptions",
              "split_min_rms_m", split_min_rms_m, "it must be positive and finite");
  CheckOption(split_max_rms_ratio > 0.0 && split_max_rms_ratio < 1.0, "SceneOptions",
              "split_max_rms_ratio", split_max_rms_ratio, "it must be in (0, 1)");
  CheckOption(merge_min_explained > 0.0 && merge_min_explained <= 1.0, "SceneOptions",
              "merge_min_explained", merge_min_explained, "it must be in (0, 1]");
  CheckOption(split_min_part_points >= 10, "SceneOptions", "split_min_part_points",
              split_min_part_points, "it must be >= 10 (a fit needs 10 points)");
}

namespace {

// The points an object is fitted on: its cell centroids (an even density),
// at most max_fit_points of them at an even stride (1,500, the size the
// fitter is tuned for); tiny objects keep all their input points.
std::vector<Eigen::Vector3d> FitPointsOf(const SceneObject& object,
                                         Span<const Eigen::Vector3d> points,
                                         const SceneOptions& options) {
  std::vector<Eigen::Vector3d> fit_points;
  const int num_cells = static_cast<int>(object.cell_points.size());
  if (num_cells > options.max_fit_points) {
    fit_points.reserve(options.max_fit_points);
    const double stride = static_cast<double>(num_cells) / options.max_fit_points;
    for (int j = 0; j < options.max_fit_points; ++j) {
      fit_points.push_back(object.cell_points[static_cast<size_t>(j * stride)]);
    }
  } else if (num_cells >= options.min_cells_for_fit) {
    fit_points = object.cell_points;
  } else {
    fit_points.reserve(object.point_indices.size());
    for (int i : object.point_indices) fit_points.push_back(points[i]);
  }
  return fit_points;
}

double RmsRadial(const Superquadric& model, const std::vector<Eigen::Vector3d>& points) {
  double sum = 0.0;
  for (const Eigen::Vector3d& p : points) {
    const double d = model.RadialDistance(p);
    sum += d * d;
  }
  return std::sqrt(sum / static_cast<double>(std::max<size_t>(points.size(), 1)));
}

// A usable fit of `points`, or nullopt (too few or degenerate points, or no
// valid solve).
std::optional<FitResult> TryFit(const std::vector<Eigen::Vector3d>& points,
                                const FitOptions& options) {
  try {
    FitResult fit = FitSuperquadric(points, options);
    if (fit.summary.termination == FitTermination::kFailed) return std::nullopt;
    return fit;
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

// Two models for one segment's fit points (SceneOptions::model_split).
struct SplitModels {
  FitResult first, second;
};

// 2-means in space (seeded by the point farthest from the centroid and the
// point farthest from that: deterministic), then three rounds of fitting a
// model to each part and giving every point to the nearer model (radial
// distance). Accepted when the two models' RMS is below split_max_rms_ratio
// of `rms_one` and both parts keep split_min_part_points.
std::optional<SplitModels> TrySplit(const std::vector<Eigen::Vector3d>& points, double rms_one,
                                    const FitOptions& fit_options, const SceneOptions& options) {
  const size_t n = points.size();
  const size_t min_part = static_cast<size_t>(options.split_min_part_points);
  if (n < 2 * min_part) return std::nullopt;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) centroid += p;
  centroid /= static_cast<double>(n);
  auto farthest_from = [&](const Eigen::Vector3d& q) {
    size_t best = 0;
    for (size_t i = 1; i < n; ++i) {
      if ((points[i] - q).squaredNorm() > (points[best] - q).squaredNorm()) best = i;
    }
    return points[best];
  };
  Eigen::Vector3d c0 = farthest_from(centroid);
  Eigen::Vector3d c1 = farthest_from(c0);
  std::vector<char> second(n, 0);
  for (int iteration = 0; iteration < 10; ++iteration) {
    Eigen::Vector3d sum0 = Eigen::Vector3d::Zero(), sum1 = Eigen::Vector3d::Zero();
    size_t n1 = 0;
    for (size_t i = 0; i < n; ++i) {
      second[i] = (points[i] - c1).squaredNorm() < (points[i] - c0).squaredNorm();
      (second[i] ? sum1 : sum0) += points[i];
      n1 += second[i];
    }
    if (n1 == 0 || n1 == n) return std::nullopt;
    c0 = sum0 / static_cast<double>(n - n1);
    c1 = sum1 / static_cast<double>(n1);
  }
  auto fit_parts = [&]() -> std::optional<SplitModels> {
    std::vector<Eigen::Vector3d> part0, part1;
    for (size_t i = 0; i < n; ++i) (second[i] ? part1 : part0).push_back(points[i]);
    if (part0.size() < min_part || part1.size() < min_part) return std::nullopt;
    std::optional<FitResult> a = TryFit(part0, fit_options);
    std::optional<FitResult> b = a ? TryFit(part1, fit_options) : std::nullopt;
    if (!b) return std::nullopt;
    return SplitModels{std::move(*a), std::move(*b)};
  };
  double sum_sq = 0.0;
  for (int round = 0; round < 3; ++round) {
    std::optional<SplitModels> models = fit_parts();
    if (!models) return std::nullopt;
    sum_sq = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const double d0 = models->first.superquadric.RadialDistance(points[i]);
      const double d1 = models->second.superquadric.RadialDistance(points[i]);
      second[i] = d1 < d0;
      sum_sq += std::min(d0, d1) * std::min(d0, d1);
    }
  }
  const double rms_two = std::sqrt(sum_sq / static_cast<double>(n));
  if (!(rms_two < options.split_max_rms_ratio * rms_one)) return std::nullopt;
  return fit_parts();  // the models of the final parts
}

// Applies SceneOptions::model_split to a fitted scene: splits the segments
// it explains better as two. The second part of a split segment is appended;
// `fit_points_of` (the points each object was fitted on), `rms_of` (its
// model's RMS radial distance over them, infinite without a model) and
// `origin_of` (the segment each object came from) follow. Returns the number
// of segments split.
int SplitByModels(Span<const Eigen::Vector3d> points, const FitOptions& fit_options,
                  const SceneOptions& options, SceneResult* result,
                  std::vector<std::vector<Eigen::Vector3d>>* fit_points_of,
                  std::vector<double>* rms_of, std::vector<int>* origin_of) {
  std::vector<SceneObject>& objects = result->segmentation.objects;
  const size_t count = objects.size();
  std::vector<std::optional<SplitModels>> splits(count);
  ParallelForEach(count, options.num_threads, [&](size_t k) {
    if (!result->objects[k].fitted) return;
    const double rms_one = (*rms_of)[k];
    if (!(rms_one > options.split_min_rms_m)) return;
    splits[k] = TrySplit((*fit_points_of)[k], rms_one, fit_options, options);
  });
  int num_splits = 0;
  for (size_t k = 0; k < count; ++k) {
    if (!splits[k]) continue;
    const Superquadric& model_a = splits[k]->first.superquadric;
    const Superquadric& model_b = splits[k]->second.superquadric;
    auto nearer_b = [&](const Eigen::Vector3d& p) {
      return model_b.RadialDistance(p) < model_a.RadialDistance(p);
    };
    SceneObject a, b;
    for (const int i : objects[k].point_indices) {
      SceneObject& part = nearer_b(points[i]) ? b : a;
      part.point_indices.push_back(i);
      part.bounds.extend(points[i]);
    }
    if (a.point_indices.empty() || b.point_indices.empty()) continue;
    for (const Eigen::Vector3d& c : objects[k].cell_points) {
      (nearer_b(c) ? b : a).cell_points.push_back(c);
    }
    std::vector<Eigen::Vector3d> fit_a, fit_b;
    for (const Eigen::Vector3d& p : (*fit_points_of)[k]) (nearer_b(p) ? fit_b : fit_a).push_back(p);
    objects[k] = std::move(a);
    objects.push_back(std::move(b));
    (*rms_of)[k] = RmsRadial(splits[k]->first.superquadric, fit_a);
    rms_of->push_back(RmsRadial(splits[k]->second.superquadric, fit_b));
    (*fit_points_of)[k] = std::move(fit_a);
    fit_points_of->push_back(std::move(fit_b));
    origin_of->push_back((*origin_of)[k]);
    result->objects[k].fit = std::move(splits[k]->first);
    SceneObjectFit second_fit;
    second_fit.fitted = true;
    second_fit.fit = std::move(splits[k]->second);
    result->objects.push_back(std::move(second_fit));
    ++num_splits;
  }
  return num_splits;
}

// Whether `model`, which misses its own points by `model_rms` (RMS radial
// distance), explains at least `min_fraction` of `points`: a point is
// explained when it lies inside the model or outside by at most model_rms
// plus 3σ of the sensor's depth noise at its range.
bool ExplainsMost(const Superquadric& model, double model_rms,
                  const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& sensor_origin,
                  double noise_at_1m_m, double min_fraction) {
  const size_t n = points.size();
  // (The 1e-9 keeps a fraction typed as a decimal, 0.55 of 100, from
  // asking for one point more than it says.)
  const size_t needed =
      static_cast<size_t>(std::ceil(min_fraction * static_cast<double>(n) - 1e-9));
  size_t explained = 0;
  for (size_t i = 0; i < n; ++i) {
    const double range2 = (points[i] - sensor_origin).squaredNorm();
    explained += model.SignedRadialDistance(points[i]) < model_rms + 3.0 * noise_at_1m_m * range2;
    if (explained >= needed) return true;
    if (explained + (n - i - 1) < needed) return false;
  }
  return explained >= needed && n > 0;
}

// Applies SceneOptions::model_merge: joins neighbouring segments one model
// explains (see there); each merged object keeps the member model of lowest
// RMS over the union's fit points, and holds the members that model's
// segment explains, directly or through members it explains. Segments from
// one split are never rejoined. Returns the number of segments absorbed.
int MergeByModels(const Eigen::Vector3d& sensor_origin, const SceneOptions& options,
                  SceneResult* result,
                  const std::vector<std::vector<Eigen::Vector3d>>& fit_points_of,
                  const std::vector<double>& rms, const std::vector<int>& origin_of) {
  std::vector<SceneObject>& objects = result->segmentation.objects;
  const size_t count = objects.size();
  if (count < 2) return 0;
  const double adjacency = options.segmentation.adjacency_m;
  const double noise = options.segmentation.depth_noise_at_1m_m;
  std::vector<std::vector<int>> joins(count);
  ParallelForEach(count, options.num_threads, [&](size_t a) {
    if (!(rms[a] <= options.split_min_rms_m)) return;
    Eigen::AlignedBox3d reach = objects[a].bounds;
    reach.min().array() -= adjacency;
    reach.max().array() += adjacency;
    std::optional<NeighbourGrid> cells_of_a;
    for (size_t b = 0; b < count; ++b) {
      if (b == a || origin_of[b] == origin_of[a] || !reach.intersects(objects[b].bounds)) continue;
      if (!ExplainsMost(result->objects[a].fit.superquadric, rms[a], fit_points_of[b],
                        sensor_origin, noise, options.merge_min_explained)) {
        continue;
      }
      if (!cells_of_a) cells_of_a.emplace(objects[a].cell_points, adjacency);
      const std::vector<Eigen::Vector3d>& cells_of_b = objects[b].cell_points;
      if (std::any_of(cells_of_b.begin(), cells_of_b.end(), [&](const Eigen::Vector3d& c) {
            return cells_of_a->AnyWithin(c, adjacency);
          })) {
        joins[a].push_back(static_cast<int>(b));
      }
    }
  });
  DisjointSets sets(static_cast<int>(count));
  for (size_t a = 0; a < count; ++a) {
    for (const int b : joins[a]) sets.Join(static_cast<int>(a), b);
  }
  std::vector<std::vector<size_t>> members(count);
  for (size_t k = 0; k < count; ++k)
    members[static_cast<size_t>(sets.Find(static_cast<int>(k)))].push_back(k);
  int num_merges = 0;
  std::vector<SceneObject> merged_objects;
  std::vector<SceneObjectFit> merged_fits;
  auto keep_alone = [&](size_t k) {
    merged_objects.push_back(std::move(objects[k]));
    merged_fits.push_back(std::move(result->objects[k]));
  };
  for (size_t root = 0; root < count; ++root) {
    const std::vector<size_t>& group = members[root];
    if (group.size() < 2) {
      if (!group.empty()) keep_alone(group.front());
      continue;
    }
    // The merged object: the members reached from one member along
    // "explains" (A explains B, B explains C: the inside of a cup in
    // pieces), never two parts of one split. Two objects that both explain a
    // small segment between them do not reach each other and stay apart.
    auto reach_from = [&](size_t start) {
      std::vector<size_t> reached = {start};
      for (size_t head = 0; head < reached.size(); ++head) {
        for (const int b : joins[reached[head]]) {
          const size_t k = static_cast<size_t>(b);
          if (std::any_of(reached.begin(), reached.end(),
                          [&](size_t m) { return m == k || origin_of[m] == origin_of[k]; })) {
            continue;
          }
          reached.push_back(k);
        }
      }
      return reached;
    };
    // The start that reaches most members, then the one whose model misses
    // the reached members' fit points least; its model is the object's.
    size_t best = group.front();
    std::vector<size_t> kept;
    double best_rms = std::numeric_limits<double>::infinity();
    for (const size_t k : group) {
      if (joins[k].empty()) continue;  // explains nothing
      std::vector<size_t> reached = reach_from(k);
      if (reached.size() < kept.size()) continue;
      std::vector<Eigen::Vector3d> reached_points;
      for (const size_t m : reached) {
        reached_points.insert(reached_points.end(), fit_points_of[m].begin(),
                              fit_points_of[m].end());
      }
      const double reached_rms = RmsRadial(result->objects[k].fit.superquadric, reached_points);
      if (reached.size() > kept.size() || reached_rms < best_rms) {
        best = k;
        best_rms = reached_rms;
        kept = std::move(reached);
      }
    }
    std::vector<char> taken(count, 0);
    for (const size_t k : kept) taken[k] = 1;
    for (const size_t k : group) {
      if (!taken[k]) keep_alone(k);
    }
    if (kept.size() == 1) {
      keep_alone(best);
      continue;
    }
    SceneObject merged;
    for (const size_t k : kept) {
      merged.point_indices.insert(merged.point_indices.end(), objects[k].point_indices.begin(),
                                  objects[k].point_indices.end());
      merged.cell_points.insert(merged.cell_points.end(), objects[k].cell_points.begin(),
                                objects[k].cell_points.end());
      merged.bounds.extend(objects[k].bounds);
    }
    std::sort(merged.point_indices.begin(), merged.point_indices.end());
    merged_objects.push_back(std::move(merged));
    merged_fits.push_back(std::move(result->objects[best]));
    num_merges += static_cast<int>(kept.size()) - 1;
  }
  objects = std::move(merged_objects);
  result->objects = std::move(merged_fits);
  return num_merges;
}

// Restores SegmentScene's order (decreasing point count) after a split or a
// merge, then the labels and point counts.
void SortAndRelabel(SceneResult* result) {
  std::vector<SceneObject>& objects = result->segmentation.objects;
  std::vector<size_t> order(objects.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) {
    return objects[x].point_indices.size() > objects[y].point_indices.size();
  });
  std::vector<SceneObject> sorted_objects;
  std::vector<SceneObjectFit> sorted_fits;
  for (const size_t k : order) {
    sorted_objects.push_back(std::move(objects[k]));
    sorted_fits.push_back(std::move(result->objects[k]));
  }
  objects = std::move(sorted_objects);
  result->objects = std::move(sorted_fits);
  for (size_t k = 0; k < objects.size(); ++k) {
    const std::uint32_t label = kFirstObjectLabel + static_cast<std::uint32_t>(k);
    result->objects[k].label = label;
    result->objects[k].num_points = static_cast<int>(objects[k].point_indices.size());
    for (const int i : objects[k].point_indices) result->segmentation.labels[i] = label;
  }
}

}  // namespace

SceneResult FitScene(const std::vector<Eigen::Vector3d>& points,
                     const Eigen::Vector3d& sensor_origin, const SceneOptions& options) {
  return FitScene(CloudView(points, sensor_origin), options);
}

SceneResult FitScene(const CloudView& cloud, const SceneOptions& options) {
  options.Validate();
  const Stopwatch stopwatch;
  const Span<const Eigen::Vector3d> points = cloud.points;
  const Eigen::Vector3d& sensor_origin = cloud.sensor_origin;
  SceneResult result;
  result.segmentation = SegmentScene(cloud, options.segmentation);
  const Stopwatch::Clock::time_point segmented = Stopwatch::Clock::now();

  const std::vector<SceneObject>& objects = result.segmentation.objects;
  result.objects.resize(objects.size());
  FitOptions fit_options = options.fit;
  fit_options.sensor_origin = sensor_origin;
  if (result.segmentation.table) fit_options.table = result.segmentation.table->plane;

  // Kept for the model-based split and merge, which test the models on them.
  std::vector<std::vector<Eigen::Vector3d>> fit_points_of(objects.size());
  std::vector<double> rms_of(objects.size(), std::numeric_limits<double>::infinity());
  auto fit_one = [&](size_t k) {
    const SceneObject& object = objects[k];
    SceneObjectFit& out = result.objects[k];
    out.label = kFirstObjectLabel + static_cast<std::uint32_t>(k);
    out.num_points = static_cast<int>(object.point_indices.size());
    fit_points_of[k] = FitPointsOf(object, points, options);
    const std::vector<Eigen::Vector3d>& fit_points = fit_points_of[k];
    try {
      out.fit = FitSuperquadric(fit_points, fit_options);
      out.fitted = out.fit.summary.termination != FitTermination::kFailed;
      if (!out.fitted) out.error = out.fit.summary.message;
      if (out.fitted && (options.model_split || options.model_merge)) {
        rms_of[k] = RmsRadial(out.fit.superquadric, fit_points);
      }
    } catch (const std::exception& e) {  // one bad object must not lose the others
      out.error = e.what();
    }
  };
  ParallelForEach(objects.size(), options.num_threads, fit_one);
  std::vector<int> origin_of(objects.size());
  std::iota(origin_of.begin(), origin_of.end(), 0);
  if (options.model_split) {
    result.num_splits =
        SplitByModels(points, fit_options, options, &result, &fit_points_of, &rms_of, &origin_of);
  }
  if (options.model_merge) {
    result.num_merges =
        MergeByModels(sensor_origin, options, &result, fit_points_of, rms_of, origin_of);
  }
  if (result.num_splits > 0 || result.num_merges > 0) SortAndRelabel(&result);
  const Stopwatch::Clock::time_point fitted = Stopwatch::Clock::now();
  result.perception_ms = Stopwatch::MillisecondsBetween(stopwatch.start(), segmented);
  result.fitting_ms = Stopwatch::MillisecondsBetween(segmented, fitted);
  result.total_ms = Stopwatch::MillisecondsBetween(stopwatch.start(), fitted);
  return result;
}

}  // namespace sqgrasp
