#include "sqgrasp/synthetic/view.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/geometry/raycast.h"
#include "sqgrasp/synthetic/internal/camera_check.h"

namespace sqgrasp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// The first pass casts about this many rays across the larger image extent.
constexpr int kCoarseRaysAcross = 40;
/// The step is rescaled until the object hits are this close to the target.
constexpr double kCountTolerance = 0.05;
constexpr int kMaxStepRefinements = 8;
/// Guards against runaway grids (e.g. a huge target_points).
constexpr double kMaxRaysPerPass = 2e7;
/// Objects must lie at least this far in front of the camera, metres.
constexpr double kMinDepth_m = 1e-3;
constexpr int kNoHit = -3;

void CheckShapeOptions(const RandomShapeOptions& o) {
  const bool axes_ok = std::isfinite(o.min_semi_axis_m) && std::isfinite(o.max_semi_axis_m) &&
                       o.min_semi_axis_m >= kMinSemiAxis &&
                       o.min_semi_axis_m <= o.max_semi_axis_m && o.max_semi_axis_m <= kMaxSemiAxis;
  const bool exponents_ok = std::isfinite(o.min_exponent) && std::isfinite(o.max_exponent) &&
                            o.min_exponent >= kMinExponent && o.min_exponent <= o.max_exponent &&
                            o.max_exponent <= kMaxExponent;
  const bool fraction_ok = o.lying_fraction >= 0.0 && o.lying_fraction <= 1.0;
  if (axes_ok && exponents_ok && fraction_ok) return;
  std::ostringstream msg;
  msg << "RandomRestingSuperquadric(): semi-axes [" << o.min_semi_axis_m << ", "
      << o.max_semi_axis_m << "] m, exponents [" << o.min_exponent << ", " << o.max_exponent
      << "], lying_fraction " << o.lying_fraction << " are invalid; the ranges must be ordered "
      << "within [" << kMinSemiAxis << ", " << kMaxSemiAxis << "] m and [" << kMinExponent << ", "
      << kMaxExponent << "], the fraction within [0, 1].";
  throw std::invalid_argument(msg.str());
}

void CheckCameraOptions(const CameraPlacementOptions& o, const Eigen::Vector3d& target_W) {
  const bool distance_ok = std::isfinite(o.max_distance_m) && o.min_distance_m > 0.0 &&
                           o.min_distance_m <= o.max_distance_m;
  const bool elevation_ok = o.min_elevation_rad > 0.0 &&
                            o.min_elevation_rad <= o.max_elevation_rad &&
                            o.max_elevation_rad <= kPi / 2;
  if (distance_ok && elevation_ok && target_W.allFinite()) return;
  std::ostringstream msg;
  msg << "RandomCameraPose(): distance [" << o.min_distance_m << ", " << o.max_distance_m
      << "] m, elevation [" << o.min_elevation_rad << ", " << o.max_elevation_rad
      << "] rad are invalid; distances must be positive and ordered, elevations ordered within "
         "(0, pi/2], the target finite.";
  throw std::invalid_argument(msg.str());
}

void CheckViewOptions(const ViewOptions& o, const Eigen::Isometry3d& X_WC,
                      std::size_t num_objects) {
  std::ostringstream msg;
  msg << "RenderView(): ";
  if (num_objects == 0) {
    msg << "the object list is empty; pass at least one superquadric.";
  } else if (o.target_points < 1) {
    msg << "target_points = " << o.target_points << "; at least 1 is needed.";
  } else if (!(o.depth_noise_m >= 0.0) || !std::isfinite(o.depth_noise_m)) {
    msg << "depth_noise_m = " << o.depth_noise_m << " must be finite and non-negative.";
  } else if (!(o.outlier_fraction >= 0.0) || !std::isfinite(o.outlier_fraction)) {
    msg << "outlier_fraction = " << o.outlier_fraction << " must be finite and non-negative.";
  } else if (!(o.outlier_margin_m >= 0.0) || !std::isfinite(o.outlier_margin_m)) {
    msg << "outlier_margin_m = " << o.outlier_margin_m << " must be finite and non-negative.";
  } else if (!(o.table_margin_m >= 0.0) || !std::isfinite(o.table_margin_m)) {
    msg << "table_margin_m = " << o.table_margin_m << " must be finite and non-negative.";
  } else if (const std::string problem = internal::CameraPoseProblem(X_WC); !problem.empty()) {
    msg << problem;
  } else {
    return;
  }
  throw std::invalid_argument(msg.str());
}

