#include "sqgrasp/pipeline/scene.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "sqgrasp/common/option_checks.h"
#include "sqgrasp/common/parallel.h"
#include "sqgrasp/common/stopwatch.h"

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
// it explains better as two (`fit_points_of[k]`: the points object k was
// fitted on), then restores the order by decreasing point
// count and the labels. Returns the number of segments split.
int SplitByModels(Span<const Eigen::Vector3d> points,
                  const std::vector<std::vector<Eigen::Vector3d>>& fit_points_of,
                  const FitOptions& fit_options, const SceneOptions& options, SceneResult* result) {
  std::vector<SceneObject>& objects = result->segmentation.objects;
  const size_t count = objects.size();
  std::vector<std::optional<SplitModels>> splits(count);
  ParallelForEach(count, options.num_threads, [&](size_t k) {
    if (!result->objects[k].fitted) return;
    const std::vector<Eigen::Vector3d>& fit_points = fit_points_of[k];
    const double rms_one = RmsRadial(result->objects[k].fit.superquadric, fit_points);
    if (!(rms_one > options.split_min_rms_m)) return;
    splits[k] = TrySplit(fit_points, rms_one, fit_options, options);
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
    for (const Eigen::Vector3d& c : objects[k].cell_points) {
      (nearer_b(c) ? b : a).cell_points.push_back(c);
    }
    if (a.point_indices.empty() || b.point_indices.empty()) continue;
    objects[k] = std::move(a);
    objects.push_back(std::move(b));
    result->objects[k].fit = std::move(splits[k]->first);
    SceneObjectFit second_fit;
    second_fit.fitted = true;
    second_fit.fit = std::move(splits[k]->second);
    result->objects.push_back(std::move(second_fit));
    ++num_splits;
  }
  if (num_splits == 0) return 0;
  // Decreasing point count, as SegmentScene orders them; then the labels.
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
  return num_splits;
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

  // Kept for the model-based split, which tests each model on them.
  std::vector<std::vector<Eigen::Vector3d>> fit_points_of(objects.size());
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
    } catch (const std::exception& e) {  // one bad object must not lose the others
      out.error = e.what();
    }
  };
  ParallelForEach(objects.size(), options.num_threads, fit_one);
  if (options.model_split) {
    result.num_splits = SplitByModels(points, fit_points_of, fit_options, options, &result);
  }
  const Stopwatch::Clock::time_point fitted = Stopwatch::Clock::now();
  result.perception_ms = Stopwatch::MillisecondsBetween(stopwatch.start(), segmented);
  result.fitting_ms = Stopwatch::MillisecondsBetween(segmented, fitted);
  result.total_ms = Stopwatch::MillisecondsBetween(stopwatch.start(), fitted);
  return result;
}

}  // namespace sqgrasp
