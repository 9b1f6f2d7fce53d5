#include "sqgrasp/sim/depth_renderer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <thread>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/geometry/superquadric.h"
#include "sqgrasp/perception/cloud_io.h"
#include "sqgrasp/testing/obj_reader.h"
#include "sqgrasp/testing/scratch_dir.h"

namespace sqgrasp::sim {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;
using MeshList = std::vector<std::pair<const TriangleMesh*, Eigen::Isometry3d>>;

// A camera at height `height_m` above (x, y) looking straight down: C's x
// along W's x, y along −y, z along −z (exact, no rounding in the rotation).
Eigen::Isometry3d LookingDown(double x, double y, double height_m) {
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  X_WC.translation() = Eigen::Vector3d(x, y, height_m);
  return X_WC;
}

Eigen::Isometry3d At(const Eigen::Vector3d& p_W) {
  Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();
  X_WM.translation() = p_W;
  return X_WM;
}

// UV sphere about the origin: every vertex on the sphere (e1 = e2 = 1).
TriangleMesh SphereMesh(double radius_m) {
  return MeshSuperquadric(Superquadric(Eigen::Vector3d::Constant(radius_m), 1.0, 1.0), 48, 96);
}

// The smallest distance from the centre to a triangle's plane: the mesh holds
// the ball of that radius and lies in the sphere through its vertices.
double InscribedRadius(const TriangleMesh& mesh) {
  double inner = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d n = (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a);
    if (n.norm() > 0.0) inner = std::min(inner, std::abs(n.normalized().dot(a)));
  }
  return inner;
}

