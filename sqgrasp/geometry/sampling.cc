#include "sqgrasp/geometry/sampling.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sqgrasp/common/angles.h"

namespace sqgrasp {
namespace {

constexpr double kQuarterPi = kPi / 4;
/// Below this angle the end-point step of DESIGN.md §9 replaces the first-order step.
constexpr double kEndZoneRad = 0.1;
/// The chord of every step is solved to this relative accuracy.
constexpr double kChordTolerance = 1e-3;
constexpr int kMaxChordIterations = 8;
/// Guards against runaway loops for absurdly small spacings.
constexpr std::size_t kMaxAnglesPerQuadrant = 20'000'000;

/// A sample angle t of the first quadrant with its cosine and sine. Near
/// pi/2 the angle itself cannot resolve tiny offsets u = pi/2 − t, so the
/// samples of the mirrored sequence keep cos t = sin u exactly.
struct QuadrantAngle {
  double t;
  double c;
  double s;
};

/// Point (a cos^e t, b sin^e t) of the first quadrant, from cos t and sin t.
Eigen::Vector2d QuadrantPoint(double a, double b, double e, double c, double s) {
  return {a * std::pow(c, e), b * std::pow(s, e)};
}

/// Angles 0 = t_0 < t_1 < ... < pi/4 stepping from the end t = 0 of the
/// superellipse x = a cos^e t, y = b sin^e t, each chord about `spacing`.
/// The initial guess of each step is Pilu–Fisher's (thesis eq. 3.15, and
/// DESIGN.md §9 near t = 0); it is then corrected until the chord of eq. 3.14
/// matches the spacing, by a secant method on log chord versus log step.
std::vector<double> StepFromZero(double a, double b, double e, double spacing) {
  std::vector<double> angles{0.0};
  const auto chord = [&](double t0, double t1) {
    return (QuadrantPoint(a, b, e, std::cos(t1), std::sin(t1)) -
            QuadrantPoint(a, b, e, std::cos(t0), std::sin(t0)))
        .norm();
  };
  double t = 0.0;
  while (true) {
    double step;
    if (t < kEndZoneRad) {
      // Near t = 0, y = b t^e dominates the arc: b((t + dt)^e − t^e) = D.
      step = std::pow(spacing / b + std::pow(t, e), 1.0 / e) - t;
    } else {
      const double c = std::cos(t);
      const double s = std::sin(t);
      const double speed = e * std::sqrt(a * a * std::pow(c, 2 * e - 2) * s * s +
                                         b * b * std::pow(s, 2 * e - 2) * c * c);
      step = spacing / speed;
    }
    const double max_step = kHalfPi - t;
    if (!(step > 0.0) || !std::isfinite(step)) step = max_step;
    step = std::min(step, max_step);

    double log_step = std::log(step);
    double log_error = std::log(chord(t, t + step) / spacing);
    double prev_log_step = 0.0;
    double prev_log_error = 0.0;
    bool have_prev = false;
    for (int i = 0; i < kMaxChordIterations && std::abs(log_error) > kChordTolerance; ++i) {
      if (log_error < 0.0 && step >= max_step) break;  // The rest of the quadrant is shorter.
      double slope = 1.0;
      if (have_prev && log_step != prev_log_step) {
        slope = (log_error - prev_log_error) / (log_step - prev_log_step);
        if (!(slope > 0.05) || !std::isfinite(slope)) slope = 1.0;
      }
      const double change = std::clamp(-log_error / slope, -std::log(16.0), std::log(16.0));
      prev_log_step = log_step;
      prev_log_error = log_error;
      have_prev = true;
      step = std::min(step * std::exp(change), max_step);
      log_step = std::log(step);
      log_error = std::log(chord(t, t + step) / spacing);
    }
    double next = t + step;
    if (!(next > t)) next = std::nextafter(t, kHalfPi);
    if (next >= kQuarterPi) break;
    angles.push_back(next);
    t = next;
    if (angles.size() > kMaxAnglesPerQuadrant) {
      std::ostringstream msg;
      msg << "SuperellipseEqualDistanceAngles(): spacing " << spacing
          << " m is too small for semi-axes (" << a << ", " << b
          << "); use a spacing of at least 1e-7 times the semi-axes.";
      throw std::invalid_argument(msg.str());
    }
  }
  return angles;
}

void CheckSuperellipse(const char* function, double a, double b, double e, double spacing) {
  if (!(a > 0.0) || !(b > 0.0) || !std::isfinite(a) || !std::isfinite(b) || !(e > 0.0) ||
      !std::isfinite(e) || !(spacing > 0.0) || !std::isfinite(spacing)) {
    std::ostringstream msg;
    msg << function << ": semi-axes (" << a << ", " << b << "), exponent " << e << " and spacing "
        << spacing << " must all be positive and finite.";
    throw std::invalid_argument(msg.str());
  }
}

/// Equal-distance samples of the quadrant with accurate cosines and sines:
/// the sequence from t = 0 and the mirrored one from t = pi/2 (the same
/// superellipse with a and b swapped, in u = pi/2 − t), merged near pi/4.
std::vector<QuadrantAngle> EqualDistanceQuadrant(double a, double b, double e, double spacing) {
  const std::vector<double> up = StepFromZero(a, b, e, spacing);
  const std::vector<double> down = StepFromZero(b, a, e, spacing);

  std::vector<QuadrantAngle> out;
  out.reserve(up.size() + down.size() + 1);
  for (double t : up) out.push_back({t, std::cos(t), std::sin(t)});
  std::vector<QuadrantAngle> tail;
  tail.reserve(down.size());
  for (auto it = down.rbegin(); it != down.rend(); ++it) {
    tail.push_back({kHalfPi - *it, std::sin(*it), std::cos(*it)});
  }

  // Junction: the two sequences stop within one step of pi/4 from either side.
  const QuadrantAngle& lo = out.back();
  const QuadrantAngle& hi = tail.front();
  const double gap =
      (QuadrantPoint(a, b, e, hi.c, hi.s) - QuadrantPoint(a, b, e, lo.c, lo.s)).norm();
  const double mid = 0.5 * (lo.t + hi.t);
  const QuadrantAngle middle{mid, std::cos(mid), std::sin(mid)};
  const bool lo_is_end = out.size() == 1;
  const bool hi_is_end = tail.size() == 1;
  if (gap > 1.5 * spacing) {
    out.push_back(middle);
  } else if (gap < 0.5 * spacing && !(lo_is_end && hi_is_end)) {
    if (lo_is_end) {
      tail.erase(tail.begin());
    } else if (hi_is_end) {
      out.pop_back();
    } else {
      out.back() = middle;
      tail.erase(tail.begin());
    }
  }
  out.insert(out.end(), tail.begin(), tail.end());
  return out;
}

/// Canonical point from the cosines and sines of eta and omega in the first
/// octant, with the octant's signs.
Eigen::Vector3d OctantPoint(const Superquadric& sq, const QuadrantAngle& eta,
                            const QuadrantAngle& omega, double sx, double sy, double sz) {
  const double ce = std::pow(eta.c, sq.e1());
  return {sx * sq.a1() * ce * std::pow(omega.c, sq.e2()),
          sy * sq.a2() * ce * std::pow(omega.s, sq.e2()), sz * sq.a3() * std::pow(eta.s, sq.e1())};
}

[[noreturn]] void ThrowTooManyPoints(double spacing_m, int max_points) {
  std::ostringstream msg;
  msg << "SampleEqualDistance(): spacing " << spacing_m << " m gives more than " << max_points
      << " points; use a larger spacing or raise max_points.";
  throw std::invalid_argument(msg.str());
}

}  // namespace

std::vector<Eigen::Vector3d> SampleParametric(const Superquadric& sq, int n_eta, int n_omega) {
  if (n_eta < 2 || n_omega < 3) {
    std::ostringstream msg;
    msg << "SampleParametric(): n_eta = " << n_eta << ", n_omega = " << n_omega
        << "; at least 2 latitudes and 3 longitudes are needed.";
    throw std::invalid_argument(msg.str());
  }
  std::vector<Eigen::Vector3d> points;
  points.reserve(2 + static_cast<std::size_t>(n_eta - 2) * n_omega);
  // The poles are exact single points: cos(±pi/2) is not exactly 0 in floating point.
  points.push_back(sq.X_WO() * Eigen::Vector3d(0, 0, -sq.a3()));
  for (int i = 1; i + 1 < n_eta; ++i) {
    const double eta = -kHalfPi + kPi * i / (n_eta - 1);
    for (int j = 0; j < n_omega; ++j) {
      points.push_back(sq.SurfacePoint(eta, -kPi + 2 * kPi * j / n_omega));
    }
  }
  points.push_back(sq.X_WO() * Eigen::Vector3d(0, 0, sq.a3()));
  return points;
}

std::vector<double> SuperellipseEqualDistanceAngles(double a, double b, double e, double spacing) {
  CheckSuperellipse("SuperellipseEqualDistanceAngles()", a, b, e, spacing);
  const std::vector<QuadrantAngle> samples = EqualDistanceQuadrant(a, b, e, spacing);
  std::vector<double> angles;
  angles.reserve(samples.size());
  for (const QuadrantAngle& sample : samples) {
    // Offsets from pi/2 below its rounding collapse into pi/2 itself.
    if (angles.empty() || sample.t > angles.back()) angles.push_back(sample.t);
  }
  angles.back() = kHalfPi;
  return angles;
}

std::vector<Eigen::Vector3d> SampleEqualDistance(const Superquadric& sq, double spacing_m,
                                                 int max_points) {
  if (!(spacing_m > 0.0) || !std::isfinite(spacing_m)) {
    std::ostringstream msg;
    msg << "SampleEqualDistance(): spacing " << spacing_m << " m must be positive and finite.";
    throw std::invalid_argument(msg.str());
  }
  // Cheap early rejection: the solid contains the octahedron on its six
  // vertices, whose area bounds the surface area, and so the count, from below.
  const double a1 = sq.a1();
  const double a2 = sq.a2();
  const double a3 = sq.a3();
  const double octahedron_area =
      4.0 * std::sqrt(a1 * a1 * a2 * a2 + a2 * a2 * a3 * a3 + a1 * a1 * a3 * a3);
  if (octahedron_area / (spacing_m * spacing_m) > 4.0 * max_points) {
    ThrowTooManyPoints(spacing_m, max_points);
  }

  // Latitudes from the meridian superellipse of the wider cross-section, then
  // each ring sampled as the xy superellipse scaled by cos^e1(eta).
  const std::vector<QuadrantAngle> etas =
      EqualDistanceQuadrant(std::max(a1, a2), a3, sq.e1(), spacing_m);
  std::vector<Eigen::Vector3d> points_O;
  const auto add = [&](const Eigen::Vector3d& p) {
    if (points_O.size() >= static_cast<std::size_t>(max_points)) {
      ThrowTooManyPoints(spacing_m, max_points);
    }
    points_O.push_back(p);
  };
  for (const QuadrantAngle& eta : etas) {
    const bool equator = eta.s == 0.0;
    const bool pole = eta.c == 0.0;
    const int num_z = equator ? 1 : 2;
    if (pole) {
      add({0, 0, a3});
      add({0, 0, -a3});
      continue;
    }
    const double scale = std::pow(eta.c, sq.e1());
    const std::vector<QuadrantAngle> omegas =
        EqualDistanceQuadrant(a1 * scale, a2 * scale, sq.e2(), spacing_m);
    for (int iz = 0; iz < num_z; ++iz) {
      const double sz = iz == 0 ? 1.0 : -1.0;
      for (const QuadrantAngle& omega : omegas) {
        // On the planes x = 0 or y = 0 a sign flip would repeat the point.
        const int num_x = omega.c == 0.0 ? 1 : 2;
        const int num_y = omega.s == 0.0 ? 1 : 2;
        for (int ix = 0; ix < num_x; ++ix) {
          for (int iy = 0; iy < num_y; ++iy) {
            add(OctantPoint(sq, eta, omega, ix == 0 ? 1.0 : -1.0, iy == 0 ? 1.0 : -1.0, sz));
          }
        }
      }
    }
  }
  std::vector<Eigen::Vector3d> points_W;
  points_W.reserve(points_O.size());
  for (const Eigen::Vector3d& p_O : points_O) points_W.push_back(sq.X_WO() * p_O);
  return points_W;
}

}  // namespace sqgrasp
