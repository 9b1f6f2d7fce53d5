#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sqgrasp/fitting/fit.h"
#include "sqgrasp/perception/segmentation.h"

namespace sqgrasp {

/// Options of the scene pipeline: segmentation, then one fit per object.
struct SceneOptions {
  SegmentationOptions segmentation;
  /// Used for every object; `table` and `sensor_origin` are filled in from
  /// the detected table and the sensor origin.
  FitOptions fit;
  /// Objects are fitted in parallel on this many threads (0: all cores).
  int num_threads = 0;
  /// Objects with fewer voxel-grid cells than this are fitted on their
  /// full-resolution points instead of the cell centroids.
  int min_cells_for_fit = 50;
  /// Larger objects are fitted on this many of their cell centroids (an even
  /// stride through them): the fitter's accuracy is measured at about 1,500
  /// points, and its refinement costs about 2 µs per point.
  int max_fit_points = 1500;

  /// Model-based split (issue 14; recover-and-select in the spirit of
  /// Leonardis et al. 1997): a segment whose superquadric misses its points
  /// by more than split_min_rms_m (RMS radial distance) is tried as two: a
  /// 2-means cut of its points, then three rounds of fitting a model to each
  /// part and giving every point to the model nearer to it. The segment is
  /// split when the two models' RMS is below split_max_rms_ratio of the one
  /// model's and each part keeps at least split_min_part_points fit points.
  /// docs/perception.md, "Model-based split", gives the measurements.
  bool model_split = true;
  /// A single object's superquadric misses its points by a few millimetres
  /// (the sensor's noise plus the shape's departure from a superquadric);
  /// two objects under one model miss by centimetres.
  double split_min_rms_m = 0.01;
  double split_max_rms_ratio = 0.5;
  int split_min_part_points = 20;

  /// Model-based merge (the other half of recover-and-select): segment B
  /// joins a neighbouring segment A (cells within segmentation.adjacency_m)
  /// when A's superquadric, itself within split_min_rms_m of A's points,
  /// explains at least merge_min_explained of B's fit points — each inside
  /// the model, or outside it by at most A's RMS plus 3σ of the depth noise
  /// at the point's range (segmentation.depth_noise_at_1m_m · r²). Solid
  /// objects do not interpenetrate, so a segment lying on or inside another's
  /// model is that object's own surface: the inside of a cup or bowl, which
  /// the concavity cue cuts off at its seams. The merged object keeps the
  /// member model of lowest RMS over the union and the members its segment
  /// explains, directly or through a chain of explained members (two objects
  /// that both explain a strip between them stay apart); the two parts of
  /// one split are never in one object. docs/perception.md, "Model-based merge", gives the
  /// measurements.
  bool model_merge = true;
  /// A majority: most of B must be A's surface or inside it.
  double merge_min_explained = 0.5;

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// One segmented object and its superquadric.
struct SceneObjectFit {
  /// Its label in Segmentation::labels (2, 3, ...).
  std::uint32_t label = 0;
  /// Input points of the object (full resolution).
  int num_points = 0;
  /// Whether `fit` holds a model; when false `error` says why (a degenerate,
  /// collinear object, or a fit that ended in FitTermination::kFailed, whose
  /// summary is then in `fit`) and the object has no model.
  bool fitted = false;
  FitResult fit{Superquadric(Eigen::Vector3d::Constant(0.01), 1.0, 1.0), {}};
  std::string error;
};

struct SceneResult {
  Segmentation segmentation;
  /// One per segmented object, in the segmentation's order.
  std::vector<SceneObjectFit> objects;
  /// Segments the model-based split cut in two (each adds one object).
  int num_splits = 0;
  /// Segments the model-based merge joined to another (each removes one).
  int num_merges = 0;
  /// Wall times, milliseconds: segmentation, all fits (parallel, the
  /// model-based split and merge included), both.
  double perception_ms = 0.0;
  double fitting_ms = 0.0;
  double total_ms = 0.0;
};

/// Segments the scene and fits every object with the detected table as the
/// support plane (table-aligned pose, rest-on-table constraint, mirroring),
/// the objects in parallel. A scene without a table gives no objects. The
/// cloud's sensor origin is the camera centre.
/// @throws std::invalid_argument for invalid options, an inconsistent cloud
/// or non-finite points.
SceneResult FitScene(const CloudView& cloud, const SceneOptions& options = {});

/// The same for bare points, `sensor_origin` in their frame.
SceneResult FitScene(const std::vector<Eigen::Vector3d>& points,
                     const Eigen::Vector3d& sensor_origin, const SceneOptions& options = {});

}  // namespace sqgrasp