// A square of side `size_m` in the xy plane of its frame, centred.
TriangleMesh Square(double size_m) {
  const double h = 0.5 * size_m;
  TriangleMesh mesh;
  mesh.vertices = {{-h, -h, 0.0}, {h, -h, 0.0}, {h, h, 0.0}, {-h, h, 0.0}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  return mesh;
}

int CountReturns(const DepthView& view) {
  return static_cast<int>(
      std::count_if(view.depth_m.begin(), view.depth_m.end(), [](float z) { return z > 0.0f; }));
}

TEST(DepthRenderer, TableSeenFromAboveHasExactDepthAndEndsAtItsEdge) {
  const double h = 0.2;
  const double height = 0.6;
  const DepthRenderer renderer(h);
  const CameraModel camera;
  const DepthView view =
      renderer.Render({}, LookingDown(0.0, 0.0, height), camera, DepthNoise::None(), 1);
  ASSERT_EQ(view.depth_m.size(), 640u * 480u);
  ASSERT_EQ(view.labels.size(), view.depth_m.size());
  int inside = 0;
  int outside = 0;
  for (int v = 0; v < camera.intrinsics.height; ++v) {
    for (int u = 0; u < camera.intrinsics.width; ++u) {
      // Where the pixel's ray meets z = 0 in W.
      const double x = height * (u - camera.intrinsics.cx) / camera.intrinsics.fx;
      const double y = -height * (v - camera.intrinsics.cy) / camera.intrinsics.fy;
      const std::size_t i = static_cast<std::size_t>(v) * camera.intrinsics.width + u;
      if (std::max(std::abs(x), std::abs(y)) < h - 1e-6) {
        ++inside;
        EXPECT_NEAR(view.depth_m[i], height, 1e-6) << u << ", " << v;
        EXPECT_EQ(view.labels[i], DepthView::kTable);
      } else if (std::max(std::abs(x), std::abs(y)) > h + 1e-6) {
        ++outside;
        EXPECT_EQ(view.depth_m[i], 0.0f) << u << ", " << v;
        EXPECT_EQ(view.labels[i], DepthView::kNoReturn);
        EXPECT_TRUE(view.PointAt(u, v).array().isNaN().all());
      }
    }
  }
  // 360 × 360 pixels of table; the rest of the image is void.
  EXPECT_EQ(inside, 360 * 360);
  EXPECT_EQ(outside, 640 * 480 - 360 * 360);
}

TEST(DepthRenderer, SphereDepthAndSilhouetteMatchTheAnalyticSphere) {
  const double r = 0.05;
  const double d = 0.5;  // camera to sphere centre
  const TriangleMesh sphere = SphereMesh(r);
  ASSERT_GT(sphere.triangles.size(), 2000u);
  const double inner = InscribedRadius(sphere);
  ASSERT_GT(inner, 0.998 * r);
  const Eigen::Vector3d p_WS(0.05, -0.03, r);  // resting on the table
  CameraModel camera;
  camera.intrinsics.cx = 320.0;  // pixel (320, 240) looks along the optical axis
  camera.intrinsics.cy = 240.0;
  const DepthRenderer renderer(0.5);
  const DepthView view =
      renderer.Render({{&sphere, At(p_WS)}}, LookingDown(p_WS.x(), p_WS.y(), p_WS.z() + d), camera,
                      DepthNoise::None(), 1);

  // Centre pixel: the hit lies between the inscribed ball and the sphere.
  const float centre = view.depth_m[240 * 640 + 320];
  EXPECT_GE(centre, d - r - 1e-6);
  EXPECT_LE(centre, d - inner + 1e-6);
  EXPECT_LT(r - inner, 1e-4);  // the bound itself: under 0.1 mm

  // Silhouette: a circle of radius f·tan(asin(r/d)) pixels for the sphere,
  // f·tan(asin(inner/d)) for the inscribed ball.
  const auto silhouette_px = [&](double radius) {
    return camera.intrinsics.fx * radius / std::sqrt(d * d - radius * radius);
  };
  const double outer_px = silhouette_px(r);
  const double inner_px = silhouette_px(inner);
  ASSERT_LT(outer_px - inner_px, 1.0);
  int sphere_pixels = 0;
  for (int v = 0; v < camera.intrinsics.height; ++v) {
    for (int u = 0; u < camera.intrinsics.width; ++u) {
      const double rho = std::hypot(u - camera.intrinsics.cx, v - camera.intrinsics.cy);
      const int label = view.labels[static_cast<std::size_t>(v) * camera.intrinsics.width + u];
      if (label == 0) ++sphere_pixels;
      if (rho < inner_px - 1e-3) {
        EXPECT_EQ(label, 0) << u << ", " << v;
      }
      if (rho > outer_px + 1e-3) {
        EXPECT_NE(label, 0) << u << ", " << v;
      }
    }
  }
  EXPECT_NEAR(std::sqrt(sphere_pixels / kPi), outer_px, 1.0);
  // The table shows around the sphere, deeper than it.
  EXPECT_EQ(view.labels[0], DepthView::kTable);
  EXPECT_NEAR(view.depth_m[0], d + r, 1e-6);
}

TEST(DepthRenderer, DepthNoiseOnAPlaneAtOneMetreHasTheConfiguredSigma) {
  const DepthRenderer renderer(3.0);
  DepthNoise noise = DepthNoise::None();
  noise.sigma_at_1m_m = 0.002;
  const DepthView view = renderer.Render({}, LookingDown(0.0, 0.0, 1.0), CameraModel{}, noise, 3);
  ASSERT_EQ(CountReturns(view), 640 * 480);
  double sum = 0.0;
  double sum_sq = 0.0;
  for (const float z : view.depth_m) {
    sum += z;
    sum_sq += static_cast<double>(z) * z;
  }
  const double n = static_cast<double>(view.depth_m.size());
  const double mean = sum / n;
  const double sigma = std::sqrt(sum_sq / n - mean * mean);
  EXPECT_NEAR(mean, 1.0, 5e-5);
  EXPECT_NEAR(sigma, 0.002, 0.05 * 0.002);
}

TEST(DepthRenderer, NoiseGrowsWithTheSquareOfTheDepth) {
  const DepthRenderer renderer(3.0);
  DepthNoise noise = DepthNoise::None();
  noise.sigma_at_1m_m = 0.002;
  const auto sigma_at = [&](double height) {
    const DepthView view =
        renderer.Render({}, LookingDown(0.0, 0.0, height), CameraModel{}, noise, 4);
    double sum_sq = 0.0;
    for (const float z : view.depth_m) sum_sq += (z - height) * (z - height);
    return std::sqrt(sum_sq / static_cast<double>(view.depth_m.size()));
  };
  EXPECT_NEAR(sigma_at(2.0), 4.0 * 0.002, 0.05 * 4.0 * 0.002);
}

TEST(DepthRenderer, GrazingDropoutRemovesAPlaneSeenEdgeOn) {
  const DepthRenderer renderer(0.0);  // no table
  const TriangleMesh square = Square(0.05);
  const auto render_tilted = [&](double tilt_rad, const DepthNoise& noise) {
    Eigen::Isometry3d X_WM = At(Eigen::Vector3d(0.0, 0.0, 0.2));
    X_WM.linear() = Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d::UnitX()).toRotationMatrix();
    return renderer.Render({{&square, X_WM}}, LookingDown(0.0, 0.0, 0.6), CameraModel{}, noise, 5);
  };
  DepthNoise grazing = DepthNoise::None();
  grazing.grazing_angle_rad = 1.4;
  // Seen at about 87° from its normal: there without dropout, gone with it.
  const double edge_on = 87.0 * kPi / 180.0;
  EXPECT_GT(CountReturns(render_tilted(edge_on, DepthNoise::None())), 100);
  EXPECT_EQ(CountReturns(render_tilted(edge_on, grazing)), 0);
  // At 60° the square stays.
  const DepthView tilted = render_tilted(kPi / 3.0, grazing);
  EXPECT_GT(CountReturns(tilted), 1000);
  EXPECT_EQ(CountReturns(tilted), CountReturns(render_tilted(kPi / 3.0, DepthNoise::None())));
}

