#include "sqgrasp/geometry/principal_axes.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <stdexcept>

namespace sqgrasp {
namespace {

TEST(ComputePrincipalAxes, RecoversMeanSpreadAndAxesOfARotatedCloud) {
  // Uniform in a box with half-extents 1, 3, 2 (variances 1/3, 3, 4/3),
  // rotated and moved.
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(0.5, -1.0, 2.0);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 20000; ++i) {
    points.push_back(R * Eigen::Vector3d(u(rng), 3.0 * u(rng), 2.0 * u(rng)) + t);
  }
  const PrincipalAxes pca = ComputePrincipalAxes(points);
  EXPECT_LT((pca.mean - t).norm(), 0.05);
  EXPECT_NEAR(pca.variances(0), 1.0 / 3.0, 0.02);
  EXPECT_NEAR(pca.variances(1), 4.0 / 3.0, 0.05);
  EXPECT_NEAR(pca.variances(2), 3.0, 0.1);
  // Increasing variance: box x, then z, then y.
  EXPECT_GT(std::abs(pca.axes.col(0).dot(R.col(0))), 0.999);
  EXPECT_GT(std::abs(pca.axes.col(1).dot(R.col(2))), 0.999);
  EXPECT_GT(std::abs(pca.axes.col(2).dot(R.col(1))), 0.999);
  EXPECT_THROW(ComputePrincipalAxes({}), std::invalid_argument);
}

TEST(IsCollinear, TellsALineFromASurface) {
  std::vector<Eigen::Vector3d> line, strip;
  for (int i = 0; i < 50; ++i) {
    line.emplace_back(0.001 * i, 0.002 * i, 0.5 + 0.001 * i);
    // The same line with every other point 1 mm aside: a strip 1 mm wide.
    strip.push_back(line.back() + Eigen::Vector3d(0.0, 0.0, i % 2 ? 0.001 : 0.0));
  }
  EXPECT_TRUE(IsCollinear(ComputePrincipalAxes(line)));
  EXPECT_FALSE(IsCollinear(ComputePrincipalAxes(strip)));
  // 5 µm off the line is still a line (below the 10 µm spread).
  std::vector<Eigen::Vector3d> noisy = line;
  for (std::size_t i = 0; i < noisy.size(); i += 2) noisy[i].z() += 5e-6;
  EXPECT_TRUE(IsCollinear(ComputePrincipalAxes(noisy)));
}

}  // namespace
}  // namespace sqgrasp
