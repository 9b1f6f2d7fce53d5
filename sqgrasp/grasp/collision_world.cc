#include "sqgrasp/grasp/collision_world.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "sqgrasp/common/format.h"
#include "sqgrasp/common/parallel.h"
#include "sqgrasp/geometry/sampling.h"

namespace sqgrasp {
namespace {

// The collision grid: cells of this size, coarsened so that there are at most
// kMaxCells of them.
constexpr double kCellM = 0.02;
constexpr long kMaxCells = 4'000'000;
// Surface samples per superquadric at most; the spacing grows to stay below.
constexpr int kMaxModelSamples = 100'000;
// Points farther than this from the origin are refused (they would overflow
// the grid's float coordinates and cell indices).
constexpr double kMaxCoordinateM = 1e4;

// Surface samples of every model, in parallel; the spacing doubles until
// the count is bounded (models of a metre or more).
std::vector<std::vector<Eigen::Vector3d>> SampleModels(const std::vector<Superquadric>& objects,
                                                       double spacing_m, int num_threads) {
  std::vector<std::vector<Eigen::Vector3d>> samples(objects.size());
  ParallelForEach(objects.size(), num_threads, [&](std::size_t k) {
    for (double spacing = spacing_m;; spacing *= 2.0) {
      try {
        samples[k] = SampleEqualDistance(objects[k], spacing, kMaxModelSamples);
        return;
      } catch (const std::invalid_argument&) {
        if (spacing > 1.0) throw;
      }
    }
  });
  return samples;
}

}  // namespace

CollisionWorld::CollisionWorld(std::vector<Superquadric> objects, const Plane& table,
                               const std::vector<Eigen::Vector3d>& observed_points_W,
                               const Eigen::Vector3d& sensor_origin_W,
                               double model_sample_spacing_m, int num_threads)
    : objects_(std::move(objects)), table_(table), sensor_origin_W_(sensor_origin_W) {
  if (!(model_sample_spacing_m >= 1e-3 && model_sample_spacing_m <= 0.05)) {
    throw std::invalid_argument("CollisionWorld: model_sample_spacing_m is " +
                                FormatNumber(model_sample_spacing_m) +
                                "; it must be in [0.001, 0.05] m.");
  }
  if (!sensor_origin_W.allFinite()) {
    throw std::invalid_argument("CollisionWorld: the sensor origin is not finite.");
  }
  std::vector<Eigen::Vector3f> all;
  std::vector<int> owner;
  all.reserve(observed_points_W.size());
  for (std::size_t i = 0; i < observed_points_W.size(); ++i) {
    if (!observed_points_W[i].allFinite() ||
        observed_points_W[i].cwiseAbs().maxCoeff() > kMaxCoordinateM) {
      throw std::invalid_argument("CollisionWorld: observed point " + std::to_string(i) +
                                  " is not finite or more than 10 km from the origin.");
    }
    all.push_back(observed_points_W[i].cast<float>());
    owner.push_back(-1);
  }
  num_observed_ = static_cast<int>(all.size());
  for (const Superquadric& sq : objects_) {
    if (sq.center_W().cwiseAbs().maxCoeff() > kMaxCoordinateM) {
      throw std::invalid_argument("CollisionWorld: a superquadric is more than 10 km away.");
    }
    object_radius_.push_back(sq.semi_axes().norm());
  }
  const std::vector<std::vector<Eigen::Vector3d>> samples =
      SampleModels(objects_, model_sample_spacing_m, num_threads);
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    for (const Eigen::Vector3d& p : samples[k]) {
      all.push_back(p.cast<float>());
      owner.push_back(static_cast<int>(k));
    }
    num_model_ += static_cast<int>(samples[k].size());
  }
  if (!all.empty()) BuildGrid(all, owner);
}

