#include "sqgrasp/grasp/collision_world.h"

#include <ccd/ccd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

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
// The free-space map: direction bins of this size (gnomonic units, about
// radians near the view's centre; 2 pixels of a 640 × 480 Kinect view) over
// directions within acos(kMinCosine), about 78 degrees, of the mean one.
constexpr double kViewBin = 0.003;
constexpr double kMinCosine = 0.2;
// An overlap whose deepest point is exempt (free space, or inside the
// grasped object's model) is checked further on a grid of the box's points
// this far apart at most (and at most this many steps per axis).
constexpr double kOverlapGridM = 0.01;
constexpr int kMaxOverlapGrid = 40;

// The exact test: libccd's Minkowski portal refinement (MPR, a GJK-type
// method: whether they intersect and the deepest point of the overlap)
// on support points, the box's from its corners, the superquadric's in
// closed form (Superquadric::SupportPoint). A well-kept library for the
// convex-set iterations; only the support functions are ours.
struct CcdBox {
  Eigen::Matrix3d R;
  Eigen::Vector3d centre;
  Eigen::Vector3d half_extents;
};

Eigen::Vector3d FromCcd(const ccd_vec3_t* v) { return Eigen::Vector3d(v->v[0], v->v[1], v->v[2]); }

void ToCcd(const Eigen::Vector3d& p, ccd_vec3_t* v) {
  v->v[0] = p.x();
  v->v[1] = p.y();
  v->v[2] = p.z();
}

void BoxSupport(const void* object, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const CcdBox& box = *static_cast<const CcdBox*>(object);
  const Eigen::Vector3d d_B = box.R.transpose() * FromCcd(dir);
  const Eigen::Vector3d corner_B(std::copysign(box.half_extents.x(), d_B.x()),
                                 std::copysign(box.half_extents.y(), d_B.y()),
                                 std::copysign(box.half_extents.z(), d_B.z()));
  ToCcd(box.centre + box.R * corner_B, out);
}

void BoxCentre(const void* object, ccd_vec3_t* out) {
  ToCcd(static_cast<const CcdBox*>(object)->centre, out);
}

void SuperquadricSupport(const void* object, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  ToCcd(static_cast<const Superquadric*>(object)->SupportPoint(FromCcd(dir)), out);
}

void SuperquadricCentre(const void* object, ccd_vec3_t* out) {
  ToCcd(static_cast<const Superquadric*>(object)->center_W(), out);
}

// The deepest point of the overlap of the box and the superquadric, or
// std::nullopt when they are apart.
std::optional<Eigen::Vector3d> Overlap(const CcdBox& box, const Superquadric& sq) {
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = BoxSupport;
  ccd.support2 = SuperquadricSupport;
  ccd.center1 = BoxCentre;
  ccd.center2 = SuperquadricCentre;
  ccd.max_iterations = 200;
  ccd.mpr_tolerance = 1e-7;
  ccd_real_t depth = 0.0;
  ccd_vec3_t dir, pos;
  if (ccdMPRPenetration(&box, &sq, &ccd, &depth, &dir, &pos) != 0) return std::nullopt;
  return FromCcd(&pos);
}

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
                               const CollisionWorldOptions& options)
    : objects_(std::move(objects)),
      table_(table),
      sensor_origin_W_(sensor_origin_W),
      exact_models_(options.exact_models) {
  const double model_sample_spacing_m = options.model_sample_spacing_m;
  const double free_space_margin_m = options.free_space_margin_m;
  if (options.num_threads < 0) {
    throw std::invalid_argument("CollisionWorld: num_threads is " +
                                std::to_string(options.num_threads) + "; it must be >= 0.");
  }
  if (!(model_sample_spacing_m >= 1e-3 && model_sample_spacing_m <= 0.05)) {
    throw std::invalid_argument("CollisionWorld: model_sample_spacing_m is " +
                                FormatNumber(model_sample_spacing_m) +
                                "; it must be in [0.001, 0.05] m.");
  }
  if (!sensor_origin_W.allFinite()) {
    throw std::invalid_argument("CollisionWorld: the sensor origin is not finite.");
  }
  if (!std::isfinite(free_space_margin_m)) {
    throw std::invalid_argument("CollisionWorld: free_space_margin_m is not finite.");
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
  if (free_space_margin_m >= 0.0 && !options.view_points_W.empty()) {
    free_space_margin_m_ = free_space_margin_m;
    BuildFreeSpace(options.view_points_W);
  }
  const std::vector<std::vector<Eigen::Vector3d>> samples =
      exact_models_ ? std::vector<std::vector<Eigen::Vector3d>>(objects_.size())
                    : SampleModels(objects_, model_sample_spacing_m, options.num_threads);
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    for (const Eigen::Vector3d& p : samples[k]) {
      if (InObservedFreeSpace(p)) {
        ++num_free_space_samples_;
        continue;
      }
      all.push_back(p.cast<float>());
      owner.push_back(static_cast<int>(k));
      ++num_model_;
    }
  }
  if (!all.empty()) BuildGrid(all, owner);
}

