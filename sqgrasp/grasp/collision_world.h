#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/geometry/superquadric.h"

namespace sqgrasp {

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
  /// 10 km from the origin, a bad spacing, or num_threads < 0.
  CollisionWorld(std::vector<Superquadric> objects, const Plane& table,
                 const std::vector<Eigen::Vector3d>& observed_points_W,
                 const Eigen::Vector3d& sensor_origin_W, double model_sample_spacing_m = 0.005,
                 int num_threads = 0);

  const std::vector<Superquadric>& objects() const { return objects_; }
  const Plane& table() const { return table_; }
  const Eigen::Vector3d& sensor_origin_W() const { return sensor_origin_W_; }
  int num_observed_points() const { return num_observed_; }
  int num_model_points() const { return num_model_; }

  /// Counts the model samples and observed points inside the box (centre and
  /// axes X_WB, half extents; observed points against the box shrunk by
  /// `point_tolerance_m`). Samples of model `ignore_model` (if >= 0) and,
  /// with `count_observed` false, observed points are not counted. Stops
  /// counting once models > 0 or observed > limit.
  struct BoxCount {
    int models = 0;
    int observed = 0;
  };
  BoxCount CountInBox(const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& half_extents,
                      double point_tolerance_m, int observed_limit, int ignore_model = -1,
                      bool count_observed = true) const;
  /// True when a corner or the centre of the box lies inside a superquadric
  /// other than `ignore_model`.
  bool BoxCornerInsideModel(const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& half_extents,
                            int ignore_model = -1) const;

 private:
  // Buckets the points (observed first, then model samples; owner -1 or the
  // model's index) into the grid.
  void BuildGrid(const std::vector<Eigen::Vector3f>& all, const std::vector<int>& owner);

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
};

}  // namespace sqgrasp