Eigen::Matrix3d RotationZ(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

/// The scene in the camera frame, with what the ray caster needs.
struct Scene {
  std::vector<Superquadric> objects_C;
  std::vector<double> bounding_radius;
  Plane table_C;
  /// Footprint rectangles [x_min, x_max] x [y_min, y_max] in W, grown by the margin.
  std::vector<Eigen::Vector4d> footprints_W;
  Eigen::Isometry3d X_WC;
  bool include_table_points;
};

struct Hit {
  double range;
  int label;
  Eigen::Vector3d direction_C;
};

/// Nearest hit along a unit ray from the camera among all objects and the
/// table (z-buffer); kNoHit when nothing or only far table is hit.
Hit CastRay(const Scene& scene, const Eigen::Vector3d& dir_C) {
  Hit hit{kInf, kNoHit, dir_C};
  for (std::size_t k = 0; k < scene.objects_C.size(); ++k) {
    // Bounding-sphere rejection before the exact test.
    const Eigen::Vector3d c = scene.objects_C[k].center_W();
    const double along = c.dot(dir_C);
    const double radius = scene.bounding_radius[k];
    if ((c - along * dir_C).squaredNorm() > radius * radius || along - radius > hit.range) {
      continue;
    }
    const std::optional<double> t =
        IntersectRay(scene.objects_C[k], Eigen::Vector3d::Zero(), dir_C);
    if (t && *t < hit.range) hit = {*t, static_cast<int>(k), dir_C};
  }
  const std::optional<double> t_table = IntersectRay(scene.table_C, Eigen::Vector3d::Zero(), dir_C);
  if (t_table && *t_table < hit.range) {
    hit = {*t_table, -1, dir_C};
    bool keep = false;
    if (scene.include_table_points) {
      const Eigen::Vector3d p_W = scene.X_WC * (*t_table * dir_C);
      for (const Eigen::Vector4d& f : scene.footprints_W) {
        keep = keep || (p_W.x() >= f[0] && p_W.x() <= f[1] && p_W.y() >= f[2] && p_W.y() <= f[3]);
      }
    }
    if (!keep) hit.label = kNoHit;
  }
  return hit;
}

/// Image-plane window (u = x/z, v = y/z) that the grid covers.
struct Window {
  double u_center;
  double v_center;
  double u_half;
  double v_half;
};

/// Casts the grid u = u_c + i·step, v = v_c + j·step over the window.
std::vector<Hit> RenderGrid(const Scene& scene, const Window& window, double step) {
  const long long n_u = static_cast<long long>(std::floor(window.u_half / step)) + 1;
  const long long n_v = static_cast<long long>(std::floor(window.v_half / step)) + 1;
  if (static_cast<double>(2 * n_u + 1) * static_cast<double>(2 * n_v + 1) > kMaxRaysPerPass) {
    std::ostringstream msg;
    msg << "RenderView(): the ray grid would exceed " << kMaxRaysPerPass
        << " rays; lower target_points.";
    throw std::invalid_argument(msg.str());
  }
  std::vector<Hit> hits;
  for (long long j = -n_v; j <= n_v; ++j) {
    const double v = window.v_center + static_cast<double>(j) * step;
    for (long long i = -n_u; i <= n_u; ++i) {
      const double u = window.u_center + static_cast<double>(i) * step;
      const Hit hit = CastRay(scene, Eigen::Vector3d(u, v, 1.0).normalized());
      if (hit.label != kNoHit) hits.push_back(hit);
    }
  }
  return hits;
}

int CountObjectHits(const std::vector<Hit>& hits) {
  return static_cast<int>(
      std::count_if(hits.begin(), hits.end(), [](const Hit& h) { return h.label >= 0; }));
}

}  // namespace

