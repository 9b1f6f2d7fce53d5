#include "sqgrasp/geometry/raycast.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace sqgrasp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// 1/phi, the golden-section ratio.
constexpr double kInvGolden = 0.61803398874989484820;
/// Searches stop when the bracket is this short, metres.
constexpr double kBracketTolerance_m = 1e-12;
constexpr int kMaxIterations = 200;

/// The ray in O restricted to the solid's canonical box (slightly grown so
/// that rays grazing a face are not lost): [t_lo, t_hi], or false on a miss.
bool ClipToBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& half,
               double* t_lo, double* t_hi) {
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) {
      if (std::abs(o[i]) > half[i]) return false;
      continue;
    }
    const double ta = (-half[i] - o[i]) / d[i];
    const double tb = (half[i] - o[i]) / d[i];
    *t_lo = std::max(*t_lo, std::min(ta, tb));
    *t_hi = std::min(*t_hi, std::max(ta, tb));
  }
  return *t_lo <= *t_hi;
}

/// Bisection for the crossing of log F = 0 between `outside` (log F > 0) and
/// `inside` (log F <= 0); returns the inside end of the final bracket.
template <typename LogF>
double Bisect(const LogF& log_f, double outside, double inside, double tolerance) {
  for (int i = 0; i < kMaxIterations && std::abs(inside - outside) > tolerance; ++i) {
    const double mid = 0.5 * (outside + inside);
    if (mid == outside || mid == inside) break;
    if (log_f(mid) > 0.0) {
      outside = mid;
    } else {
      inside = mid;
    }
  }
  return inside;
}

}  // namespace

// Along the ray the gauge F^(e1/2) is convex (it is homogeneous of degree 1
// with a convex unit ball for e1, e2 <= 2), so log F, a monotone function of
// it, is unimodal: golden-section search finds a point inside the solid if
// there is one, and the entry is then the only crossing before it.
std::optional<double> IntersectRay(const Superquadric& sq, const Eigen::Vector3d& origin_W,
                                   const Eigen::Vector3d& direction_W, double t_min) {
  if (!origin_W.allFinite() || !direction_W.allFinite() || !std::isfinite(t_min)) {
    return std::nullopt;
  }
  const double speed = direction_W.norm();
  if (!(speed > 0.0)) return std::nullopt;
  const Eigen::Isometry3d X_OW = sq.X_WO().inverse(Eigen::Isometry);
  const Eigen::Vector3d o = X_OW * origin_W;
  const Eigen::Vector3d d = X_OW.linear() * direction_W;
  const Eigen::Vector3d half = sq.semi_axes() * (1.0 + 1e-9);

  double t_lo = t_min;
  double t_hi = kInf;
  if (!ClipToBox(o, d, half, &t_lo, &t_hi)) return std::nullopt;
  const auto log_f = [&](double t) { return sq.LogInsideOutsideO(o + t * d); };
  const double tolerance = kBracketTolerance_m / speed;

  if (log_f(t_lo) <= 0.0 && t_lo == t_min) {
    // Starting inside: the first crossing is the exit; the box end is outside.
    // On the surface and leaving, there is no crossing after t_min.
    const double t_exit = Bisect(log_f, t_hi, t_lo, tolerance);
    if (!(t_exit > t_min)) return std::nullopt;
    return t_exit;
  }

  double a = t_lo;
  double b = t_hi;
  double c = b - kInvGolden * (b - a);
  double e = a + kInvGolden * (b - a);
  double fc = log_f(c);
  double fe = log_f(e);
  double t_inside = kInf;
  for (int i = 0; i < kMaxIterations; ++i) {
    if (fc <= 0.0 || fe <= 0.0) {
      t_inside = fc <= 0.0 ? c : e;
      break;
    }
    if (b - a <= tolerance) break;
    if (fc < fe) {
      b = e;
      e = c;
      fe = fc;
      c = b - kInvGolden * (b - a);
      fc = log_f(c);
    } else {
      a = c;
      c = e;
      fc = fe;
      e = a + kInvGolden * (b - a);
      fe = log_f(e);
    }
  }
  if (t_inside == kInf) return std::nullopt;
  return Bisect(log_f, t_lo, t_inside, tolerance);
}

std::optional<double> IntersectRay(const Plane& plane, const Eigen::Vector3d& origin_W,
                                   const Eigen::Vector3d& direction_W, double t_min) {
  const double along = plane.normal().dot(direction_W);
  if (!(std::abs(along) > 1e-12 * direction_W.norm())) return std::nullopt;
  const double t = -plane.SignedDistance(origin_W) / along;
  if (!(t > t_min) || !std::isfinite(t)) return std::nullopt;
  return t;
}

}  // namespace sqgrasp
