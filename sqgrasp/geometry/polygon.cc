#include "sqgrasp/geometry/polygon.h"

#include <algorithm>

namespace sqgrasp {
namespace {

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

std::vector<Eigen::Vector2d> ConvexHull2d(std::vector<Eigen::Vector2d> points) {
  // Akl-Toussaint: points strictly inside the quadrilateral of the extreme
  // points along x + y, x - y and their negatives cannot be hull vertices;
  // dropping them first leaves little to sort for a dense, filled patch (a
  // table of 30k cells).
  if (points.size() > 64) {
    size_t i0 = 0, i1 = 0, i2 = 0, i3 = 0;
    for (size_t i = 1; i < points.size(); ++i) {
      const Eigen::Vector2d& p = points[i];
      if (p.x() + p.y() < points[i0].x() + points[i0].y()) i0 = i;
      if (p.x() - p.y() > points[i1].x() - points[i1].y()) i1 = i;
      if (p.x() + p.y() > points[i2].x() + points[i2].y()) i2 = i;
      if (p.x() - p.y() < points[i3].x() - points[i3].y()) i3 = i;
    }
    const Eigen::Vector2d quad[4] = {points[i0], points[i1], points[i2], points[i3]};
    const auto strictly_inside = [&quad](const Eigen::Vector2d& p) {
      for (int k = 0; k < 4; ++k) {
        if (Cross(quad[k], quad[(k + 1) % 4], p) <= 0) return false;
      }
      return true;
    };
    points.erase(std::remove_if(points.begin(), points.end(), strictly_inside), points.end());
  }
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