void CollisionWorld::BuildFreeSpace(Span<const Eigen::Vector3d> view_points_W) {
  // Free space only matters inside the models (a point outside every model
  // is no obstacle anyway): the map covers the directions of the models'
  // bounding cubes, two bins wider, about the mean direction to them.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Superquadric& sq : objects_) {
    const Eigen::Vector3d d = sq.center_W() - sensor_origin_W_;
    if (d.norm() > 1e-9) sum += d.normalized();
  }
  if (!(sum.norm() > 1e-9)) return;
  view_r_ = sum.normalized();
  view_e1_ = view_r_.unitOrthogonal();
  view_e2_ = view_r_.cross(view_e1_);
  const auto gnomonic = [&](const Eigen::Vector3d& p, Eigen::Vector2d* q) {
    const Eigen::Vector3d d = p - sensor_origin_W_;
    const double along = d.dot(view_r_);
    if (!(along > kMinCosine * d.norm())) return false;
    *q = Eigen::Vector2d(d.dot(view_e1_) / along, d.dot(view_e2_) / along);
    return true;
  };
  // The gnomonic projection maps segments to segments, so a cube wholly in
  // front projects inside the box of its projected corners.
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d sign(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
      Eigen::Vector2d q;
      if (!gnomonic(objects_[k].center_W() + object_radius_[k] * sign, &q)) {
        return;  // a model reaches beside or behind the sensor: no map
      }
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  }
  if (!(lo.x() <= hi.x())) return;
  lo -= Eigen::Vector2d::Constant(2.0 * kViewBin);
  hi += Eigen::Vector2d::Constant(2.0 * kViewBin);
  std::vector<std::pair<Eigen::Vector2d, float>> q_range;  // gnomonic x, y and the range
  for (const Eigen::Vector3d& p : view_points_W) {
    Eigen::Vector2d q;
    if (!p.allFinite() || !gnomonic(p, &q)) continue;
    if ((q.array() < lo.array()).any() || (q.array() > hi.array()).any()) continue;
    const double range = (p - sensor_origin_W_).norm();
    if (range < kMaxCoordinateM) q_range.emplace_back(q, static_cast<float>(range));
  }
  if (q_range.empty()) return;
  view_min_ = lo;
  view_bin_ = kViewBin;
  for (;;) {
    view_dims_ =
        ((hi - lo) / view_bin_).array().floor().cast<int>().matrix() + Eigen::Vector2i::Ones();
    if (static_cast<long>(view_dims_.x()) * view_dims_.y() <= kMaxCells) break;
    view_bin_ *= 1.5;
  }
  nearest_range_.assign(static_cast<std::size_t>(view_dims_.x()) * view_dims_.y(),
                        std::numeric_limits<float>::infinity());
  for (const auto& [q, range] : q_range) {
    const Eigen::Vector2i c = ((q - view_min_) / view_bin_)
                                  .array()
                                  .floor()
                                  .cast<int>()
                                  .min(view_dims_.array() - 1)
                                  .max(0)
                                  .matrix();
    float& nearest = nearest_range_[static_cast<std::size_t>(c.y()) * view_dims_.x() + c.x()];
    nearest = std::min(nearest, range);
  }
}

long CollisionWorld::FreeSpaceBin(const Eigen::Vector3d& p_W, double* range) const {
  if (nearest_range_.empty()) return -1;
  const Eigen::Vector3d d = p_W - sensor_origin_W_;
  *range = d.norm();
  const double along = d.dot(view_r_);
  if (!(along > kMinCosine * *range)) return -1;
  const Eigen::Vector2d q(d.dot(view_e1_) / along, d.dot(view_e2_) / along);
  const Eigen::Vector2d c = (q - view_min_) / view_bin_;
  if (!(c.x() >= 0.0 && c.y() >= 0.0 && c.x() < view_dims_.x() && c.y() < view_dims_.y())) {
    return -1;
  }
  return static_cast<long>(c.y()) * view_dims_.x() + static_cast<long>(c.x());
}

