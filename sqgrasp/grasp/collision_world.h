#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "sqgrasp/common/span.h"
#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/geometry/superquadric.h"

namespace sqgrasp {

/// How a CollisionWorld judges the gripper's boxes against the models.
struct CollisionWorldOptions {
  /// true: exactly, by MPR (Minkowski portal refinement, libccd) on each superquadric's closed-form
  /// support point — no surface is sampled, and a body that grazes a model
  /// by a millimetre is judged as such. false: the older test, surface
  /// samples at model_sample_spacing_m plus the body's corners and centre
  /// inside the model (kept for comparison, docs/grasps.md).
  bool exact_models = true;
  /// Spacing of the surface samples (exact_models false only).
  double model_sample_spacing_m = 0.005;
  /// Threads for sampling the models (0: all cores).
  int num_threads = 0;
  /// All the points of the one depth view the scene was seen in (table
  /// included; non-finite ones are skipped): the space between the sensor
  /// and each of them is observed to be empty. A model's unseen side is an
  /// estimate; where a body meets a neighbour's model in that free space
  /// (more than free_space_margin_m in front of the nearest return along
  /// the ray: sensor noise plus fit error), the model is no obstacle there.
  /// Empty (or a negative margin): every model is solid throughout. A cloud
  /// merged from several views is not one view: pass none for it.
  Span<const Eigen::Vector3d> view_points_W;
  double free_space_margin_m = 0.01;
};

/// The superquadrics, the table and the observed points of one scene, with a
/// grid over them for collision queries. Built once, then shared read-only
/// (thread-safe const queries) by the per-object planners.
class CollisionWorld {
 public:
  /// `objects` are the fitted models (index = object index), `table` the
  /// support plane (normal up), `observed_points_W` the sensor's points that
  /// are obstacles (the objects' own points and anything else above the
  /// table; not the table itself), `sensor_origin_W` the camera centre. The
  /// models are sampled in parallel on `num_threads` threads (0: all cores).
  /// @throws std::invalid_argument for non-finite points or points more than
  /// 10 km from the origin, a bad spacing or margin, or num_threads < 0.
  CollisionWorld(std::vector<Superquadric> objects, const Plane& table,
                 const std::vector<Eigen::Vector3d>& observed_points_W,
                 const Eigen::Vector3d& sensor_origin_W, const CollisionWorldOptions& options = {});

  const std::vector<Superquadric>& objects() const { return objects_; }
  const Plane& table() const { return table_; }
  const Eigen::Vector3d& sensor_origin_W() const { return sensor_origin_W_; }
  int num_observed_points() const { return num_observed_; }
  /// Model surface samples (0 with exact_models).
  int num_model_points() const { return num_model_; }
  /// Model samples dropped because they lie in the view's free space.
  int num_free_space_samples() const { return num_free_space_samples_; }
  bool exact_models() const { return exact_models_; }

  /// Whether the box (centre and axes X_WB, half extents) meets a model
  /// other than `ignore_model`: where it meets a neighbour's model only in
  /// the view's free space (or, with `exclude_inside_ignored`, only inside
  /// model `ignore_model`: two solids do not overlap, and the grasped
  /// object's model is trusted), that is no hit. Exact (MPR, judged at
  /// the deepest point of the overlap) or sampled, per the options. With
  /// the exact test, the box must also keep `clearance_m` from every model
  /// but `own_model` (the box grown by it on every side).
  bool BoxHitsModel(const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& half_extents,
                    int ignore_model = -1, bool exclude_inside_ignored = false, int own_model = -1,
                    double clearance_m = 0.0) const;

  /// True when the view shows `p_W` empty: more than the free-space margin
  /// in front of the nearest return in its direction (false without a view).
  bool InObservedFreeSpace(const Eigen::Vector3d& p_W) const;

  /// Counts the model samples and observed points inside the box (centre and
  /// axes X_WB, half extents; observed points against the box shrunk by
  /// `point_tolerance_m`). Samples of model `ignore_model` (if >= 0) and,
  /// with `count_observed` false, observed points are not counted; with
  /// `exclude_inside_ignored`, nor are other models' samples that lie inside
  /// model `ignore_model` (two solids do not overlap: where the grasped
  /// object's model and a neighbour's guess overlap, the grasped one's is
  /// trusted). Stops counting once models > 0 or observed > limit.
  struct BoxCount {
    int models = 0;
    int observed = 0;
  };
  BoxCount CountInBox(const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& half_extents,
                      double point_tolerance_m, int observed_limit, int ignore_model = -1,
                      bool count_observed = true, bool exclude_inside_ignored = false) const;
  /// True when a corner or the centre of the box lies inside a superquadric
  /// other than `ignore_model` and not in the view's free space (nor, with
  /// `exclude_inside_ignored`, inside model `ignore_model`).
  bool BoxCornerInsideModel(const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& half_extents,
                            int ignore_model = -1, bool exclude_inside_ignored = false) const;

 private:
  // Buckets the points (observed first, then model samples; owner -1 or the
  // model's index) into the grid.
  void BuildGrid(const std::vector<Eigen::Vector3f>& all, const std::vector<int>& owner);
  // The nearest return per direction bin of the view (gnomonic coordinates
  // about the view's mean direction).
  void BuildFreeSpace(Span<const Eigen::Vector3d> view_points_W);
  // The bin of direction p_W − sensor, or -1 outside the map.
  long FreeSpaceBin(const Eigen::Vector3d& p_W, double* range) const;

  std::vector<Superquadric> objects_;
  std::vector<double> object_radius_;
  Plane table_;
  Eigen::Vector3d sensor_origin_W_;
  // A dense grid in compressed rows: the points of cell i are
  // [cell_start_[i], cell_start_[i + 1]) in points_ / owner_ (-1 observed,
  // else the model's index).
  Eigen::Vector3d grid_min_ = Eigen::Vector3d::Zero();
  double cell_ = 0.02;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<int> cell_start_;
  std::vector<Eigen::Vector3f> points_;
  std::vector<int> owner_;
  int num_observed_ = 0;
  int num_model_ = 0;
  int num_free_space_samples_ = 0;
  bool exact_models_ = true;
  // Free space: the view's frame (r its mean direction), bin size and
  // bounds in gnomonic coordinates, the nearest range per bin (infinity:
  // no return).
  double free_space_margin_m_ = -1.0;
  Eigen::Vector3d view_r_ = Eigen::Vector3d::UnitZ(), view_e1_ = Eigen::Vector3d::UnitX(),
                  view_e2_ = Eigen::Vector3d::UnitY();
  double view_bin_ = 0.003;
  Eigen::Vector2d view_min_ = Eigen::Vector2d::Zero();
  Eigen::Vector2i view_dims_ = Eigen::Vector2i::Zero();
  std::vector<float> nearest_range_;
};

}  // namespace sqgrasp