TEST(DepthRenderer, EdgeDropoutRemovesPixelsNextToDepthJumps) {
  const DepthRenderer renderer(0.2);
  const Eigen::Isometry3d X_WC = LookingDown(0.0, 0.0, 0.6);
  DepthNoise edges = DepthNoise::None();
  edges.edge_jump_m = 0.02;
  edges.edge_dropout = 1.0;
  // The table is 360 × 360 pixels; its border ring (next to the void) goes.
  EXPECT_EQ(CountReturns(renderer.Render({}, X_WC, CameraModel{}, edges, 6)), 358 * 358);
  edges.edge_dropout = 0.5;
  const int border = 360 * 360 - 358 * 358;
  const int dropped = 360 * 360 - CountReturns(renderer.Render({}, X_WC, CameraModel{}, edges, 6));
  // Binomial(1436, 0.5): mean 718, standard deviation 19.
  EXPECT_NEAR(dropped, border / 2, 5 * 19);
}

TEST(DepthRenderer, DepthRangeLimitsTheReturns) {
  const DepthRenderer renderer(0.2);
  CameraModel camera;
  camera.max_depth_m = 0.5;
  EXPECT_EQ(
      CountReturns(renderer.Render({}, LookingDown(0.0, 0.0, 0.6), camera, DepthNoise::None(), 1)),
      0);
  camera.max_depth_m = 3.0;
  camera.min_depth_m = 0.7;
  EXPECT_EQ(
      CountReturns(renderer.Render({}, LookingDown(0.0, 0.0, 0.6), camera, DepthNoise::None(), 1)),
      0);
}

// A sphere on the table seen from the side with the default noise.
DepthView RenderNoisySphere(const DepthRenderer& renderer, const TriangleMesh& sphere,
                            std::uint64_t seed) {
  const Eigen::Vector3d p_WS(0.0, 0.0, 0.06);
  const Eigen::Isometry3d X_WC = LookAtCamera(p_WS, 0.7, 0.6, 0.3);
  return renderer.Render({{&sphere, At(p_WS)}}, X_WC, CameraModel{}, DepthNoise{}, seed);
}

TEST(DepthRenderer, DeterministicForASeedOnAnyNumberOfThreads) {
  const DepthRenderer renderer(0.5);
  const TriangleMesh sphere = SphereMesh(0.06);
  const DepthView first = RenderNoisySphere(renderer, sphere, 11);
  EXPECT_EQ(RenderNoisySphere(renderer, sphere, 11).depth_m, first.depth_m);
  {
    // A new renderer (its own BVH) on one thread.
    const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
    const DepthView serial = RenderNoisySphere(DepthRenderer(0.5), sphere, 11);
    EXPECT_EQ(serial.depth_m, first.depth_m);
    EXPECT_EQ(serial.labels, first.labels);
  }
  const DepthView other = RenderNoisySphere(renderer, sphere, 12);
  EXPECT_NE(other.depth_m, first.depth_m);
  // Both seeds see the same scene: similar numbers of returns.
  EXPECT_NEAR(CountReturns(other), CountReturns(first), 0.02 * CountReturns(first));
}

