#include "sqgrasp/fitting/residual.h"

#include <gtest/gtest.h>

#include <random>

#include "sqgrasp/geometry/superquadric.h"

namespace sqgrasp {
namespace {

using Eigen::Vector3d;

// Central differences of EvaluateResidual in the point and shape parameters.
void ExpectJacobiansMatchFiniteDifferences(ResidualKind kind, const ShapeVector& s,
                                           const Vector3d& p) {
  const PointResidual res = EvaluateResidual(kind, s, p);
  ASSERT_TRUE(res.valid);
  for (int k = 0; k < 3; ++k) {
    const double h = 1e-7;
    Vector3d lo = p, hi = p;
    lo[k] -= h;
    hi[k] += h;
    const double fd = (EvaluateResidual(kind, s, hi).r - EvaluateResidual(kind, s, lo).r) / (2 * h);
    EXPECT_NEAR(res.J_r_pO[k], fd, 1e-5 * (1 + std::abs(fd)))
        << "d/dp" << k << " shape " << s.transpose() << " p " << p.transpose();
  }
  for (int k = 0; k < 5; ++k) {
    const double h = 1e-7;
    ShapeVector lo = s, hi = s;
    lo[k] -= h;
    hi[k] += h;
    const double fd = (EvaluateResidual(kind, hi, p).r - EvaluateResidual(kind, lo, p).r) / (2 * h);
    EXPECT_NEAR(res.J_r_shape[k], fd, 1e-5 * (1 + std::abs(fd)))
        << "d/ds" << k << " shape " << s.transpose() << " p " << p.transpose();
  }
}

TEST(Residual, RadialMatchesSuperquadricSignedRadialDistance) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> axis(0.01, 0.1), exponent(0.1, 1.9), coord(-0.2, 0.2);
  for (int i = 0; i < 500; ++i) {
    ShapeVector s;
    s << axis(rng), axis(rng), axis(rng), exponent(rng), exponent(rng);
    const Vector3d p(coord(rng), coord(rng), coord(rng));
    const Superquadric sq(s.head<3>(), s[3], s[4]);
    EXPECT_NEAR(EvaluateResidual(ResidualKind::kRadial, s, p).r, sq.SignedRadialDistanceO(p),
                1e-12);
    const double solina =
        std::sqrt(s.head<3>().prod()) * (std::pow(sq.InsideOutsideO(p), s[3]) - 1.0);
    EXPECT_NEAR(EvaluateResidual(ResidualKind::kSolina, s, p).r, solina,
                1e-9 * (1 + std::abs(solina)));
  }
}

TEST(Residual, AnalyticJacobiansMatchFiniteDifferences) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> axis(0.01, 0.1), exponent(0.2, 1.9), coord(-0.15, 0.15);
  for (ResidualKind kind : {ResidualKind::kRadial, ResidualKind::kSolina}) {
    for (int i = 0; i < 300; ++i) {
      ShapeVector s;
      s << axis(rng), axis(rng), axis(rng), exponent(rng), exponent(rng);
      // Points near the surface, where the fit spends its time, and far ones.
      const Superquadric sq(s.head<3>(), s[3], s[4]);
      const Vector3d dir = Vector3d(coord(rng), coord(rng), coord(rng)).normalized();
      const double surface = -sq.SignedRadialDistanceO(1e-9 * dir) + 1e-9;
      for (double scale : {0.7, 1.0, 1.05, 3.0}) {
        ExpectJacobiansMatchFiniteDifferences(kind, s, scale * surface * dir);
      }
    }
  }
}

TEST(Residual, FiniteOnAxesAndPlanesWithSmallExponents) {
  ShapeVector s;
  s << 0.03, 0.05, 0.08, 0.1, 0.1;
  for (const Vector3d& p : {Vector3d(0.04, 0, 0), Vector3d(0, 0, 0.09), Vector3d(0.02, 0.03, 0),
                            Vector3d(0, 0, 0), Vector3d(1e3, 1e3, 1e3)}) {
    for (ResidualKind kind : {ResidualKind::kRadial, ResidualKind::kSolina}) {
      const PointResidual res = EvaluateResidual(kind, s, p);
      if (p.isZero()) {
        EXPECT_FALSE(res.valid);
        continue;
      }
      EXPECT_TRUE(res.valid) << p.transpose();
      EXPECT_TRUE(std::isfinite(res.r));
    }
  }
  // On the z axis only a3 and e1 move the surface crossing.
  const PointResidual on_axis = EvaluateResidual(ResidualKind::kRadial, s, Vector3d(0, 0, 0.1));
  EXPECT_NEAR(on_axis.r, 0.02, 1e-12);
  EXPECT_DOUBLE_EQ(on_axis.J_r_shape[0], 0.0);
  EXPECT_DOUBLE_EQ(on_axis.J_r_shape[1], 0.0);
  EXPECT_NEAR(on_axis.J_r_shape[2], -1.0, 1e-12);
}

}  // namespace
}  // namespace sqgrasp

