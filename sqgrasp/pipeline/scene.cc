#include "sqgrasp/pipeline/scene.h"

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
}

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

  auto fit_one = [&](size_t k) {
    const SceneObject& object = objects[k];
    SceneObjectFit& out = result.objects[k];
    out.label = kFirstObjectLabel + static_cast<std::uint32_t>(k);
    out.num_points = static_cast<int>(object.point_indices.size());
    // Cell centroids: an even density and at most max_fit_points (1,500, the
    // size the fitter is tuned for); tiny objects keep all their points.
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
    try {
      out.fit = FitSuperquadric(fit_points, fit_options);
      out.fitted = out.fit.summary.termination != FitTermination::kFailed;
      if (!out.fitted) out.error = out.fit.summary.message;
    } catch (const std::exception& e) {  // one bad object must not lose the others
      out.error = e.what();
    }
  };
  ParallelForEach(objects.size(), options.num_threads, fit_one);
  const Stopwatch::Clock::time_point fitted = Stopwatch::Clock::now();
  result.perception_ms = Stopwatch::MillisecondsBetween(stopwatch.start(), segmented);
  result.fitting_ms = Stopwatch::MillisecondsBetween(segmented, fitted);
  result.total_ms = Stopwatch::MillisecondsBetween(stopwatch.start(), fitted);
  return result;
}

}  // namespace sqgrasp
