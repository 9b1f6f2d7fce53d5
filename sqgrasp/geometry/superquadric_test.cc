#include "sqgrasp/geometry/superquadric.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "sqgrasp/common/angles.h"

namespace sqgrasp {
namespace {

using Eigen::Vector3d;

// A random shape and pose; exponents cover the whole accepted range.
Superquadric RandomSuperquadric(std::mt19937_64& rng, double min_e = kMinExponent,
                                double max_e = kMaxExponent) {
  std::uniform_real_distribution<double> axis(0.01, 0.2), exponent(min_e, max_e), pos(-1, 1);
  Eigen::Quaterniond q(Eigen::Vector4d::Random().normalized());
  // Eigen's Random is not seeded by rng; build the rotation from rng instead.
  std::normal_distribution<double> gauss;
  q = Eigen::Quaterniond(gauss(rng), gauss(rng), gauss(rng), gauss(rng)).normalized();
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = q.toRotationMatrix();
  X_WO.translation() = Vector3d(pos(rng), pos(rng), pos(rng));
  return Superquadric(Vector3d(axis(rng), axis(rng), axis(rng)), exponent(rng), exponent(rng),
                      X_WO);
}

TEST(Superquadric, SurfacePointsHaveUnitInsideOutsideAndZeroRadialDistance) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> eta(-kPi / 2, kPi / 2), omega(-kPi, kPi);
  for (int shape = 0; shape < 200; ++shape) {
    const Superquadric sq = RandomSuperquadric(rng);
    for (int i = 0; i < 50; ++i) {
      const Vector3d p_W = sq.SurfacePoint(eta(rng), omega(rng));
      EXPECT_NEAR(sq.InsideOutside(p_W), 1.0, 1e-9);
      EXPECT_NEAR(sq.RadialDistance(p_W), 0.0, 1e-12);
    }
  }
}

TEST(Superquadric, SignedRadialDistanceIsPositiveOutsideNegativeInside) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> eta(-kPi / 2, kPi / 2), omega(-kPi, kPi);
  for (int shape = 0; shape < 50; ++shape) {
    const Superquadric sq = RandomSuperquadric(rng);
    const Vector3d s_O = sq.SurfacePointO(eta(rng), omega(rng));
    // Scaling a surface point by 1.5 moves it 0.5|s| outside along its own ray.
    EXPECT_NEAR(sq.SignedRadialDistanceO(1.5 * s_O), 0.5 * s_O.norm(), 1e-12);
    EXPECT_NEAR(sq.SignedRadialDistanceO(0.25 * s_O), -0.75 * s_O.norm(), 1e-12);
  }
}

TEST(Superquadric, NormalMatchesFiniteDifferenceGradient) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> coord(-0.3, 0.3);
  for (int shape = 0; shape < 100; ++shape) {
    const Superquadric sq = RandomSuperquadric(rng, 0.3, 1.9);
    for (int i = 0; i < 20; ++i) {
      const Vector3d p_O(coord(rng), coord(rng), coord(rng));
      Vector3d grad;
      for (int k = 0; k < 3; ++k) {
        const double h = 1e-6 * std::max(1e-3, std::abs(p_O[k]));
        Vector3d lo = p_O, hi = p_O;
        lo[k] -= h;
        hi[k] += h;
        grad[k] = (sq.LogInsideOutsideO(hi) - sq.LogInsideOutsideO(lo)) / (2 * h);
      }
      // d log F = dF / F: same direction as the gradient of F.
      EXPECT_LT((sq.NormalO(p_O) - grad.normalized()).norm(), 1e-5)
          << "e1 " << sq.e1() << " e2 " << sq.e2() << " p " << p_O.transpose();
    }
  }
}

TEST(Superquadric, ParametricNormalMatchesImplicitNormal) {
  std::mt19937_64 rng(10);
  std::uniform_real_distribution<double> eta(-1.5, 1.5), omega(-kPi, kPi);
  for (int shape = 0; shape < 100; ++shape) {
    const Superquadric sq = RandomSuperquadric(rng);
    for (int i = 0; i < 20; ++i) {
      const double e = eta(rng), w = omega(rng);
      EXPECT_LT((sq.SurfaceNormalO(e, w) - sq.NormalO(sq.SurfacePointO(e, w))).norm(), 1e-9);
    }
  }
}

