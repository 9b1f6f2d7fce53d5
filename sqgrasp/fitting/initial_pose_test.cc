#include "sqgrasp/fitting/initial_pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "sqgrasp/common/angles.h"

namespace sqgrasp {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

TEST(MinAreaRectangle, RecoversRotatedRectangleExactly) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1, 1), angle(-kPi, kPi);
  for (int trial = 0; trial < 50; ++trial) {
    const double theta = angle(rng);
    const Vector2d axis(std::cos(theta), std::sin(theta)), perp(-axis.y(), axis.x());
    const Vector2d half(0.03 + 0.05 * std::abs(u(rng)), 0.02 + 0.05 * std::abs(u(rng)));
    const Vector2d center(u(rng), u(rng));
    std::vector<Vector2d> points;
    for (int s : {-1, 1})
      for (int t : {-1, 1}) points.push_back(center + s * half.x() * axis + t * half.y() * perp);
    for (int i = 0; i < 100; ++i)  // interior points do not matter
      points.push_back(center + u(rng) * half.x() * axis + u(rng) * half.y() * perp);
    const Rectangle2d rect = MinAreaRectangle(points);
    EXPECT_NEAR(rect.Area(), 4 * half.prod(), 1e-12);
    EXPECT_LT((rect.center - center).norm(), 1e-12);
    // The found side is parallel to one of the true sides.
    EXPECT_NEAR(std::max(std::abs(rect.axis.dot(axis)), std::abs(rect.axis.dot(perp))), 1.0, 1e-9);
  }
  EXPECT_THROW(MinAreaRectangle({}), std::invalid_argument);
  // Degenerate input: a single point gives a zero rectangle at that point.
  EXPECT_EQ(MinAreaRectangle({Vector2d(2, 3)}).center, Vector2d(2, 3));
}

TEST(TableAlignedBox, FitsCornersOfABoxOnATiltedTable) {
  const Vector3d n = Vector3d(0.1, -0.7, 0.7).normalized();
  const Plane table(n, -0.5);
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), n).toRotationMatrix() *
      Eigen::AngleAxisd(0.4, Vector3d::UnitZ()).toRotationMatrix();
  const Vector3d half(0.04, 0.03, 0.05);
  const Vector3d center = table.Project(Vector3d(0.1, 0.2, 0.3)) + half.z() * n;
  std::vector<Vector3d> points;
  for (int s : {-1, 1})
    for (int t : {-1, 1})
      for (int w : {-1, 1}) points.push_back(center + R * Vector3d(s, t, w).cwiseProduct(half));
  const OrientedBox box = TableAlignedBox(points, table, 0.0);
  EXPECT_LT((box.X_WB.translation() - center).norm(), 1e-9);
  EXPECT_LT((box.X_WB.linear().col(2) - n).norm(), 1e-12);
  EXPECT_NEAR(box.half_extents.z(), half.z(), 1e-9);
  EXPECT_NEAR(box.half_extents.head<2>().prod(), half.head<2>().prod(), 1e-9);
  EXPECT_NEAR(box.X_WB.linear().determinant(), 1.0, 1e-12);
}

TEST(PcaBox, AlignsWithElongatedCloud) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  std::vector<Vector3d> points;
  for (int i = 0; i < 2000; ++i)
    points.push_back(Vector3d(1, 2, 3) + R * Vector3d(0.01 * u(rng), 0.03 * u(rng), 0.1 * u(rng)));
  const OrientedBox box = PcaBox(points);
  // Axes sorted by increasing variance: the last is the long one.
  EXPECT_NEAR(std::abs(box.X_WB.linear().col(2).dot(R.col(2))), 1.0, 1e-3);
  EXPECT_NEAR(box.half_extents.z(), 0.1, 2e-3);
  EXPECT_NEAR(box.X_WB.linear().determinant(), 1.0, 1e-9);
  EXPECT_LT((box.X_WB.translation() - Vector3d(1, 2, 3)).norm(), 3e-3);
}

}  // namespace
}  // namespace sqgrasp