TEST(DepthRenderer, CachedMeshesFollowTheirPosesAndContent) {
  const DepthRenderer renderer(0.5);
  TriangleMesh sphere = SphereMesh(0.04);
  const Eigen::Isometry3d X_WC = LookAtCamera(Eigen::Vector3d::Zero(), 0.7, 0.9, 0.2);
  const auto render_at = [&](const DepthRenderer& r, const Eigen::Vector3d& p_WS) {
    return r.Render({{&sphere, At(p_WS)}}, X_WC, CameraModel{}, DepthNoise::None(), 1);
  };
  // The same mesh moved: as a fresh renderer sees it.
  render_at(renderer, {0.0, 0.0, 0.04});
  const DepthView moved = render_at(renderer, {0.1, -0.05, 0.04});
  EXPECT_EQ(moved.depth_m, render_at(DepthRenderer(0.5), {0.1, -0.05, 0.04}).depth_m);
  // The same object changed in place (same address, larger): the new shape.
  for (Eigen::Vector3d& p : sphere.vertices) p *= 1.5;
  const DepthView grown = render_at(renderer, {0.1, -0.05, 0.06});
  EXPECT_EQ(grown.depth_m, render_at(DepthRenderer(0.5), {0.1, -0.05, 0.06}).depth_m);
  EXPECT_GT(std::count(grown.labels.begin(), grown.labels.end(), 0),
            2 * std::count(moved.labels.begin(), moved.labels.end(), 0));
}

TEST(DepthRenderer, ConcurrentRendersMatchSerialOnes) {
  const DepthRenderer renderer(0.5);
  const TriangleMesh small = SphereMesh(0.03);
  const TriangleMesh large = SphereMesh(0.05);
  const auto render = [&](const TriangleMesh& mesh, std::uint64_t seed) {
    return RenderNoisySphere(renderer, mesh, seed);
  };
  DepthView a;
  DepthView b;
  std::thread first([&] { a = render(small, 1); });
  std::thread second([&] { b = render(large, 2); });
  first.join();
  second.join();
  EXPECT_EQ(a.depth_m, RenderNoisySphere(DepthRenderer(0.5), small, 1).depth_m);
  EXPECT_EQ(b.depth_m, RenderNoisySphere(DepthRenderer(0.5), large, 2).depth_m);
}

TEST(DepthRenderer, RendersFromInsideTbbTasks) {
  // Every task builds a new BVH while the others wait for the cache.
  const DepthRenderer renderer(0.5);
  std::vector<TriangleMesh> spheres;
  for (int k = 0; k < 8; ++k) spheres.push_back(SphereMesh(0.02 + 0.005 * k));
  CameraModel camera;
  camera.intrinsics.width = 64;
  camera.intrinsics.height = 48;
  camera.intrinsics.fx = camera.intrinsics.fy = 54.0;
  camera.intrinsics.cx = 31.5;
  camera.intrinsics.cy = 23.5;
  const Eigen::Isometry3d X_WC = LookAtCamera(Eigen::Vector3d::Zero(), 0.7, 0.8, 0.0);
  std::vector<DepthView> views(spheres.size());
  tbb::parallel_for(std::size_t{0}, spheres.size(), [&](std::size_t k) {
    views[k] =
        renderer.Render({{&spheres[k], At({0.0, 0.0, 0.05})}}, X_WC, camera, DepthNoise{}, k);
  });
  for (std::size_t k = 0; k < spheres.size(); ++k) {
    EXPECT_EQ(views[k].depth_m,
              DepthRenderer(0.5)
                  .Render({{&spheres[k], At({0.0, 0.0, 0.05})}}, X_WC, camera, DepthNoise{}, k)
                  .depth_m);
  }
}

