#include "sqgrasp/grasp/grasp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/format.h"
#include "sqgrasp/common/option_checks.h"
#include "sqgrasp/common/parallel.h"
#include "sqgrasp/common/stopwatch.h"
#include "sqgrasp/geometry/raycast.h"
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

void Require(bool ok, const std::string& field, double value, const std::string& rule) {
  CheckOption(ok, "GraspOptions", field, value, rule);
}

double Clamp01(double x) { return std::min(1.0, std::max(0.0, x)); }

}  // namespace

void CheckGripperReach(const GripperSpec& gripper, const GraspOptions& options) {
  const double reach =
      gripper.finger_depth_m - gripper.tcp_from_fingertip_m - options.palm_clearance_m;
  if (reach < options.min_insertion_m ||
      gripper.finger_depth_m - options.palm_clearance_m < options.min_pad_overlap_m) {
    throw std::invalid_argument(
        "gripper '" + gripper.name + "': its fingers reach only " + FormatNumber(reach) +
        " m past the TCP (" + FormatNumber(gripper.finger_depth_m - options.palm_clearance_m) +
        " m of pad) with the palm clearance " + FormatNumber(options.palm_clearance_m) +
        " m, less than min_insertion_m " + FormatNumber(options.min_insertion_m) +
        " or min_pad_overlap_m " + FormatNumber(options.min_pad_overlap_m) +
        "; check finger_depth_m and tcp_from_fingertip_m.");
  }
}

void GraspOptions::Validate() const {
  contacts.Validate();
  auto finite_in = [](double x, double lo, double hi) {
    return std::isfinite(x) && x >= lo && x <= hi;
  };
  Require(finite_in(friction_coefficient, 1e-3, 10.0), "friction_coefficient", friction_coefficient,
          "it must be in [0.001, 10]");
  Require(finite_in(tilt_range_rad, 0.0, kPi), "tilt_range_rad", tilt_range_rad,
          "it must be in [0, pi]");
  Require(finite_in(tilt_step_rad, 1e-3, kPi), "tilt_step_rad", tilt_step_rad,
          "it must be in [0.001, pi]");
  Require(finite_in(max_approach_angle_rad, 0.0, 0.5 * kPi + 1e-12), "max_approach_angle_rad",
          max_approach_angle_rad, "it must be in [0, pi/2]: an approach never comes from below");
  Require(finite_in(pregrasp_distance_m, 0.0, 1.0), "pregrasp_distance_m", pregrasp_distance_m,
          "it must be in [0, 1] m");
  Require(finite_in(opening_margin_m, 0.0, 0.1), "opening_margin_m", opening_margin_m,
          "it must be in [0, 0.1] m");
  Require(finite_in(min_opening_margin_m, 0.0, opening_margin_m), "min_opening_margin_m",
          min_opening_margin_m, "it must be in [0, opening_margin_m]");
  Require(finite_in(table_clearance_m, 0.0, 0.1), "table_clearance_m", table_clearance_m,
          "it must be in [0, 0.1] m");
  Require(finite_in(palm_clearance_m, 0.0, 0.1), "palm_clearance_m", palm_clearance_m,
          "it must be in [0, 0.1] m");
  Require(finite_in(min_insertion_m, 0.0, 0.5), "min_insertion_m", min_insertion_m,
          "it must be in [0, 0.5] m");
  Require(finite_in(min_pad_overlap_m, 0.0, 0.5), "min_pad_overlap_m", min_pad_overlap_m,
          "it must be in [0, 0.5] m");
  Require(finite_in(level_lines_within_rad, 0.0, kHalfPi), "level_lines_within_rad",
          level_lines_within_rad, "it must be in [0, pi/2] rad");
  Require(finite_in(fingertip_contact_margin_m, 0.0, 0.5), "fingertip_contact_margin_m",
          fingertip_contact_margin_m, "it must be in [0, 0.5] m");
  Require(finite_in(point_tolerance_m, 0.0, 0.05), "point_tolerance_m", point_tolerance_m,
          "it must be in [0, 0.05] m");
  Require(max_points_in_body >= 0, "max_points_in_body", max_points_in_body,
          "it must be at least 0");
  Require(finite_in(model_sample_spacing_m, 1e-3, 0.05), "model_sample_spacing_m",
          model_sample_spacing_m, "it must be in [0.001, 0.05] m");
  const GraspScoreWeights& w = weights;
  for (const auto& [name, value] :
       {std::pair<const char*, double>{"weights.reachability", w.reachability},
        {"weights.approach", w.approach},
        {"weights.vertical", w.vertical},
        {"weights.centre", w.centre},
        {"weights.clearance", w.clearance},
        {"weights.antipodal", w.antipodal},
        {"weights.width", w.width}}) {
    Require(finite_in(value, 0.0, 1e6), name, value, "a weight must be finite and at least 0");
  }
  Require(w.approach + w.vertical + w.centre + w.clearance + w.antipodal + w.width > 0.0,
          "the sum of the weights without reachability",
          w.approach + w.vertical + w.centre + w.clearance + w.antipodal + w.width,
          "at least one of them must be positive");
  if (preferred_approach_W) {
    Require(preferred_approach_W->allFinite() && preferred_approach_W->norm() > 1e-9,
            "|preferred_approach_W|", preferred_approach_W->norm(),
            "it must be a finite non-zero direction");
  }
  if (home_W) {
    Require(home_W->allFinite(), "home_W", home_W->norm(), "it must be finite");
  }
  Require(finite_in(clearance_cap_m, 1e-4, 1.0), "clearance_cap_m", clearance_cap_m,
          "it must be in [0.0001, 1] m");
  Require(finite_in(thesis_c, -1e6, 1e6), "thesis_c", thesis_c, "it must be finite");
}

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
  // Surface samples of every model, in parallel; the spacing doubles until
  // the count is bounded (models of a metre or more).
  std::vector<std::vector<Eigen::Vector3d>> samples(objects_.size());
  ParallelForEach(objects_.size(), num_threads, [&](std::size_t k) {
    for (double spacing = model_sample_spacing_m;; spacing *= 2.0) {
      try {
        samples[k] = SampleEqualDistance(objects_[k], spacing, kMaxModelSamples);
        return;
      } catch (const std::invalid_argument&) {
        if (spacing > 1.0) throw;
      }
    }
  });
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    for (const Eigen::Vector3d& p : samples[k]) {
      all.push_back(p.cast<float>());
      owner.push_back(static_cast<int>(k));
    }
    num_model_ += static_cast<int>(samples[k].size());
  }
  if (all.empty()) return;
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

