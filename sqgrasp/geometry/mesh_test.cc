#include "sqgrasp/geometry/mesh.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace sqgrasp {
namespace {

Superquadric RandomShape(std::mt19937_64& rng, double min_exponent = 0.1,
                         double max_exponent = 1.9) {
  std::uniform_real_distribution<double> axis(0.02, 0.12);
  std::uniform_real_distribution<double> exponent(min_exponent, max_exponent);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::Quaterniond(unit(rng), unit(rng), unit(rng), unit(rng))
                      .normalized()
                      .toRotationMatrix();
  X_WO.translation() = Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
  const Eigen::Vector3d axes(axis(rng), axis(rng), axis(rng));
  const double e1 = exponent(rng);
  const double e2 = exponent(rng);
  return Superquadric(axes, e1, e2, X_WO);
}

TEST(MeshSuperquadric, WatertightWithEulerCharacteristicTwoForRandomShapes) {
  std::mt19937_64 rng(21);
  for (int trial = 0; trial < 20; ++trial) {
    const Superquadric sq = RandomShape(rng);
    const int n_eta = 3 + trial;
    const int n_omega = 3 + 2 * trial;
    const TriangleMesh mesh = MeshSuperquadric(sq, n_eta, n_omega);
    EXPECT_TRUE(IsWatertight(mesh));
    std::set<std::pair<int, int>> edges;
    for (const Eigen::Vector3i& t : mesh.triangles) {
      for (int k = 0; k < 3; ++k) {
        edges.insert(std::minmax(t[k], t[(k + 1) % 3]));
      }
    }
    const long long euler = static_cast<long long>(mesh.vertices.size()) -
                            static_cast<long long>(edges.size()) +
                            static_cast<long long>(mesh.triangles.size());
    EXPECT_EQ(euler, 2);
    EXPECT_EQ(mesh.vertices.size(), 2u + static_cast<std::size_t>(n_eta * n_omega));
    for (const Eigen::Vector3d& v : mesh.vertices) EXPECT_NEAR(sq.InsideOutside(v), 1.0, 1e-9);
  }
}

TEST(MeshSuperquadric, SingleRingIsStillClosed) {
  const Superquadric sq(Eigen::Vector3d(0.03, 0.04, 0.05), 1.0, 1.0);
  const TriangleMesh mesh = MeshSuperquadric(sq, 1, 3);
  EXPECT_EQ(mesh.vertices.size(), 5u);
  EXPECT_EQ(mesh.triangles.size(), 6u);
  EXPECT_TRUE(IsWatertight(mesh));
  EXPECT_GT(MeshVolume(mesh), 0.0);
}

TEST(MeshSuperquadric, VolumeConvergesToClosedFormForModerateExponents) {
  std::mt19937_64 rng(4);
  for (int trial = 0; trial < 10; ++trial) {
    const Superquadric sq = RandomShape(rng, 0.5, 1.5);
    const double exact = sq.Volume();
    const double fine = MeshVolume(MeshSuperquadric(sq, 64, 128));
    EXPECT_NEAR(fine / exact, 1.0, 0.01) << "trial " << trial;
    // The vertices lie on a convex surface: the polyhedron is inscribed.
    EXPECT_LE(fine, exact * (1.0 + 1e-9));
  }
}

TEST(MeshSuperquadric, OutwardOrientationGivesPositiveVolumeAndOutwardNormals) {
  std::mt19937_64 rng(8);
  for (int trial = 0; trial < 10; ++trial) {
    const Superquadric sq = RandomShape(rng);
    const TriangleMesh mesh = MeshSuperquadric(sq, 12, 24);
    EXPECT_GT(MeshVolume(mesh), 0.0);
    for (const Eigen::Vector3i& t : mesh.triangles) {
      const Eigen::Vector3d& p0 = mesh.vertices[t[0]];
      const Eigen::Vector3d n = (mesh.vertices[t[1]] - p0).cross(mesh.vertices[t[2]] - p0);
      const Eigen::Vector3d centroid =
          (p0 + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.0 - sq.center_W();
      // The solid is star-shaped about its centre: every face looks away from it.
      EXPECT_GT(n.dot(centroid), 0.0);
    }
  }
}

TEST(MeshVolume, UnitCubeHasVolumeOneAndFlippedIsNegative) {
  TriangleMesh cube;
  for (int i = 0; i < 8; ++i) cube.vertices.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  cube.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                    {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  EXPECT_TRUE(IsWatertight(cube));
  EXPECT_NEAR(MeshVolume(cube), 1.0, 1e-12);
  for (Eigen::Vector3i& t : cube.triangles) std::swap(t[1], t[2]);
  EXPECT_TRUE(IsWatertight(cube));
  EXPECT_NEAR(MeshVolume(cube), -1.0, 1e-12);
}

TEST(IsWatertight, FalseForOpenInconsistentOrInvalidMeshes) {
  const Superquadric sq(Eigen::Vector3d(0.03, 0.04, 0.05), 1.0, 1.0);
  TriangleMesh open = MeshSuperquadric(sq, 4, 8);
  open.triangles.pop_back();
  EXPECT_FALSE(IsWatertight(open));

  TriangleMesh flipped = MeshSuperquadric(sq, 4, 8);
  std::swap(flipped.triangles[5][1], flipped.triangles[5][2]);
  EXPECT_FALSE(IsWatertight(flipped));

  TriangleMesh bad_index = MeshSuperquadric(sq, 4, 8);
  bad_index.triangles[0][0] = 1000;
  EXPECT_FALSE(IsWatertight(bad_index));

  EXPECT_FALSE(IsWatertight(TriangleMesh{}));
}

TEST(MeshSuperquadric, ThrowsForTooFewSamples) {
  const Superquadric sq(Eigen::Vector3d(0.03, 0.04, 0.05), 1.0, 1.0);
  EXPECT_THAT([&] { MeshSuperquadric(sq, 0, 8); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("n_eta = 0")));
  EXPECT_THROW(MeshSuperquadric(sq, 4, 2), std::invalid_argument);
}

TEST(ToObj, WritesOneBasedFacesAndAllVertices) {
  const Superquadric sq(Eigen::Vector3d(0.03, 0.04, 0.05), 1.0, 1.0);
  const TriangleMesh mesh = MeshSuperquadric(sq, 2, 3);
  const std::string obj = ToObj(mesh);
  std::istringstream in(obj);
  std::string line;
  int num_v = 0;
  int num_f = 0;
  int max_index = 0;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string tag;
    fields >> tag;
    if (tag == "v") {
      double x, y, z;
      ASSERT_TRUE(fields >> x >> y >> z);
      EXPECT_TRUE(Eigen::Vector3d(x, y, z).isApprox(mesh.vertices[num_v], 1e-15));
      ++num_v;
    } else if (tag == "f") {
      int a, b, c;
      ASSERT_TRUE(fields >> a >> b >> c);
      EXPECT_GE(std::min({a, b, c}), 1);
      max_index = std::max({max_index, a, b, c});
      ++num_f;
    }
  }
  EXPECT_EQ(num_v, static_cast<int>(mesh.vertices.size()));
  EXPECT_EQ(num_f, static_cast<int>(mesh.triangles.size()));
  EXPECT_EQ(max_index, num_v);
}

}  // namespace
}  // namespace sqgrasp