Superquadric RandomRestingSuperquadric(std::mt19937_64& rng, const RandomShapeOptions& options) {
  CheckShapeOptions(options);
  std::uniform_real_distribution<double> axis(options.min_semi_axis_m, options.max_semi_axis_m);
  std::uniform_real_distribution<double> exponent(options.min_exponent, options.max_exponent);
  std::uniform_real_distribution<double> yaw(-kPi, kPi);
  std::bernoulli_distribution lying(options.lying_fraction);
  std::bernoulli_distribution x_vertical(0.5);

  const Eigen::Vector3d semi_axes(axis(rng), axis(rng), axis(rng));
  const double e1 = exponent(rng);
  const double e2 = exponent(rng);
  const bool is_lying = lying(rng);
  const bool is_x_vertical = x_vertical(rng);

  // Tilt O so that the chosen axis points up, then turn about the vertical.
  Eigen::Matrix3d R_tilt = Eigen::Matrix3d::Identity();
  double height = semi_axes.z();
  if (is_lying && is_x_vertical) {
    R_tilt = Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();  // x -> z
    height = semi_axes.x();
  } else if (is_lying) {
    R_tilt = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();  // y -> z
    height = semi_axes.y();
  }
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = RotationZ(yaw(rng)) * R_tilt;
  X_WO.translation() = Eigen::Vector3d(0.0, 0.0, height);
  return Superquadric(semi_axes, e1, e2, X_WO);
}

Superquadric StandingSuperquadric(double x, double y, const Eigen::Vector3d& semi_axes, double e1,
                                  double e2, double yaw) {
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = RotationZ(yaw);
  X_WO.translation() = Eigen::Vector3d(x, y, semi_axes.z());
  return Superquadric(semi_axes, e1, e2, X_WO);
}

Eigen::Isometry3d LookAtCamera(const Eigen::Vector3d& eye_W, const Eigen::Vector3d& target_W) {
  const Eigen::Vector3d forward = target_W - eye_W;
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ());
  if (!(right.norm() > 1e-9 * std::max(forward.norm(), 1.0))) {
    throw std::invalid_argument(
        "LookAtCamera(): the line of sight is zero or vertical; move the eye off the vertical "
        "through the target.");
  }
  const Eigen::Vector3d z_C = forward.normalized();
  const Eigen::Vector3d x_C = right.normalized();
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() << x_C, z_C.cross(x_C), z_C;
  X_WC.translation() = eye_W;
  return X_WC;
}

Eigen::Isometry3d RandomCameraPose(std::mt19937_64& rng, const Eigen::Vector3d& target_W,
                                   const CameraPlacementOptions& options) {
  CheckCameraOptions(options, target_W);
  std::uniform_real_distribution<double> distance(options.min_distance_m, options.max_distance_m);
  std::uniform_real_distribution<double> elevation(options.min_elevation_rad,
                                                   options.max_elevation_rad);
  std::uniform_real_distribution<double> azimuth(-kPi, kPi);
  const double d = distance(rng);
  const double el = elevation(rng);
  const double az = azimuth(rng);

  const Eigen::Vector3d back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                             std::sin(el));
  // +z looks at the target, +x is horizontal to the right, +y = z × x points down.
  const Eigen::Vector3d z_C = -back;
  const Eigen::Vector3d x_C(-std::sin(az), std::cos(az), 0.0);
  const Eigen::Vector3d y_C = z_C.cross(x_C);
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() << x_C, y_C, z_C;
  X_WC.translation() = target_W + d * back;
  return X_WC;
}

