#include "sqgrasp/geometry/polygon.h"

#include <algorithm>

namespace sqgrasp {
namespace {

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

std::vector<Eigen::Vector2d> ConvexHull2d(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  size_t k = 0;
  for (const auto& p : points) {  // lower hull
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper hull
    while (k >= lower && Cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return hull;
}

// O(log n): binary search for the wedge polygon[0], polygon[k], polygon[k+1]
// around p, then one edge test (segmentation tests every voxel cell of a
// scene against a table hull of dozens of vertices).
bool ConvexPolygonContains(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
  const size_t n = polygon.size();
  if (n < 3) return false;
  const Eigen::Vector2d& origin = polygon[0];
  if (Cross(origin, polygon[1], p) < 0 || Cross(origin, polygon[n - 1], p) > 0) return false;
  size_t lo = 1, hi = n - 1;
  while (hi - lo > 1) {
    const size_t mid = (lo + hi) / 2;
    if (Cross(origin, polygon[mid], p) >= 0) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return Cross(polygon[lo], polygon[lo + 1], p) >= 0;
}

}  // namespace sqgrasp
