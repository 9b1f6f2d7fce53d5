// A round's scene (GIGA): the objects drawn and scaled, then placed upright
// side by side (packed) or dropped into a box (pile), and settled.

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/sim/internal/mujoco_pose.h"
#include "sqgrasp/sim/internal/world.h"
#include "sqgrasp/sim/internal/world_layout.h"
#include "sqgrasp/sim/physics.h"

namespace sqgrasp::sim {
namespace {

// Scenes (GIGA): packed objects upright without overlapping footprints,
// pile objects dropped from 0.2 m into a box around the middle third.
constexpr double kPackedGap_m = 0.004;
constexpr int kPlacementAttempts = 200;
constexpr double kDropHeight_m = 0.2;
constexpr double kDropHalfRange_m = 0.05;
constexpr double kDropClearance_m = 0.01;
constexpr double kDropTimeout_s = 1.0;

// A scene that makes MuJoCo unstable is drawn again, from these seeds.
constexpr int kGenerateAttempts = 3;
std::uint64_t DerivedSeed(std::uint64_t seed, int attempt) {
  return attempt == 0 ? seed : seed ^ (0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(attempt));
}

// Lowest z of the object's collision vertices in W when posed by R_WO (m,
// relative to the origin of O).
double LowestPoint(const ObjectType& type, const Eigen::Matrix3d& R_WO) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const TriangleMesh& part : type.collision_parts) {
    for (const Eigen::Vector3d& v : part.vertices) lowest = std::min(lowest, (R_WO * v).z());
  }
  return lowest;
}

// An oriented rectangle in the table plane: centre, unit axis u (v = u
// turned by 90°) and half extents.
struct Footprint {
  Eigen::Vector2d center;
  Eigen::Vector2d u;
  Eigen::Vector2d half;
};

bool Overlap(const Footprint& a, const Footprint& b, double gap) {
  // Separating axis test on the four edge normals.
  const auto perp = [](const Eigen::Vector2d& u) { return Eigen::Vector2d(-u.y(), u.x()); };
  const Eigen::Vector2d d = b.center - a.center;
  const std::array<Eigen::Vector2d, 4> axes = {a.u, perp(a.u), b.u, perp(b.u)};
  for (const Eigen::Vector2d& axis : axes) {
    const double ra =
        a.half.x() * std::abs(axis.dot(a.u)) + a.half.y() * std::abs(axis.dot(perp(a.u)));
    const double rb =
        b.half.x() * std::abs(axis.dot(b.u)) + b.half.y() * std::abs(axis.dot(perp(b.u)));
    if (std::abs(axis.dot(d)) > ra + rb + gap) return false;
  }
  return true;
}

// Uniform random rotation (Shoemake 1992).
Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double u1 = unit(rng);
  const double u2 = unit(rng);
  const double u3 = unit(rng);
  const double a = std::sqrt(1.0 - u1);
  const double b = std::sqrt(u1);
  const Eigen::Quaterniond q(b * std::cos(2.0 * kPi * u3), a * std::sin(2.0 * kPi * u2),
                             a * std::cos(2.0 * kPi * u2), b * std::sin(2.0 * kPi * u3));
  return q.normalized().toRotationMatrix();
}

// `count` objects drawn from `set` with replacement, each scaled by a factor
// drawn from the scenario's range.
std::vector<ObjectType> DrawObjects(const std::vector<ObjectType>& set, Scenario scenario,
                                    int count, std::mt19937_64& rng) {
  std::uniform_int_distribution<std::size_t> pick(0, set.size() - 1);
  const ScaleRange scales = ScenarioScales(scenario);
  std::uniform_real_distribution<double> scale(scales.min, scales.max);
  std::vector<ObjectType> drawn;
  for (int i = 0; i < count; ++i) {
    const std::size_t type = pick(rng);
    drawn.push_back(set[type].Scaled(scale(rng)));
  }
  return drawn;
}

// Tries kPlacementAttempts random yaws and places for `type` standing
// upright, its footprint (the oriented xy bounding rectangle of its
// collision parts) inside the workspace and kPackedGap_m from every one in
// `footprints`. On success appends its footprint and returns true with X_WO.
bool PlaceUpright(const ObjectType& type, std::mt19937_64& rng, std::vector<Footprint>* footprints,
                  Eigen::Isometry3d* X_WO) {
  std::uniform_real_distribution<double> yaw(0.0, 2.0 * kPi);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::Vector2d lo(INFINITY, INFINITY);
  Eigen::Vector2d hi(-INFINITY, -INFINITY);
  for (const TriangleMesh& part : type.collision_parts) {
    for (const Eigen::Vector3d& v : part.vertices) {
      lo = lo.cwiseMin(v.head<2>());
      hi = hi.cwiseMax(v.head<2>());
    }
  }
  const Eigen::Vector2d center_O = 0.5 * (lo + hi);
  const Eigen::Vector2d half = 0.5 * (hi - lo);
  for (int attempt = 0; attempt < kPlacementAttempts; ++attempt) {
    const double angle = yaw(rng);
    const Eigen::Rotation2Dd R(angle);
    const Eigen::Vector2d u = R * Eigen::Vector2d::UnitX();
    // Half extents of the turned rectangle's axis-aligned box.
    const Eigen::Vector2d reach(std::abs(u.x()) * half.x() + std::abs(u.y()) * half.y(),
                                std::abs(u.y()) * half.x() + std::abs(u.x()) * half.y());
    const Eigen::Vector2d room = (Eigen::Vector2d::Constant(internal::kWorkspaceHalf_m) - reach)
                                     .cwiseMax(Eigen::Vector2d::Zero());
    const Eigen::Vector2d center(unit(rng) * room.x(), unit(rng) * room.y());
    const Footprint footprint{center, u, half};
    bool free = true;
    for (const Footprint& other : *footprints)
      free = free && !Overlap(footprint, other, kPackedGap_m);
    if (!free) continue;
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector2d origin = center - R * center_O;
    X.translation() = Eigen::Vector3d(origin.x(), origin.y(), -LowestPoint(type, X.linear()));
    footprints->push_back(footprint);
    *X_WO = X;
    return true;
  }
  return false;
}

}  // namespace