SyntheticView RenderView(const std::vector<Superquadric>& objects_W, const Eigen::Isometry3d& X_WC,
                         const ViewOptions& options, std::mt19937_64& rng) {
  CheckViewOptions(options, X_WC, objects_W.size());
  const Eigen::Isometry3d X_CW = X_WC.inverse(Eigen::Isometry);

  SyntheticView view;
  view.X_WC = X_WC;
  view.table_C = Plane(X_CW.linear() * Eigen::Vector3d::UnitZ(), X_WC.translation().z());
  Scene scene{{}, {}, view.table_C, {}, X_WC, options.include_table_points};

  // The window spans the projections of every object's oriented box corners
  // and, with table points, of the grown footprints.
  double u_min = kInf, u_max = -kInf, v_min = kInf, v_max = -kInf;
  const auto cover = [&](const Eigen::Vector3d& p_C) {
    u_min = std::min(u_min, p_C.x() / p_C.z());
    u_max = std::max(u_max, p_C.x() / p_C.z());
    v_min = std::min(v_min, p_C.y() / p_C.z());
    v_max = std::max(v_max, p_C.y() / p_C.z());
  };
  for (std::size_t k = 0; k < objects_W.size(); ++k) {
    const Superquadric& object_W = objects_W[k];
    const Superquadric object_C = object_W.WithPose(X_CW * object_W.X_WO());
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d s((corner & 1) ? 1.0 : -1.0, (corner & 2) ? 1.0 : -1.0,
                              (corner & 4) ? 1.0 : -1.0);
      const Eigen::Vector3d p_C = object_C.X_WO() * s.cwiseProduct(object_C.semi_axes()).eval();
      if (!(p_C.z() > kMinDepth_m)) {
        std::ostringstream msg;
        msg << "RenderView(): object " << k << " is not entirely in front of the camera; "
            << "place the camera so that it looks at the objects from a distance.";
        throw std::invalid_argument(msg.str());
      }
      cover(p_C);
    }
    const double m = options.table_margin_m;
    const Eigen::Vector4d footprint(-object_W.Support(-Eigen::Vector3d::UnitX()) - m,
                                    object_W.Support(Eigen::Vector3d::UnitX()) + m,
                                    -object_W.Support(-Eigen::Vector3d::UnitY()) - m,
                                    object_W.Support(Eigen::Vector3d::UnitY()) + m);
    scene.footprints_W.push_back(footprint);
    if (options.include_table_points) {
      for (int corner = 0; corner < 4; ++corner) {
        const Eigen::Vector3d p_C = X_CW * Eigen::Vector3d(footprint[(corner & 1) ? 1 : 0],
                                                           footprint[(corner & 2) ? 3 : 2], 0.0);
        if (p_C.z() > kMinDepth_m) cover(p_C);
      }
    }
    scene.objects_C.push_back(object_C);
    scene.bounding_radius.push_back(object_C.semi_axes().norm());
    view.objects_C.push_back(object_C);
  }
  const Window window{0.5 * (u_min + u_max), 0.5 * (v_min + v_max), 0.5 * (u_max - u_min),
                      0.5 * (v_max - v_min)};

  // Coarse pass, then rescale the step (hits scale as 1/step²) until the
  // object hits match the target.
  const double target = static_cast<double>(options.target_points);
  double step = 2.0 * std::max(window.u_half, window.v_half) / kCoarseRaysAcross;
  std::vector<Hit> hits = RenderGrid(scene, window, step);
  for (int i = 0; i < 3 && CountObjectHits(hits) == 0; ++i) {
    step /= 4.0;
    hits = RenderGrid(scene, window, step);
  }
  if (CountObjectHits(hits) > 0) {
    std::vector<Hit> best = hits;
    double best_error = std::abs(CountObjectHits(hits) - target);
    for (int i = 0; i < kMaxStepRefinements && best_error > kCountTolerance * target; ++i) {
      const int count = CountObjectHits(hits);
      if (count == 0) break;
      step *= std::sqrt(static_cast<double>(count) / target);
      hits = RenderGrid(scene, window, step);
      const double error = std::abs(CountObjectHits(hits) - target);
      if (error < best_error) {
        best_error = error;
        best = hits;
      }
    }
    hits = std::move(best);
  }

  // Depth noise along the ray, then the points in C.
  std::normal_distribution<double> noise(0.0, options.depth_noise_m);
  int num_object_points = 0;
  Eigen::Vector3d box_min = Eigen::Vector3d::Constant(kInf);
  Eigen::Vector3d box_max = Eigen::Vector3d::Constant(-kInf);
  view.points_C.reserve(hits.size());
  view.labels.reserve(hits.size());
  for (const Hit& hit : hits) {
    const double range = options.depth_noise_m > 0.0 ? hit.range + noise(rng) : hit.range;
    const Eigen::Vector3d p_C = range * hit.direction_C;
    view.points_C.push_back(p_C);
    view.labels.push_back(hit.label);
    if (hit.label >= 0) {
      ++num_object_points;
      box_min = box_min.cwiseMin(p_C);
      box_max = box_max.cwiseMax(p_C);
    }
  }

  // Outliers, uniform in the object points' box grown by the margin.
  const long long num_outliers = std::llround(options.outlier_fraction * num_object_points);
  if (num_outliers > 0) {
    box_min.array() -= options.outlier_margin_m;
    box_max.array() += options.outlier_margin_m;
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (long long i = 0; i < num_outliers; ++i) {
      Eigen::Vector3d p_C;
      for (int axis = 0; axis < 3; ++axis) {
        p_C[axis] = box_min[axis] + unit(rng) * (box_max[axis] - box_min[axis]);
      }
      view.points_C.push_back(p_C);
      view.labels.push_back(-2);
    }
  }
  return view;
}

}  // namespace sqgrasp