TEST(Superquadric, WorldNormalIsRotatedCanonicalNormal) {
  std::mt19937_64 rng(11);
  const Superquadric sq = RandomSuperquadric(rng);
  const Vector3d p_W = sq.SurfacePoint(0.3, 1.1);
  const Vector3d n_W = sq.Normal(p_W);
  EXPECT_LT((n_W - sq.X_WO().linear() * sq.SurfaceNormalO(0.3, 1.1)).norm(), 1e-9);
  // Outward: stepping along the normal leaves the solid.
  EXPECT_GT(sq.InsideOutside(p_W + 1e-4 * n_W), 1.0);
  EXPECT_LT(sq.InsideOutside(p_W - 1e-4 * n_W), 1.0);
}

TEST(Superquadric, SphereMatchesClosedForms) {
  const double r = 0.05;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.translation() = Vector3d(0.1, -0.2, 0.3);
  const Superquadric sphere(Vector3d::Constant(r), 1.0, 1.0, X_WO);
  const Vector3d d(0.3, -0.4, 1.2);
  const Vector3d p_W = X_WO.translation() + d;
  EXPECT_NEAR(sphere.InsideOutside(p_W), d.squaredNorm() / (r * r), 1e-9);
  EXPECT_NEAR(sphere.SignedRadialDistance(p_W), d.norm() - r, 1e-12);
  EXPECT_LT((sphere.Normal(p_W) - d.normalized()).norm(), 1e-12);
  EXPECT_NEAR(sphere.Volume(), 4.0 / 3.0 * kPi * r * r * r, 1e-15);
  EXPECT_NEAR(sphere.Support(Vector3d(0, 0, 1)), 0.3 + r, 1e-12);
  EXPECT_NEAR(PrincipalCurvature(sphere, PrincipalPlane::kXZ, 0.7), 1.0 / r, 1e-9);
}

TEST(Superquadric, CubeAndCylinderLimitsApproachClosedForms) {
  const Vector3d a(0.03, 0.04, 0.05);
  const double box = 8 * a.prod();
  const double cylinder = 2 * kPi * a.prod();
  // Volume approaches the limits monotonically as the exponents shrink; at the
  // smallest accepted exponent the residual is a few percent (rounded edges).
  const Superquadric cube(a, kMinExponent, kMinExponent);
  EXPECT_LT(cube.Volume(), box);
  EXPECT_GT(cube.Volume(), 0.95 * box);
  EXPECT_GT(cube.Volume(), Superquadric(a, 0.3, 0.3).Volume());
  const Superquadric cyl(a, kMinExponent, 1.0);
  EXPECT_LT(cyl.Volume(), cylinder);
  EXPECT_GT(cyl.Volume(), 0.97 * cylinder);
  // Points just inside the corners of the box are inside the cube limit's
  // solid and outside the sphere-like shape; the cylinder contains its
  // circular cross-section but not the square's corners.
  EXPECT_LT(cube.InsideOutsideO(0.8 * a), 1.0);
  EXPECT_GT(Superquadric(a, 1.0, 1.0).InsideOutsideO(0.8 * a), 1.0);
  EXPECT_LT(cyl.InsideOutsideO(Vector3d(0.7 * a.x(), 0.7 * a.y(), 0.8 * a.z())), 1.0);
  EXPECT_GT(cyl.InsideOutsideO(Vector3d(0.8 * a.x(), 0.8 * a.y(), 0.0)), 1.0);
  // Exact axis-aligned support for any exponents.
  EXPECT_NEAR(cube.SupportO(Vector3d::UnitX()), a.x(), 1e-12);
  // Along a diagonal the near-box's support approaches (not reaches) a1 + a2 + a3.
  EXPECT_LT(cube.SupportO(Vector3d(1, 1, 1)), a.sum());
  EXPECT_GT(cube.SupportO(Vector3d(1, 1, 1)), 0.9 * a.sum());
}

TEST(Superquadric, VolumeMatchesMonteCarlo) {
  std::mt19937_64 rng(12);
  for (int shape = 0; shape < 20; ++shape) {
    const Superquadric sq = RandomSuperquadric(rng);
    std::uniform_real_distribution<double> u(-1, 1);
    const int n = 200000;
    int inside = 0;
    for (int i = 0; i < n; ++i) {
      const Vector3d p(u(rng) * sq.a1(), u(rng) * sq.a2(), u(rng) * sq.a3());
      inside += sq.InsideOutsideO(p) <= 1.0;
    }
    const double mc = 8 * sq.semi_axes().prod() * inside / n;
    // Binomial standard error is at most 0.2 % of the box; allow 4 sigma.
    EXPECT_NEAR(sq.Volume(), mc, 0.008 * 8 * sq.semi_axes().prod())
        << "e1 " << sq.e1() << " e2 " << sq.e2();
  }
}