ScaleRange ScenarioScales(Scenario scenario) {
  return scenario == Scenario::kPacked ? ScaleRange{0.7, 0.9} : ScaleRange{0.8, 1.0};
}

std::vector<ObjectType> ObjectsThatFit(const std::vector<ObjectType>& set, Scenario scenario,
                                       double max_width_m, std::vector<std::string>* excluded) {
  if (!std::isfinite(max_width_m) || max_width_m <= 0.0) {
    throw std::invalid_argument("ObjectsThatFit(): max_width_m is " + std::to_string(max_width_m) +
                                "; it must be positive (the hand's maximum opening).");
  }
  const double largest = ScenarioScales(scenario).max;
  std::vector<ObjectType> kept;
  for (const ObjectType& type : set) {
    if (largest * NarrowestFootprintWidth(type) <= max_width_m) {
      kept.push_back(type);
    } else if (excluded != nullptr) {
      excluded->push_back(type.name);
    }
  }
  return kept;
}

std::unique_ptr<SimWorld> SimWorld::Generate(Scenario scenario, const std::vector<ObjectType>& set,
                                             int count, std::uint64_t seed,
                                             const PhysicsOptions& options) {
  options.Validate();
  if (set.empty()) {
    throw std::invalid_argument(
        "SimWorld::Generate(): the object set is empty; load one with "
        "LoadObjectSet() or use PrimitiveObjectSet().");
  }
  if (count < 0) {
    throw std::invalid_argument("SimWorld::Generate(): count is " + std::to_string(count) +
                                "; it must be >= 0.");
  }
  for (std::size_t i = 0; i < set.size(); ++i) internal::CheckObject(set[i], static_cast<int>(i));
  for (int attempt = 0;; ++attempt) {
    try {
      return GenerateOnce(scenario, set, count, DerivedSeed(seed, attempt), options);
    } catch (const internal::SimulationUnstable&) {
      if (attempt + 1 == kGenerateAttempts) throw;
    }
  }
}

std::unique_ptr<SimWorld> SimWorld::GenerateOnce(Scenario scenario,
                                                 const std::vector<ObjectType>& set, int count,
                                                 std::uint64_t seed,
                                                 const PhysicsOptions& options) {
  std::mt19937_64 rng(seed);
  std::vector<ObjectType> drawn = DrawObjects(set, scenario, count, rng);
  std::unique_ptr<Impl> impl;
  if (scenario == Scenario::kPacked) {
    // Upright, random yaw, apart; an object that finds no free place is left out.
    std::vector<ObjectType> placed;
    std::vector<Eigen::Isometry3d> poses;
    std::vector<Footprint> footprints;
    for (const ObjectType& type : drawn) {
      Eigen::Isometry3d X_WO;
      if (!PlaceUpright(type, rng, &footprints, &X_WO)) continue;
      poses.push_back(X_WO);
      placed.push_back(type);
    }
    impl = std::make_unique<Impl>(std::move(placed), poses, options, /*walls=*/false);
  } else {
    // Every object parked, then dropped one by one into the box; the walls
    // then go and all settle.
    std::vector<Eigen::Isometry3d> parking(drawn.size(), Eigen::Isometry3d::Identity());
    for (std::size_t i = 0; i < drawn.size(); ++i) {
      parking[i].translation() = internal::ParkingSpot(i);
    }
    impl = std::make_unique<Impl>(std::move(drawn), parking, options, /*walls=*/true);
    impl->DropPile(&rng);
    impl->RemoveWalls();
  }
  std::unique_ptr<SimWorld> world(new SimWorld(std::move(impl)));
  world->Settle();
  return world;
}

void SimWorld::Impl::DropPile(std::mt19937_64* rng) {
  // Random orientation, xy in the middle third, 0.2 m up or higher above the
  // pile.
  for (std::size_t i = 0; i < objects.size(); ++i) Park(static_cast<int>(i));
  std::uniform_real_distribution<double> drop_xy(-kDropHalfRange_m, kDropHalfRange_m);
  for (std::size_t i = 0; i < objects.size(); ++i) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = RandomRotation(*rng);
    const double x = drop_xy(*rng);
    const double y = drop_xy(*rng);
    // Top of what is already in the box.
    double top = 0.0;
    for (std::size_t j = 0; j < i; ++j) {
      const Eigen::Isometry3d X_WO = internal::FreePose(data->qpos + ids[j].qpos);
      top = std::max(top, X_WO.translation().z() - LowestPoint(objects[j], -X_WO.linear()));
    }
    const double lowest = LowestPoint(objects[i], X.linear());
    X.translation() =
        Eigen::Vector3d(x, y, std::max(kDropHeight_m, top + kDropClearance_m - lowest));
    Unpark(static_cast<int>(i), X);
    StepUntilRest(kDropTimeout_s);
  }
}

void SimWorld::Impl::RemoveWalls() {
  for (const int g : wall_geoms) {
    model->geom_contype[g] = 0;
    model->geom_conaffinity[g] = 0;
  }
}

}  // namespace sqgrasp::sim