bool CollisionWorld::InObservedFreeSpace(const Eigen::Vector3d& p_W) const {
  double range = 0.0;
  const long bin = FreeSpaceBin(p_W, &range);
  return bin >= 0 && range < nearest_range_[bin] - free_space_margin_m_;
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
                                                    int ignore_model, bool count_observed,
                                                    bool exclude_inside_ignored) const {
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
          if (owner != ignore_model && (a.array() <= h_model.array()).all() &&
              !(exclude_inside_ignored && ignore_model >= 0 &&
                objects_[ignore_model].InsideOutside(points_[i].cast<double>()) < 1.0)) {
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
                                          const Eigen::Vector3d& half_extents, int ignore_model,
                                          bool exclude_inside_ignored) const {
  const double box_radius = half_extents.norm();
  // Inside model k, and neither observed empty nor (if asked) inside the
  // ignored model.
  const auto blocked = [&](const Superquadric& sq, const Eigen::Vector3d& p_W) {
    if (sq.InsideOutside(p_W) >= 1.0 || InObservedFreeSpace(p_W)) return false;
    return !(exclude_inside_ignored && ignore_model >= 0 &&
             objects_[ignore_model].InsideOutside(p_W) < 1.0);
  };
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    if (static_cast<int>(k) == ignore_model) continue;
    const Superquadric& sq = objects_[k];
    if ((sq.center_W() - X_WB.translation()).norm() > box_radius + object_radius_[k]) continue;
    if (blocked(sq, X_WB.translation())) return true;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d sign(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
      if (blocked(sq, X_WB * sign.cwiseProduct(half_extents))) return true;
    }
  }
  return false;
}

bool CollisionWorld::BoxHitsModel(const Eigen::Isometry3d& X_WB,
                                  const Eigen::Vector3d& half_extents, int ignore_model,
                                  bool exclude_inside_ignored, int own_model,
                                  double clearance_m) const {
  if (!exact_models_) {
    return CountInBox(X_WB, half_extents, 0.0, 0, ignore_model, false, exclude_inside_ignored)
                   .models > 0 ||
           BoxCornerInsideModel(X_WB, half_extents, ignore_model, exclude_inside_ignored);
  }
  const CcdBox own_box{X_WB.linear(), X_WB.translation(), half_extents};
  const CcdBox grown_box{X_WB.linear(), X_WB.translation(),
                         (half_extents.array() + std::max(0.0, clearance_m)).matrix()};
  const double box_radius = grown_box.half_extents.norm();
  // A point of an overlap counts unless the view shows it empty or (if
  // asked) it lies inside the ignored model.
  const auto blocked = [&](const Eigen::Vector3d& p_W) {
    if (InObservedFreeSpace(p_W)) return false;
    return !(exclude_inside_ignored && ignore_model >= 0 &&
             objects_[ignore_model].InsideOutside(p_W) < 1.0);
  };
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    if (static_cast<int>(k) == ignore_model) continue;
    const Superquadric& sq = objects_[k];
    if ((sq.center_W() - own_box.centre).norm() > box_radius + object_radius_[k]) continue;
    const CcdBox& box = static_cast<int>(k) == own_model ? own_box : grown_box;
    const std::optional<Eigen::Vector3d> deepest = Overlap(box, sq);
    if (!deepest) continue;
    if (blocked(*deepest)) return true;
    // The deepest point is exempt; the rest of the overlap may not be:
    // points of the box on a grid of at most kOverlapGridM inside the model
    // must be exempt too.
    const Eigen::Vector3i n = (2.0 * box.half_extents / kOverlapGridM)
                                  .array()
                                  .ceil()
                                  .cast<int>()
                                  .max(1)
                                  .min(kMaxOverlapGrid)
                                  .matrix();
    for (int i = 0; i <= n.x(); ++i) {
      for (int j = 0; j <= n.y(); ++j) {
        for (int l = 0; l <= n.z(); ++l) {
          const Eigen::Vector3d f(2.0 * i / n.x() - 1.0, 2.0 * j / n.y() - 1.0,
                                  2.0 * l / n.z() - 1.0);
          const Eigen::Vector3d p = X_WB * f.cwiseProduct(box.half_extents);
          if (sq.InsideOutside(p) < 1.0 && blocked(p)) return true;
        }
      }
    }
  }
  return false;
}

}  // namespace sqgrasp