TEST(Superquadric, SupportMatchesMaximumOverSurfaceSamples) {
  std::mt19937_64 rng(13);
  std::normal_distribution<double> gauss;
  for (int shape = 0; shape < 30; ++shape) {
    const Superquadric sq = RandomSuperquadric(rng);
    const Vector3d u = Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
    double best = -1e9;
    for (int i = 0; i <= 300; ++i) {
      for (int j = 0; j < 600; ++j) {
        const Vector3d p = sq.SurfacePoint(-kPi / 2 + kPi * i / 300, -kPi + 2 * kPi * j / 600);
        best = std::max(best, u.dot(p));
      }
    }
    const double support = sq.Support(u);
    EXPECT_GE(support, best - 1e-12);
    EXPECT_LT(support - best, 2e-3 * sq.semi_axes().maxCoeff())
        << "e1 " << sq.e1() << " e2 " << sq.e2();
  }
}

TEST(Superquadric, SupportPointAttainsTheSupportOnTheSurface) {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> gauss;
  for (int shape = 0; shape < 200; ++shape) {
    const Superquadric sq = RandomSuperquadric(rng);
    const Vector3d u = Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
    const Vector3d p = sq.SupportPoint(u);
    const double scale = sq.semi_axes().maxCoeff();
    // It attains the support and lies on the surface (F = 1).
    EXPECT_NEAR(u.dot(p), sq.Support(u), 1e-9 * scale) << "e1 " << sq.e1() << " e2 " << sq.e2();
    EXPECT_NEAR(sq.InsideOutside(p), 1.0, 1e-6) << "e1 " << sq.e1() << " e2 " << sq.e2();
    // Scale-invariant in u.
    EXPECT_LT((sq.SupportPoint(3.0 * u) - p).norm(), 1e-12);
  }
  // Along the axes: the face centres of a box-like shape, the vertices of an
  // octahedral one (e = 2).
  const Superquadric box(Vector3d(0.02, 0.03, 0.05), 0.1, 0.1);
  EXPECT_LT((box.SupportPointO(Vector3d(0, 0, 1)) - Vector3d(0, 0, 0.05)).norm(), 1e-12);
  const Superquadric octahedron(Vector3d(0.02, 0.03, 0.05), 2.0, 2.0);
  EXPECT_LT((octahedron.SupportPointO(Vector3d(0.1, -1, 0.2)) - Vector3d(0, -0.03, 0)).norm(),
            1e-12);
}

TEST(Superquadric, StableForFarPointsNearCentreAndSmallExponents) {
  const Superquadric sq(Vector3d(0.02, 0.05, 0.1), kMinExponent, kMinExponent);
  for (const Vector3d& p : {Vector3d(1e6, -1e6, 1e6), Vector3d(1e-200, 0, 0), Vector3d(0, 0, 0),
                            Vector3d(0, 0, 1e-3), Vector3d(0, 3.0, 0)}) {
    EXPECT_FALSE(std::isnan(sq.LogInsideOutsideO(p))) << p.transpose();
    EXPECT_TRUE(std::isfinite(sq.SignedRadialDistanceO(p))) << p.transpose();
    EXPECT_TRUE(sq.NormalO(p).allFinite()) << p.transpose();
  }
  EXPECT_NEAR(sq.SignedRadialDistanceO(Vector3d(1e6, 0, 0)), 1e6 - 0.02, 1e-6);
  EXPECT_NEAR(sq.SignedRadialDistanceO(Vector3d(1e-200, 0, 0)), -0.02, 1e-12);
  EXPECT_DOUBLE_EQ(sq.SignedRadialDistanceO(Vector3d::Zero()), -0.02);
  EXPECT_NEAR(sq.SignedRadialDistanceO(Vector3d(0, 0, 1e-3)), 1e-3 - 0.1, 1e-12);
}

TEST(Superquadric, CurvatureMatchesFiniteDifferencesOfParametricCurve) {
  for (double e : {0.2, 0.5, 1.0, 1.4, 1.9}) {
    const double a = 0.04, b = 0.07;
    for (double t = 0.05; t < kPi / 2 - 0.04; t += 0.1) {
      // Signed curvature of (x(t), y(t)) = (a cos^e t, b sin^e t) by central differences.
      const double h = 1e-4;
      auto x = [&](double s) { return a * SignedPow(std::cos(s), e); };
      auto y = [&](double s) { return b * SignedPow(std::sin(s), e); };
      const double x1 = (x(t + h) - x(t - h)) / (2 * h), y1 = (y(t + h) - y(t - h)) / (2 * h);
      const double x2 = (x(t + h) - 2 * x(t) + x(t - h)) / (h * h);
      const double y2 = (y(t + h) - 2 * y(t) + y(t - h)) / (h * h);
      const double fd = (x1 * y2 - x2 * y1) / std::pow(x1 * x1 + y1 * y1, 1.5);
      const double k = SuperellipseCurvature(a, b, e, t);
      EXPECT_GT(k, 0.0);
      EXPECT_NEAR(k, fd, 1e-4 * std::abs(fd) + 1e-6) << "e " << e << " t " << t;
    }
  }
}