ObjectGrasps PlanObjectGrasps(const CollisionWorld& world, int object_index,
                              const GripperSpec& gripper, const GraspOptions& options) {
  const Stopwatch stopwatch;
  options.Validate();
  gripper.Validate();
  if (object_index < 0 || object_index >= static_cast<int>(world.objects().size())) {
    throw std::invalid_argument("PlanObjectGrasps(): object index " + std::to_string(object_index) +
                                " is out of range; the world has " +
                                std::to_string(world.objects().size()) + " objects.");
  }
  CheckGripperReach(gripper, options);
  const Superquadric& sq = world.objects()[object_index];
  const Plane& table = world.table();
  const Eigen::Vector3d up = table.normal();
  const Eigen::Vector3d preferred = options.preferred_approach_W
                                        ? options.preferred_approach_W->normalized()
                                        : Eigen::Vector3d(-up);
  const Eigen::Vector3d home = options.home_W.value_or(world.sensor_origin_W());
  const Eigen::Vector3d c = sq.center_W();
  const Eigen::Matrix3d R_WO = sq.X_WO().linear();
  const double cone = std::atan(options.friction_coefficient);
  const double largest_axis = sq.semi_axes().maxCoeff();
  const double reach_past_tcp = gripper.finger_depth_m - gripper.tcp_from_fingertip_m;
  Eigen::Vector3d toward_object = c - home;
  toward_object = toward_object.norm() > 1e-9 ? toward_object.normalized() : preferred;

  const int half_tilts =
      static_cast<int>(std::floor(options.tilt_range_rad / options.tilt_step_rad + 1e-9));
  const int num_tilts = 2 * half_tilts + 1;
  ObjectGrasps result;
  double narrowest_extent = std::numeric_limits<double>::infinity();

  // The antipodal lines of thesis table 5.4.1, and a levelled copy of each
  // line that runs within level_lines_within_rad of the table but not along
  // it: a fitted model of an object lying on the table is often tilted a
  // little, and its tilted lines would put the lower fingertip into the
  // table. A levelled line is not exactly antipodal on the model; the
  // friction test below decides.
  std::vector<ClosingLine> lines = ClosingLines(sq, options.contacts);
  const std::size_t num_exact_lines = lines.size();
  for (std::size_t k = 0; k < num_exact_lines; ++k) {
    const Eigen::Vector3d u_W = R_WO * lines[k].direction_O;
    const double rise = std::abs(u_W.dot(up));
    if (rise < 1e-6 || rise > std::sin(options.level_lines_within_rad)) continue;
    const Eigen::Vector3d level_O = R_WO.transpose() * (u_W - u_W.dot(up) * up).normalized();
    ClosingLine level = lines[k];
    level.direction_O = level_O;
    // Along a ray from the centre F scales as t^(2/e1): the surface is at
    // t = F(u)^(−e1/2).
    level.contact_O = std::pow(sq.InsideOutsideO(level_O), -0.5 * sq.e1()) * level_O;
    lines.push_back(level);
  }

  for (const ClosingLine& line : lines) {
    result.num_hypotheses += num_tilts;
    const Eigen::Vector3d u = R_WO * line.direction_O;
    const double extent = sq.Support(u) + sq.Support(-u);
    narrowest_extent = std::min(narrowest_extent, extent);
    if (extent + options.min_opening_margin_m > gripper.max_opening_m) {
      result.rejected.too_wide += num_tilts;
      continue;
    }
    const double width = std::min(gripper.max_opening_m, extent + options.opening_margin_m);
    if (extent < gripper.min_opening_m) {
      result.rejected.too_narrow += num_tilts;
      continue;
    }
    // The base approach: perpendicular to the line, nearest the preferred
    // direction; for a line along it, from the home side.
    Eigen::Vector3d a0 = preferred - preferred.dot(u) * u;
    if (a0.norm() < 1e-6) a0 = toward_object - toward_object.dot(u) * u;
    if (a0.norm() < 1e-6) a0 = u.unitOrthogonal();
    a0.normalize();
    const Eigen::Vector3d b = u.cross(a0);
    const std::array<GripperBox, 3> bodies =
        GripperBodies(gripper, width, options.pregrasp_distance_m);
    // The region between the pads, fingertips to palm.
    GripperBox closing_region;
    closing_region.center_G =
        Eigen::Vector3d(0.0, 0.0, gripper.tcp_from_fingertip_m - 0.5 * gripper.finger_depth_m);
    closing_region.half_extents_m =
        Eigen::Vector3d(0.5 * gripper.finger_width_m, 0.5 * width, 0.5 * gripper.finger_depth_m);
    const Eigen::Vector3d contact_plus = c + R_WO * line.contact_O;
    const Eigen::Vector3d contact_minus = c - R_WO * line.contact_O;

    for (int j = -half_tilts; j <= half_tilts; ++j) {
      const double tilt = j * options.tilt_step_rad;
      const Eigen::Vector3d a = std::cos(tilt) * a0 + std::sin(tilt) * b;
      const double cos_pref = std::min(1.0, std::max(-1.0, a.dot(preferred)));
      if (std::acos(cos_pref) > options.max_approach_angle_rad + 1e-9 || a.dot(up) > 1e-9) {
        ++result.rejected.from_below;
        continue;
      }
      Eigen::Matrix3d R_WG;
      R_WG.col(0) = u.cross(a);
      R_WG.col(1) = u;
      R_WG.col(2) = a;

      // Shift s back along the approach (TCP = c − s·a): the palm clears the
      // object, every body corner clears the table; bounded by the insertion.
      const double h_back = sq.Support(-a) + a.dot(c);  // object's extent towards the gripper
      double s = std::max(0.0, h_back - reach_past_tcp + options.palm_clearance_m);
      const double up_a = up.dot(a);
      bool table_ok = true;
      for (const GripperBox& body : bodies) {
        for (int corner = 0; corner < 8 && table_ok; ++corner) {
          const Eigen::Vector3d sign(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
          const Eigen::Vector3d p_G = body.center_G + sign.cwiseProduct(body.half_extents_m);
          const double h0 = table.SignedDistance(c + R_WG * p_G);
          if (h0 >= options.table_clearance_m) continue;
          if (up_a < -1e-9) {
            s = std::max(s, (options.table_clearance_m - h0) / -up_a);
          } else {
            table_ok = false;
          }
        }
      }
      // The deepest the TCP may sit back: the pads overlap the object by
      // min_pad_overlap_m (half its extent along the approach if thinner).
      const double extent_along = h_back + sq.Support(a) - a.dot(c);
      const double pad_overlap = std::min(options.min_pad_overlap_m, 0.5 * extent_along);
      const double s_max = h_back + gripper.tcp_from_fingertip_m - pad_overlap;
      if (!table_ok) {
        ++result.rejected.table;
        continue;
      }
      if (s > s_max) {
        ++result.rejected.shallow;
        continue;
      }
      Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
      X_WG.linear() = R_WG;
      X_WG.translation() = c - s * a;
      const Eigen::Vector3d tcp = X_WG.translation();

      // The closing line at c − line·a, at least min_insertion_m inside the
      // object's extent: through the TCP (line = s) if it can, else ahead of
      // it, as near the centre as the fingertips allow.
      const double line_max = h_back - options.min_insertion_m;
      const double line_ahead = std::max(
          0.0,
          s - std::max(0.0, gripper.tcp_from_fingertip_m - options.fingertip_contact_margin_m));
      const double line_candidates[2] = {s, line_ahead};
      Eigen::Vector3d contact1, contact2;
      double worst = 0.0, line_depth = s;
      enum class Fail { kShallow, kContacts, kFriction, kNone } fail = Fail::kShallow;
      for (int k = 0; k < 2 && fail != Fail::kNone; ++k) {
        if (k == 1 && line_ahead >= s - 1e-12) break;
        line_depth = line_candidates[k];
        if (line_depth > line_max + 1e-12) continue;
        contact1 = contact_minus;
        contact2 = contact_plus;
        const Eigen::Vector3d p_line = c - line_depth * a;
        if (line_depth > 1e-9) {
          // Where the closing line meets the model.
          const double far = extent + 1.0;
          const std::optional<double> t1 = IntersectRay(sq, p_line - far * u, u);
          const std::optional<double> t2 = IntersectRay(sq, p_line + far * u, -u);
          // The fingers close symmetrically about the line's point: it must
          // lie inside the chord, one contact on each side (off the solid,
          // the chord is on one side of it).
          if (!t1 || !t2) {
            fail = Fail::kContacts;
            continue;
          }
          contact1 = p_line - far * u + *t1 * u;
          contact2 = p_line + far * u - *t2 * u;
          if (!((contact1 - p_line).dot(u) < 0.0 && (contact2 - p_line).dot(u) > 0.0)) {
            fail = Fail::kContacts;
            continue;
          }
        }
        const double angle1 = std::acos(std::min(1.0, std::max(-1.0, -sq.Normal(contact1).dot(u))));
        const double angle2 = std::acos(std::min(1.0, std::max(-1.0, sq.Normal(contact2).dot(u))));
        worst = std::max(angle1, angle2);
        fail = worst > cone ? Fail::kFriction : Fail::kNone;
      }
      if (fail == Fail::kShallow) {
        ++result.rejected.shallow;
        continue;
      }
      if (fail == Fail::kContacts) {
        ++result.rejected.contacts;
        continue;
      }
      if (fail == Fail::kFriction) {
        ++result.rejected.friction;
        continue;
      }
      const Eigen::Vector3d closing_point = c - line_depth * a;

      bool hits_model = false, hits_points = false;
      for (const GripperBox& body : bodies) {
        Eigen::Isometry3d X_WB = X_WG;
        X_WB.translation() = X_WG * body.center_G;
        const CollisionWorld::BoxCount count = world.CountInBox(
            X_WB, body.half_extents_m, options.point_tolerance_m, options.max_points_in_body);
        if (count.models > 0 || world.BoxCornerInsideModel(X_WB, body.half_extents_m)) {
          hits_model = true;
          break;
        }
        if (count.observed > options.max_points_in_body) {
          hits_points = true;
          break;
        }
      }
      // Between the pads only this object may lie (a neighbour would be
      // squeezed along): the closing region against the other models.
      if (!hits_model && !hits_points) {
        Eigen::Isometry3d X_WR = X_WG;
        X_WR.translation() = X_WG * closing_region.center_G;
        hits_model =
            world.CountInBox(X_WR, closing_region.half_extents_m, 0.0, 0, object_index, false)
                    .models > 0 ||
            world.BoxCornerInsideModel(X_WR, closing_region.half_extents_m, object_index);
      }
      if (hits_model) {
        ++result.rejected.models;
        continue;
      }
      if (hits_points) {
        ++result.rejected.points;
        continue;
      }

      if (options.kinematic_filter) {
        Eigen::Isometry3d X_WP = X_WG;
        X_WP.translation() = tcp - options.pregrasp_distance_m * a;
        if (!options.kinematic_filter(X_WG, X_WP, world.table())) {
          ++result.rejected.unreachable;
          continue;
        }
      }
      Grasp grasp;
      grasp.object_index = object_index;
      grasp.X_WG = X_WG;
      grasp.width_m = width;
      grasp.pregrasp_W = tcp - options.pregrasp_distance_m * a;
      grasp.contact_W[0] = contact1;
      grasp.contact_W[1] = contact2;
      grasp.kind = line.kind;
      grasp.tilt_rad = tilt;
      grasp.shift_m = s;
      grasp.closing_offset_m = s - line_depth;
      GraspQuality& q = grasp.quality;
      q.worst_contact_angle_rad = worst;
      q.antipodal = Clamp01(1.0 - worst / cone);
      q.approach = Clamp01(0.5 * (1.0 + a.dot(toward_object)));
      q.vertical = Clamp01(0.5 * (1.0 + cos_pref));
      q.angle_from_preferred_rad = std::acos(cos_pref);
      q.distance_to_centre_m = (closing_point - c).norm();
      q.centre = 1.0 - std::min(1.0, q.distance_to_centre_m / largest_axis);
      q.height_above_table_m = table.SignedDistance(tcp);
      q.clearance = Clamp01(q.height_above_table_m / options.clearance_cap_m);
      q.width = Clamp01(1.0 - width / gripper.max_opening_m);
      q.travel_m = (grasp.pregrasp_W - home).norm();
      if (options.reachability) q.reachability = options.reachability(X_WG).value_or(0.0);
      if (options.formula == ScoreFormula::kThesis) {
        grasp.score = (q.reachability.value_or(0.0) / 100.0 + options.thesis_c * q.travel_m -
                       q.distance_to_centre_m) *
                      q.height_above_table_m;
      } else {
        const GraspScoreWeights& w = options.weights;
        double sum = w.approach * q.approach + w.vertical * q.vertical + w.centre * q.centre +
                     w.clearance * q.clearance + w.antipodal * q.antipodal + w.width * q.width;
        double total = w.approach + w.vertical + w.centre + w.clearance + w.antipodal + w.width;
        if (q.reachability) {
          sum += w.reachability * *q.reachability / 100.0;
          total += w.reachability;
        }
        grasp.score = sum / total;
      }
      result.grasps.push_back(grasp);
    }
  }
  std::stable_sort(result.grasps.begin(), result.grasps.end(),
                   [](const Grasp& l, const Grasp& r) { return l.score > r.score; });

  if (result.grasps.empty()) {
    const GraspRejections& r = result.rejected;
    std::ostringstream reason;
    if (r.too_wide == result.num_hypotheses) {
      reason << "wider than the gripper's maximum opening of " << gripper.max_opening_m
             << " m in every closing direction (narrowest extent " << narrowest_extent
             << " m, plus a " << options.min_opening_margin_m << " m margin)";
    } else {
      reason << "no admissible grasp among " << result.num_hypotheses << " hypotheses:";
      const std::pair<int, const char*> parts[] = {
          {r.too_wide, "too wide for the opening"},
          {r.too_narrow, "narrower than the minimum opening"},
          {r.from_below, "approach from below"},
          {r.table, "gripper too close to the table"},
          {r.shallow, "fingers cannot reach the object without touching the table"},
          {r.contacts, "closing line misses the model"},
          {r.friction, "contacts outside the friction cone"},
          {r.models, "gripper hits a superquadric or holds a neighbour"},
          {r.points, "gripper hits observed points"},
          {r.unreachable, "out of the arm's reach (no IK for the grasp or pre-grasp)"}};
      bool first = true;
      for (const auto& [count, what] : parts) {
        if (count == 0) continue;
        reason << (first ? " " : ", ") << count << " " << what;
        first = false;
      }
    }
    result.no_grasp_reason = reason.str();
  }
  result.time_ms = stopwatch.ElapsedMs();
  return result;
}

}  // namespace sqgrasp