TEST(DepthRenderer, LabelsNameTheMeshOfEachReturn) {
  const DepthRenderer renderer(0.5);
  const TriangleMesh sphere = SphereMesh(0.03);
  const TriangleMesh empty;
  const DepthView view = renderer.Render({{&sphere, At({-0.1, 0.0, 0.03})},
                                          {&empty, At({0.0, 0.0, 0.0})},
                                          {&sphere, At({0.1, 0.0, 0.03})}},
                                         LookAtCamera(Eigen::Vector3d::Zero(), 0.8, 0.9, 0.0),
                                         CameraModel{}, DepthNoise{}, 2);
  std::vector<int> counts(3, 0);
  int table = 0;
  for (std::size_t i = 0; i < view.labels.size(); ++i) {
    EXPECT_EQ(view.labels[i] == DepthView::kNoReturn, view.depth_m[i] == 0.0f);
    if (view.labels[i] >= 0) ++counts.at(view.labels[i]);
    if (view.labels[i] == DepthView::kTable) ++table;
  }
  EXPECT_GT(counts[0], 1000);
  EXPECT_EQ(counts[1], 0);
  EXPECT_GT(counts[2], 1000);
  EXPECT_GT(table, 100000);
}

TEST(LookAtCamera, PutsTheTargetAtTheImageCentreWithAHorizontalImageXAxis) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d target_W(unit(rng) - 0.5, unit(rng) - 0.5, 0.1 * unit(rng));
    const double distance = 0.4 + unit(rng);
    const double elevation = (trial == 0 ? 0.5 : unit(rng) * 0.5) * kPi;
    const double azimuth = (2.0 * unit(rng) - 1.0) * kPi;
    const Eigen::Isometry3d X_WC = LookAtCamera(target_W, distance, elevation, azimuth);
    const Eigen::Matrix3d R_WC = X_WC.linear();
    EXPECT_NEAR((R_WC.transpose() * R_WC - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(R_WC.determinant(), 1.0, 1e-12);
    const Eigen::Vector3d p_CT = X_WC.inverse() * target_W;
    EXPECT_NEAR(p_CT.head<2>().norm(), 0.0, 1e-12);
    EXPECT_NEAR(p_CT.z(), distance, 1e-12);
    EXPECT_NEAR(X_WC.translation().z() - target_W.z(), distance * std::sin(elevation), 1e-12);
    EXPECT_EQ(R_WC(2, 0), 0.0);    // image x horizontal
    EXPECT_LE(R_WC(2, 1), 1e-15);  // image y down
    // x to the right of the line of sight (line of sight × up), seen from above.
    EXPECT_GE(R_WC.col(2).cross(Eigen::Vector3d::UnitZ()).dot(R_WC.col(0)), -1e-12);
  }
  // A small ball at the target renders around the principal point.
  const DepthRenderer renderer(0.0);
  const TriangleMesh ball = SphereMesh(0.02);
  const Eigen::Vector3d target_W(0.1, -0.2, 0.05);
  const DepthView view =
      renderer.Render({{&ball, At(target_W)}}, LookAtCamera(target_W, 0.6, 0.7, 2.0), CameraModel{},
                      DepthNoise::None(), 1);
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int count = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      if (view.labels[static_cast<std::size_t>(v) * 640 + u] != 0) continue;
      sum += Eigen::Vector2d(u, v);
      ++count;
    }
  }
  ASSERT_GT(count, 100);
  EXPECT_NEAR(sum.x() / count, 319.5, 0.1);
  EXPECT_NEAR(sum.y() / count, 239.5, 0.1);
}