TEST(Superquadric, CurvatureAtAxesIsFlatEllipticOrCorner) {
  EXPECT_EQ(SuperellipseCurvature(0.04, 0.07, 0.5, 0.0), 0.0);
  EXPECT_NEAR(SuperellipseCurvature(0.04, 0.07, 1.0, 0.0), 0.04 / (0.07 * 0.07), 1e-9);
  EXPECT_NEAR(SuperellipseCurvature(0.04, 0.07, 1.0, kPi / 2), 0.07 / (0.04 * 0.04), 1e-9);
  EXPECT_TRUE(std::isinf(SuperellipseCurvature(0.04, 0.07, 1.5, 0.0)));
  // For e < 1 the least curved points are on the axes, for e > 1 at 45 degrees
  // (thesis fig. 3.4.2): "minimum curvature" must pick the flattest point.
  EXPECT_LT(SuperellipseCurvature(0.05, 0.05, 0.5, 0.01),
            SuperellipseCurvature(0.05, 0.05, 0.5, kPi / 4));
  EXPECT_GT(SuperellipseCurvature(0.05, 0.05, 1.5, 0.01),
            SuperellipseCurvature(0.05, 0.05, 1.5, kPi / 4));
  const Superquadric sq(Vector3d(0.04, 0.05, 0.06), 0.5, 1.0);
  EXPECT_THROW(PrincipalCurvature(sq, PrincipalPlane::kXY, 2.0), std::invalid_argument);
}

TEST(Superquadric, ThrowsWithMessageOnInvalidParameters) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([] { Superquadric(Vector3d(0.01, -0.02, 0.03), 1, 1); },
              testing::ThrowsMessage<std::invalid_argument>(
                  testing::HasSubstr("semi-axis a2 = -0.02 m is outside")));
  EXPECT_THAT([] { Superquadric(Vector3d(0.01, 0.02, 0.03), 2.5, 1); },
              testing::ThrowsMessage<std::invalid_argument>(
                  testing::HasSubstr("exponent e1 = 2.5 is outside [0.1, 2]")));
  EXPECT_THROW(Superquadric(Vector3d(nan, 0.02, 0.03), 1, 1), std::invalid_argument);
  EXPECT_THROW(Superquadric(Vector3d(0.01, 0.02, 0.03), 1, nan), std::invalid_argument);
  Eigen::Isometry3d skew = Eigen::Isometry3d::Identity();
  skew.linear()(0, 1) = 0.5;
  EXPECT_THAT([&] { Superquadric(Vector3d(0.01, 0.02, 0.03), 1, 1, skew); },
              testing::ThrowsMessage<std::invalid_argument>(
                  testing::HasSubstr("not a finite rigid transform")));
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation().x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Superquadric(Vector3d(0.01, 0.02, 0.03), 1, 1, far), std::invalid_argument);
}

}  // namespace
}  // namespace sqgrasp

namespace sqgrasp {
namespace {

TEST(Superquadric, SurfacePointAtPolesAndAxesIsExactForSmallExponents) {
  const Superquadric sq(Eigen::Vector3d(0.02, 0.05, 0.1), kMinExponent, kMinExponent);
  EXPECT_TRUE(sq.SurfacePointO(kPi / 2, 0.3).isApprox(Eigen::Vector3d(0, 0, 0.1)));
  EXPECT_TRUE(sq.SurfacePointO(-kPi / 2, 0.3).isApprox(Eigen::Vector3d(0, 0, -0.1)));
  EXPECT_NEAR(sq.SurfacePointO(0.0, kPi / 2).x(), 0.0, 1e-15);
  EXPECT_NEAR(sq.SurfacePointO(0.0, kPi).y(), 0.0, 1e-15);
  EXPECT_NEAR(sq.SurfacePointO(0.0, -kPi).y(), 0.0, 1e-15);
}

}  // namespace
}  // namespace sqgrasp