namespace sqgrasp {
namespace {

TEST(Residual, PoseJacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> axis(0.02, 0.1), exponent(0.3, 1.8), coord(-0.1, 0.1);
  std::normal_distribution<double> gauss;
  for (ResidualKind kind : {ResidualKind::kRadial, ResidualKind::kSolina}) {
    for (int i = 0; i < 200; ++i) {
      ShapeVector s;
      s << axis(rng), axis(rng), axis(rng), exponent(rng), exponent(rng);
      const Eigen::Matrix3d R = Eigen::Quaterniond(gauss(rng), gauss(rng), gauss(rng), gauss(rng))
                                    .normalized()
                                    .toRotationMatrix();
      const Vector3d t(coord(rng), coord(rng), coord(rng));
      const Vector3d p = t + Vector3d(coord(rng), coord(rng), coord(rng));
      Eigen::Matrix<double, 1, 11> J;
      const PointResidual res = EvaluateResidualWithPose(kind, s, R, t, p, &J);
      ASSERT_TRUE(res.valid);
      const double h = 1e-7;
      for (int k = 0; k < 11; ++k) {
        auto eval = [&](double step) {
          ShapeVector ss = s;
          Vector3d tt = t;
          Eigen::Matrix3d RR = R;
          if (k < 5)
            ss[k] += step;
          else if (k < 8)
            tt[k - 5] += step;
          else
            RR = R * Eigen::AngleAxisd(step, Vector3d::Unit(k - 8)).toRotationMatrix();
          return EvaluateResidualWithPose(kind, ss, RR, tt, p, nullptr).r;
        };
        const double fd = (eval(h) - eval(-h)) / (2 * h);
        EXPECT_NEAR(J[k], fd, 1e-5 * (1 + std::abs(fd))) << "parameter " << k;
      }
    }
  }
}

}  // namespace
}  // namespace sqgrasp

namespace sqgrasp {
namespace {

TEST(Residual, BatchEvaluationMatchesPointwise) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> axis(0.02, 0.1), exponent(0.1, 1.9), coord(-0.15, 0.15);
  for (ResidualKind kind : {ResidualKind::kRadial, ResidualKind::kSolina}) {
    for (int trial = 0; trial < 20; ++trial) {
      ShapeVector s;
      s << axis(rng), axis(rng), axis(rng), exponent(rng), exponent(rng);
      const Eigen::Matrix3d R =
          Eigen::AngleAxisd(coord(rng) * 10, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
      const Vector3d t(coord(rng), coord(rng), coord(rng));
      std::vector<Vector3d> points;
      for (int i = 0; i < 50; ++i)
        points.push_back(t + Vector3d(coord(rng), coord(rng), coord(rng)));
      points.push_back(t);                                        // the centre: invalid
      points.push_back(t + R * Vector3d(0, 0, 0.05));             // on the canonical z axis
      if (trial == 0) points.push_back(t + Vector3d(1e9, 0, 0));  // forces the scalar path
      Eigen::VectorXd r;
      ResidualJacobian J;
      const int valid = EvaluateResidualsWithPose(kind, s, R, t, points, &r, &J);
      int expected_valid = 0;
      for (size_t i = 0; i < points.size(); ++i) {
        Eigen::Matrix<double, 1, 11> row;
        const PointResidual res = EvaluateResidualWithPose(kind, s, R, t, points[i], &row);
        expected_valid += res.valid;
        if (!res.valid) {
          EXPECT_TRUE(std::isnan(r[i]));
          EXPECT_TRUE(J.row(i).isZero());
          continue;
        }
        EXPECT_NEAR(r[i], res.r, 1e-12 * (1 + std::abs(res.r)));
        // Round-off grows with the distance of the point (1e9 m for the far one).
        EXPECT_LT((J.row(i) - row).norm(), 1e-9 * (1 + row.norm()) * (1 + points[i].norm()))
            << "point " << i;
      }
      EXPECT_EQ(valid, expected_valid);
    }
  }
}

}  // namespace
}  // namespace sqgrasp