TEST(LookAtCamera, ThrowsForBadInput) {
  EXPECT_THAT([] { LookAtCamera(Eigen::Vector3d::Zero(), 0.0, 0.5, 0.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("distance_m")));
  EXPECT_THAT([] { LookAtCamera(Eigen::Vector3d::Zero(), 1.0, 2.0, 0.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("elevation_rad")));
  EXPECT_THAT([] { LookAtCamera(Eigen::Vector3d::Zero(), 1.0, 0.5, std::nan("")); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("azimuth_rad")));
}

class WriteViewPcdTest : public test::ScratchDirTest {
 protected:
  // A noisy 640 x 480 view of a sphere on the table, written by `write` to
  // `name` in the scratch folder and read back (as an organised cloud).
  template <typename Write>
  std::pair<DepthView, PointCloud> WriteAndRead(Write&& write, const std::string& name) {
    const DepthRenderer renderer(0.3);
    const TriangleMesh sphere = SphereMesh(0.06);
    DepthView view = RenderNoisySphere(renderer, sphere, 31);
    write(view, PathOf(name));
    PointCloud cloud = ReadPointCloud(PathOf(name));
    EXPECT_EQ(cloud.width, 640);
    EXPECT_EQ(cloud.height, 480);
    return {std::move(view), std::move(cloud)};
  }
};

TEST_F(WriteViewPcdTest, ReadsBackAsAnOrganisedCloudWithNansForNoReturn) {
  const auto [view, cloud] = WriteAndRead(WriteViewPcd, "view.pcd");
  EXPECT_EQ(cloud.num_source_points, 640 * 480);
  EXPECT_EQ(cloud.sensor_origin, Eigen::Vector3d::Zero());
  const int returns = CountReturns(view);
  ASSERT_GT(returns, 1000);
  ASSERT_LT(returns, 640 * 480);  // some pixels see nothing (NaN in the file)
  ASSERT_EQ(static_cast<int>(cloud.points.size()), returns);
  std::size_t k = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      if (view.depth_m[static_cast<std::size_t>(v) * 640 + u] == 0.0f) continue;
      ASSERT_EQ(cloud.source_indices[k], v * 640 + u);
      EXPECT_EQ(cloud.points[k], view.PointAt(u, v).cast<double>());
      ++k;
    }
  }
  // No temporary file is left beside it.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_),
                          std::filesystem::directory_iterator()),
            1);
}

TEST_F(WriteViewPcdTest, LabelsPcdHasTheViewsPointsAndItsExactLabels) {
  const auto [view, cloud] = WriteAndRead(WriteViewLabelsPcd, "view_labels.pcd");
  ASSERT_EQ(static_cast<int>(cloud.points.size()), CountReturns(view));
  ASSERT_EQ(cloud.labels.size(), cloud.points.size());
  int table = 0, sphere_points = 0;
  for (std::size_t k = 0; k < cloud.points.size(); ++k) {
    const int pixel = cloud.source_indices[k];
    EXPECT_EQ(cloud.points[k], view.PointAt(pixel % 640, pixel / 640).cast<double>());
    const int label = view.labels[pixel];
    ASSERT_NE(label, DepthView::kNoReturn);
    EXPECT_EQ(cloud.labels[k], label == DepthView::kTable ? 1u : static_cast<unsigned>(label) + 2u);
    table += cloud.labels[k] == 1;
    sphere_points += cloud.labels[k] == 2;
  }
  EXPECT_GT(table, 1000);  // the premise: both kinds are in the view
  EXPECT_GT(sphere_points, 1000);
}

