#include "sqgrasp/fitting/initial_pose.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sqgrasp {
namespace {

// Any unit vector perpendicular to n.
Eigen::Vector3d Perpendicular(const Eigen::Vector3d& n) {
  const Eigen::Vector3d helper =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return n.cross(helper).normalized();
}

}  // namespace

Rectangle2d MinAreaRectangle(const std::vector<Eigen::Vector2d>& points) {
  if (points.empty()) {
    throw std::invalid_argument("MinAreaRectangle(): no points; pass at least one point.");
  }
  const std::vector<Eigen::Vector2d> hull = ConvexHull2d(points);
  Rectangle2d best;
  best.center = hull.front();
  double best_area = std::numeric_limits<double>::infinity();
  const size_t n = hull.size();
  // Caliper directions: every hull edge (or the x axis for degenerate input).
  std::vector<Eigen::Vector2d> directions;
  for (size_t i = 0; i < n && n >= 2; ++i) {
    const Eigen::Vector2d edge = hull[(i + 1) % n] - hull[i];
    if (edge.norm() > 0) directions.push_back(edge.normalized());
  }
  if (directions.empty()) directions.push_back(Eigen::Vector2d::UnitX());
  for (const Eigen::Vector2d& u : directions) {
    const Eigen::Vector2d v(-u.y(), u.x());
    double lo_u = 1e300, hi_u = -1e300, lo_v = 1e300, hi_v = -1e300;
    for (const auto& p : hull) {
      lo_u = std::min(lo_u, p.dot(u));
      hi_u = std::max(hi_u, p.dot(u));
      lo_v = std::min(lo_v, p.dot(v));
      hi_v = std::max(hi_v, p.dot(v));
    }
    const double area = (hi_u - lo_u) * (hi_v - lo_v);
    if (area < best_area) {
      best_area = area;
      best.axis = u;
      best.half_extents = Eigen::Vector2d(0.5 * (hi_u - lo_u), 0.5 * (hi_v - lo_v));
      best.center = 0.5 * (lo_u + hi_u) * u + 0.5 * (lo_v + hi_v) * v;
    }
  }
  return best;
}

OrientedBox TableAlignedBox(const std::vector<Eigen::Vector3d>& points_W, const Plane& table_W,
                            double bottom, double top_quantile) {
  const Eigen::Vector3d n = table_W.normal();
  const Eigen::Vector3d ex = Perpendicular(n);
  const Eigen::Vector3d ey = n.cross(ex);
  const Eigen::Vector3d origin = -table_W.offset() * n;  // a point on the plane
  std::vector<Eigen::Vector2d> footprint;
  std::vector<double> heights;
  footprint.reserve(points_W.size());
  heights.reserve(points_W.size());
  for (const auto& p : points_W) {
    footprint.emplace_back((p - origin).dot(ex), (p - origin).dot(ey));
    heights.push_back(table_W.SignedDistance(p));
  }
  const Rectangle2d rect = MinAreaRectangle(footprint);
  size_t top_index = static_cast<size_t>(
      std::clamp(top_quantile, 0.0, 1.0) * static_cast<double>(heights.size() - 1) + 0.5);
  std::nth_element(heights.begin(), heights.begin() + top_index, heights.end());
  const double top = std::max(heights[top_index], bottom + 1e-4);

  OrientedBox box;
  const Eigen::Vector3d axis_x = rect.axis.x() * ex + rect.axis.y() * ey;
  box.X_WB.linear().col(0) = axis_x;
  box.X_WB.linear().col(1) = n.cross(axis_x);
  box.X_WB.linear().col(2) = n;
  box.X_WB.translation() =
      origin + rect.center.x() * ex + rect.center.y() * ey + 0.5 * (bottom + top) * n;
  box.half_extents =
      Eigen::Vector3d(rect.half_extents.x(), rect.half_extents.y(), 0.5 * (top - bottom));
  return box;
}

OrientedBox PcaBox(const std::vector<Eigen::Vector3d>& points_W) {
  const PrincipalAxes pca = ComputePrincipalAxes(points_W);
  const Eigen::Vector3d& mean = pca.mean;
  Eigen::Matrix3d R = pca.axes;
  if (R.determinant() < 0) R.col(0) = -R.col(0);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (const auto& p : points_W) {
    const Eigen::Vector3d q = R.transpose() * (p - mean);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  OrientedBox box;
  box.X_WB.linear() = R;
  box.X_WB.translation() = mean + R * (0.5 * (lo + hi));
  box.half_extents = 0.5 * (hi - lo);
  return box;
}

}  // namespace sqgrasp
