#include "sqgrasp/synthetic/clutter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "sqgrasp/common/angles.h"

namespace sqgrasp {
namespace {

// Radius of the circle around the centre that holds the footprint: the
// largest support over 64 horizontal directions, grown by the largest
// shortfall between them (1 - cos(π/64) ≈ 0.12 %).
double FootprintRadius(const Superquadric& sq) {
  constexpr int kDirections = 64;
  double radius = 0.0;
  for (int k = 0; k < kDirections; ++k) {
    const double a = 2.0 * kPi * k / kDirections;
    const Eigen::Vector3d u(std::cos(a), std::sin(a), 0.0);
    radius = std::max(radius, sq.Support(u) - u.dot(sq.center_W()));
  }
  return radius / std::cos(kPi / kDirections);
}

}  // namespace

std::vector<Superquadric> RandomClutter(std::mt19937_64& rng, const ClutterOptions& options) {
  const auto fail = [](const std::string& field, double value, const std::string& rule) {
    throw std::invalid_argument("RandomClutter(): " + field + " = " + std::to_string(value) +
                                "; it must be " + rule + ".");
  };
  if (options.num_objects < 1) fail("num_objects", options.num_objects, ">= 1");
  if (options.candidates < 1) fail("candidates", options.candidates, ">= 1");
  if (!(options.min_gap_m >= 0.0) || !std::isfinite(options.min_gap_m))
    fail("min_gap_m", options.min_gap_m, ">= 0 and finite");
  if (!(options.max_gap_m >= options.min_gap_m) || !std::isfinite(options.max_gap_m))
    fail("max_gap_m", options.max_gap_m, "finite and at least min_gap_m");
  std::uniform_real_distribution<double> gap(options.min_gap_m, options.max_gap_m);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::vector<Superquadric> placed;
  std::vector<double> radii;
  for (int k = 0; k < options.num_objects; ++k) {
    const Superquadric shape = RandomRestingSuperquadric(rng, options.shape);
    const double radius = FootprintRadius(shape);
    Eigen::Vector2d best = Eigen::Vector2d::Zero();
    double best_norm = std::numeric_limits<double>::infinity();
    if (!placed.empty()) {
      // Candidates: touching (plus a gap) one placed object at a random angle.
      std::uniform_int_distribution<size_t> pick(0, placed.size() - 1);
      for (int c = 0; c < options.candidates; ++c) {
        const size_t j = pick(rng);
        const double a = angle(rng);
        const Eigen::Vector2d p =
            placed[j].center_W().head<2>() +
            (radii[j] + radius + gap(rng)) * Eigen::Vector2d(std::cos(a), std::sin(a));
        bool free = true;
        for (size_t i = 0; i < placed.size() && free; ++i) {
          free = (p - placed[i].center_W().head<2>()).norm() >=
                 radii[i] + radius + options.min_gap_m - 1e-12;
        }
        if (free && p.norm() < best_norm) {
          best_norm = p.norm();
          best = p;
        }
      }
      if (!std::isfinite(best_norm)) continue;  // no room found: fewer objects
    }
    Eigen::Isometry3d X_WO = shape.X_WO();
    X_WO.translation().head<2>() = best;
    placed.push_back(shape.WithPose(X_WO));
    radii.push_back(radius);
  }
  return placed;
}

}  // namespace sqgrasp