TEST_F(WriteViewPcdTest, ThrowsNamingThePath) {
  DepthView view;
  view.depth_m.assign(640 * 480, 0.0f);
  const std::string missing = PathOf("no_such_dir/view.pcd");
  EXPECT_THAT([&] { WriteViewPcd(view, missing); },
              ThrowsMessage<std::invalid_argument>(HasSubstr(missing)));
  view.depth_m.resize(10);
  const std::string path = PathOf("view.pcd");
  EXPECT_THAT([&] { WriteViewPcd(view, path); },
              ThrowsMessage<std::invalid_argument>(HasSubstr(path)));
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(CameraModel, ValidateNamesTheBadField) {
  const auto expect_bad = [](const CameraModel& camera, const char* field) {
    EXPECT_THAT([&] { camera.Validate(); }, ThrowsMessage<std::invalid_argument>(HasSubstr(field)));
  };
  CameraModel{}.Validate();  // the defaults are valid
  CameraModel c;
  c.intrinsics.width = 0;
  expect_bad(c, "width");
  c = CameraModel{};
  c.intrinsics.height = 9000;
  expect_bad(c, "height");
  c = CameraModel{};
  c.intrinsics.fx = -1.0;
  expect_bad(c, "fx");
  c = CameraModel{};
  c.intrinsics.fy = std::nan("");
  expect_bad(c, "fy");
  c = CameraModel{};
  c.intrinsics.cx = std::numeric_limits<double>::infinity();
  expect_bad(c, "cx");
  c = CameraModel{};
  c.intrinsics.cy = std::nan("");
  expect_bad(c, "cy");
  c = CameraModel{};
  c.min_depth_m = -0.1;
  expect_bad(c, "min_depth_m");
  c = CameraModel{};
  c.max_depth_m = 0.05;
  expect_bad(c, "max_depth_m");
}

TEST(DepthNoise, ValidateNamesTheBadField) {
  const auto expect_bad = [](const DepthNoise& noise, const char* field) {
    EXPECT_THAT([&] { noise.Validate(); }, ThrowsMessage<std::invalid_argument>(HasSubstr(field)));
  };
  DepthNoise{}.Validate();
  DepthNoise::None().Validate();
  DepthNoise n;
  n.sigma_at_1m_m = -0.001;
  expect_bad(n, "sigma_at_1m_m");
  n = DepthNoise{};
  n.edge_jump_m = std::nan("");
  expect_bad(n, "edge_jump_m");
  n = DepthNoise{};
  n.edge_dropout = 1.5;
  expect_bad(n, "edge_dropout");
  n = DepthNoise{};
  n.grazing_angle_rad = 2.0;
  expect_bad(n, "grazing_angle_rad");
}

TEST(DepthRenderer, ThrowsForBadInput) {
  EXPECT_THAT([] { DepthRenderer(-1.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("table_half_size_m")));
  const DepthRenderer renderer;
  const Eigen::Isometry3d X_WC = LookAtCamera(Eigen::Vector3d::Zero(), 0.7, 0.8, 0.0);
  const TriangleMesh square = Square(0.1);
  TriangleMesh broken = square;
  broken.triangles[1][2] = 4;
  const MeshList null_mesh = {{nullptr, Eigen::Isometry3d::Identity()}};
  EXPECT_THAT([&] { renderer.Render(null_mesh, X_WC, CameraModel{}, DepthNoise{}, 1); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("mesh 0 is null")));
  const MeshList bad_index = {{&square, At({0, 0, 0.1})}, {&broken, At({0, 0, 0.1})}};
  EXPECT_THAT([&] { renderer.Render(bad_index, X_WC, CameraModel{}, DepthNoise{}, 1); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("mesh 1: triangle 1")));
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 2.0;
  const MeshList scaled_mesh = {{&square, scaled}};
  EXPECT_THAT([&] { renderer.Render(scaled_mesh, X_WC, CameraModel{}, DepthNoise{}, 1); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("X_WM")));
  EXPECT_THAT([&] { renderer.Render({}, scaled, CameraModel{}, DepthNoise{}, 1); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("X_WC")));
  CameraModel camera;
  camera.intrinsics.fx = 0.0;
  EXPECT_THAT([&] { renderer.Render({}, X_WC, camera, DepthNoise{}, 1); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("fx")));
  DepthView view;
  EXPECT_THROW(view.PointAt(0, 0), std::out_of_range);
}

TEST(DepthRenderer, RendersYcbMeshesOnTheTable) {
  const std::string dir = std::string(SQGRASP_SHARED_DATA_DIR) + "/ycb";
  const std::vector<std::string> names = {"003_cracker_box", "005_tomato_soup_can",
                                          "006_mustard_bottle", "011_banana", "025_mug"};
  std::vector<TriangleMesh> meshes;
  for (const std::string& name : names) {
    const std::string path = dir + "/" + name + "/textured.obj";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
    meshes.push_back(test::ReadObjForTest(path));
  }
  const double xy[5][2] = {{-0.12, -0.08}, {0.0, -0.12}, {0.12, -0.05}, {-0.08, 0.1}, {0.09, 0.1}};
  MeshList scene;
  for (std::size_t k = 0; k < meshes.size(); ++k) {
    scene.emplace_back(&meshes[k], test::StandOnTable(meshes[k], xy[k][0], xy[k][1], 0.7 * k));
  }
  const DepthRenderer renderer(0.5);
  const DepthView view = renderer.Render(scene, LookAtCamera({0.0, 0.0, 0.05}, 0.7, 0.8, 0.4),
                                         CameraModel{}, DepthNoise{}, 9);
  std::vector<int> counts(meshes.size(), 0);
  for (const int label : view.labels) {
    if (label >= 0) ++counts.at(label);
  }
  for (std::size_t k = 0; k < meshes.size(); ++k) EXPECT_GT(counts[k], 300) << names[k];
}

}  // namespace
}  // namespace sqgrasp::sim