void CollisionWorld::BuildGrid(const std::vector<Eigen::Vector3f>& all,
                               const std::vector<int>& owner) {
  Eigen::Vector3f lo = all.front(), hi = all.front();
  for (const Eigen::Vector3f& p : all) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  grid_min_ = lo.cast<double>() - Eigen::Vector3d::Constant(1e-6);
  const Eigen::Vector3d span = (hi - lo).cast<double>() + Eigen::Vector3d::Constant(2e-6);
  cell_ = kCellM;
  for (;;) {
    dims_ = (span / cell_).array().ceil().cast<int>().max(1).matrix();
    if (static_cast<long>(dims_.x()) * dims_.y() * dims_.z() <= kMaxCells) break;
    cell_ *= 1.5;
  }
  const long num_cells = static_cast<long>(dims_.x()) * dims_.y() * dims_.z();
  std::vector<int> cell_of(all.size());
  cell_start_.assign(num_cells + 1, 0);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Eigen::Vector3i c = ((all[i].cast<double>() - grid_min_) / cell_)
                                  .array()
                                  .floor()
                                  .cast<int>()
                                  .min(dims_.array() - 1)
                                  .max(0)
                                  .matrix();
    cell_of[i] = (c.z() * dims_.y() + c.y()) * dims_.x() + c.x();
    ++cell_start_[cell_of[i] + 1];
  }
  for (long i = 0; i < num_cells; ++i) cell_start_[i + 1] += cell_start_[i];
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  points_.resize(all.size());
  owner_.resize(all.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    const int slot = fill[cell_of[i]]++;
    points_[slot] = all[i];
    owner_[slot] = owner[i];
  }
}

CollisionWorld::BoxCount CollisionWorld::CountInBox(const Eigen::Isometry3d& X_WB,
                                                    const Eigen::Vector3d& half_extents,
                                                    double point_tolerance_m, int observed_limit,
                                                    int ignore_model, bool count_observed) const {
  BoxCount count;
  if (points_.empty()) return count;
  const Eigen::Matrix3d R = X_WB.linear();
  const Eigen::Vector3d center = X_WB.translation();
  const Eigen::Vector3d reach = R.cwiseAbs() * half_extents;
  const Eigen::Vector3i lo =
      ((center - reach - grid_min_) / cell_).array().floor().cast<int>().max(0).matrix();
  const Eigen::Vector3i hi = ((center + reach - grid_min_) / cell_)
                                 .array()
                                 .floor()
                                 .cast<int>()
                                 .min(dims_.array() - 1)
                                 .matrix();
  if ((lo.array() > hi.array()).any()) return count;
  // Float arithmetic: the points are stored as floats (micrometre precision).
  const Eigen::Matrix3f Rt = R.transpose().cast<float>();
  const Eigen::Vector3f c = center.cast<float>();
  const Eigen::Vector3f h_model = half_extents.cast<float>();
  const Eigen::Vector3f h_observed =
      (half_extents.array() - point_tolerance_m).max(0.0).matrix().cast<float>();
  for (int z = lo.z(); z <= hi.z(); ++z) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      const int row = (z * dims_.y() + y) * dims_.x();
      const int begin = cell_start_[row + lo.x()];
      const int end = cell_start_[row + hi.x() + 1];
      for (int i = begin; i < end; ++i) {
        const Eigen::Vector3f q = Rt * (points_[i] - c);
        const Eigen::Vector3f a = q.cwiseAbs();
        const int owner = owner_[i];
        if (owner >= 0) {
          if (owner != ignore_model && (a.array() <= h_model.array()).all()) {
            ++count.models;
            return count;
          }
        } else if (count_observed && (a.array() <= h_observed.array()).all()) {
          if (++count.observed > observed_limit) return count;
        }
      }
    }
  }
  return count;
}

bool CollisionWorld::BoxCornerInsideModel(const Eigen::Isometry3d& X_WB,
                                          const Eigen::Vector3d& half_extents,
                                          int ignore_model) const {
  const double box_radius = half_extents.norm();
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    if (static_cast<int>(k) == ignore_model) continue;
    const Superquadric& sq = objects_[k];
    if ((sq.center_W() - X_WB.translation()).norm() > box_radius + object_radius_[k]) continue;
    if (sq.InsideOutside(X_WB.translation()) < 1.0) return true;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d sign(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
      if (sq.InsideOutside(X_WB * sign.cwiseProduct(half_extents)) < 1.0) return true;
    }
  }
  return false;
}

}  // namespace sqgrasp
