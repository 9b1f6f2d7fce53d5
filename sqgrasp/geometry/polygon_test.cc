#include "sqgrasp/geometry/polygon.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace sqgrasp {
namespace {

using Eigen::Vector2d;

TEST(ConvexHull2d, KeepsCornersDropsInteriorAndCollinearPoints) {
  std::vector<Vector2d> points = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.5, 0}, {0.2, 0.7}};
  const auto hull = ConvexHull2d(points);
  ASSERT_EQ(hull.size(), 4u);
  double area = 0;  // shoelace: positive for counter-clockwise
  for (size_t i = 0; i < hull.size(); ++i) {
    const Vector2d& a = hull[i];
    const Vector2d& b = hull[(i + 1) % hull.size()];
    area += a.x() * b.y() - b.x() * a.y();
  }
  EXPECT_NEAR(0.5 * area, 1.0, 1e-12);
}

TEST(ConvexPolygonContains, InsideOnEdgeAndOutside) {
  const auto square = ConvexHull2d({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  EXPECT_TRUE(ConvexPolygonContains(square, Vector2d(0.5, 0.5)));
  EXPECT_TRUE(ConvexPolygonContains(square, Vector2d(1.0, 0.5)));
  EXPECT_FALSE(ConvexPolygonContains(square, Vector2d(1.01, 0.5)));
  EXPECT_FALSE(ConvexPolygonContains(square, Vector2d(-0.5, -0.5)));
  EXPECT_FALSE(ConvexPolygonContains({{0, 0}, {1, 0}}, Vector2d(0.5, 0)));
}

TEST(ConvexHull2d, LargeInputsKeepExactlyTheHullVertices) {
  // Points in a disc plus the corners of a square around it: the hull is the
  // square. And a dense random cloud: every point lies inside its hull, and
  // every hull vertex is an input point.
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vector2d> points;
  for (int i = 0; i < 5000; ++i) points.emplace_back(u(rng), u(rng));
  const std::vector<Vector2d> hull = ConvexHull2d(points);
  ASSERT_GE(hull.size(), 3u);
  for (const Vector2d& p : points) ASSERT_TRUE(ConvexPolygonContains(hull, p));
  for (const Vector2d& v : hull) {
    EXPECT_NE(std::find(points.begin(), points.end(), v), points.end());
  }
  points.insert(points.end(), {{-2, -2}, {2, -2}, {2, 2}, {-2, 2}});
  EXPECT_EQ(ConvexHull2d(points).size(), 4u);
}

TEST(ConvexPolygonContains, AgreesWithEdgeByEdgeTestOnRandomHulls) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Vector2d> points;
    for (int i = 0; i < 40; ++i) points.emplace_back(gauss(rng), 0.5 * gauss(rng));
    const std::vector<Vector2d> hull = ConvexHull2d(points);
    for (int k = 0; k < 200; ++k) {
      const Vector2d p(2.0 * gauss(rng), gauss(rng));
      bool inside = true;
      for (size_t i = 0; i < hull.size(); ++i) {
        const Vector2d& a = hull[i];
        const Vector2d& b = hull[(i + 1) % hull.size()];
        inside &= (b - a).x() * (p - a).y() - (b - a).y() * (p - a).x() >= 0;
      }
      ASSERT_EQ(ConvexPolygonContains(hull, p), inside) << "trial " << trial << " point " << k;
    }
    for (const Vector2d& vertex : hull) EXPECT_TRUE(ConvexPolygonContains(hull, vertex));
  }
}

}  // namespace
}  // namespace sqgrasp
