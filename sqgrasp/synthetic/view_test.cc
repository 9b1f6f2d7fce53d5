#include "sqgrasp/synthetic/view.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sqgrasp/common/angles.h"

namespace sqgrasp {
namespace {

Superquadric MovedTo(const Superquadric& sq, double x, double y) {
  Eigen::Isometry3d X_WO = sq.X_WO();
  X_WO.translation().x() = x;
  X_WO.translation().y() = y;
  return sq.WithPose(X_WO);
}

int CountLabel(const SyntheticView& view, int label) {
  return static_cast<int>(std::count(view.labels.begin(), view.labels.end(), label));
}

TEST(RandomRestingSuperquadric, RestsOnTheTableUprightOrLying) {
  std::mt19937_64 rng(61);
  RandomShapeOptions options;
  options.lying_fraction = 0.5;
  int num_lying = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Superquadric sq = RandomRestingSuperquadric(rng, options);
    // The lowest point touches z = 0 and the centre is above the origin.
    EXPECT_NEAR(sq.Support(-Eigen::Vector3d::UnitZ()), 0.0, 1e-12);
    EXPECT_NEAR(sq.center_W().head<2>().norm(), 0.0, 1e-15);
    // Exactly one canonical axis is vertical; the centre height is its semi-axis.
    const Eigen::Vector3d up_O = sq.X_WO().linear().transpose() * Eigen::Vector3d::UnitZ();
    int vertical;
    EXPECT_NEAR(up_O.cwiseAbs().maxCoeff(&vertical), 1.0, 1e-12);
    EXPECT_NEAR(sq.center_W().z(), sq.semi_axes()[vertical], 1e-12);
    EXPECT_NEAR(sq.SupportO(-up_O), sq.center_W().z(), 1e-12);
    if (vertical != 2) ++num_lying;
    EXPECT_GE(sq.semi_axes().minCoeff(), options.min_semi_axis_m);
    EXPECT_LE(sq.semi_axes().maxCoeff(), options.max_semi_axis_m);
    EXPECT_GE(std::min(sq.e1(), sq.e2()), options.min_exponent);
    EXPECT_LE(std::max(sq.e1(), sq.e2()), options.max_exponent);
  }
  EXPECT_GT(num_lying, 70);
  EXPECT_LT(num_lying, 130);
}

TEST(RandomRestingSuperquadric, AlwaysUprightWithZeroLyingFraction) {
  std::mt19937_64 rng(62);
  RandomShapeOptions options;
  options.lying_fraction = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const Superquadric sq = RandomRestingSuperquadric(rng, options);
    EXPECT_NEAR((sq.X_WO().linear() * Eigen::Vector3d::UnitZ()).z(), 1.0, 1e-12);
  }
}

TEST(RandomRestingSuperquadric, ThrowsForBadOptions) {
  std::mt19937_64 rng(1);
  RandomShapeOptions options;
  options.min_semi_axis_m = 0.2;
  EXPECT_THAT([&] { RandomRestingSuperquadric(rng, options); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("ordered")));
  options = {};
  options.lying_fraction = 1.5;
  EXPECT_THROW(RandomRestingSuperquadric(rng, options), std::invalid_argument);
}

TEST(RandomCameraPose, LooksAtTargetFromRangeWithProperRotation) {
  std::mt19937_64 rng(63);
  const CameraPlacementOptions options;
  const Eigen::Vector3d target(0.1, -0.05, 0.04);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Isometry3d X_WC = RandomCameraPose(rng, target, options);
    const Eigen::Matrix3d R = X_WC.linear();
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    const Eigen::Vector3d to_target = target - X_WC.translation();
    const double distance = to_target.norm();
    EXPECT_GE(distance, options.min_distance_m - 1e-12);
    EXPECT_LE(distance, options.max_distance_m + 1e-12);
    // +z of C points at the target.
    EXPECT_NEAR(R.col(2).dot(to_target / distance), 1.0, 1e-12);
    const double elevation = std::asin(-R.col(2).z());
    EXPECT_GE(elevation, options.min_elevation_rad - 1e-12);
    EXPECT_LE(elevation, options.max_elevation_rad + 1e-12);
    // +x is horizontal, +y points down in the image (towards the table).
    EXPECT_NEAR(R.col(0).z(), 0.0, 1e-12);
    EXPECT_LT(R.col(1).z(), 0.0);
  }
}

TEST(RandomCameraPose, ThrowsForBadOptions) {
  std::mt19937_64 rng(1);
  CameraPlacementOptions options;
  options.max_distance_m = 0.1;
  EXPECT_THAT([&] { RandomCameraPose(rng, Eigen::Vector3d::Zero(), options); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("distance")));
  options = {};
  options.max_elevation_rad = 2.0;
  EXPECT_THROW(RandomCameraPose(rng, Eigen::Vector3d::Zero(), options), std::invalid_argument);
}

TEST(RenderView, NoiselessPointsLieOnTheirObjectFacingTheCamera) {
  std::mt19937_64 rng(64);
  RandomShapeOptions shape_options;
  shape_options.lying_fraction = 0.3;
  for (int trial = 0; trial < 5; ++trial) {
    const std::vector<Superquadric> objects{
        MovedTo(RandomRestingSuperquadric(rng, shape_options), -0.15, 0.0),
        MovedTo(RandomRestingSuperquadric(rng, shape_options), 0.15, 0.05)};
    const Eigen::Isometry3d X_WC = RandomCameraPose(rng, Eigen::Vector3d(0, 0, 0.05));
    ViewOptions options;
    options.include_table_points = true;
    const SyntheticView view = RenderView(objects, X_WC, options, rng);
    ASSERT_EQ(view.points_C.size(), view.labels.size());
    ASSERT_EQ(view.objects_C.size(), 2u);
    EXPECT_TRUE(view.X_WC.isApprox(X_WC));
    for (std::size_t i = 0; i < view.points_C.size(); ++i) {
      const Eigen::Vector3d& p = view.points_C[i];
      const int label = view.labels[i];
      ASSERT_GE(label, -1);
      if (label == -1) {
        EXPECT_NEAR(view.table_C.SignedDistance(p), 0.0, 1e-9);
        continue;
      }
      const Superquadric& object = view.objects_C[label];
      EXPECT_LT(object.RadialDistance(p), 1e-6);
      // The camera is the origin of C.
      EXPECT_GT(object.Normal(p).dot(-p), 0.0);
    }
    EXPECT_GT(CountLabel(view, -1), 0);
    // The table is below the objects and faces the camera.
    EXPECT_GT(view.table_C.SignedDistance(Eigen::Vector3d::Zero()), 0.0);
    for (const Superquadric& object : view.objects_C) {
      EXPECT_NEAR(object.Support(-view.table_C.normal()), view.table_C.offset(), 1e-9);
    }
  }
}

TEST(RenderView, ObjectPointCountNearTarget) {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    std::mt19937_64 rng(seed);
    const std::vector<Superquadric> objects{RandomRestingSuperquadric(rng)};
    const Eigen::Isometry3d X_WC = RandomCameraPose(rng, objects[0].center_W());
    for (int target : {300, 1500}) {
      ViewOptions options;
      options.target_points = target;
      const SyntheticView view = RenderView(objects, X_WC, options, rng);
      const int count = CountLabel(view, 0);
      EXPECT_NEAR(count, target, 0.15 * target) << "seed " << seed;
      EXPECT_EQ(CountLabel(view, -1), 0);  // No table points unless asked.
    }
  }
}

TEST(RenderView, OccludedObjectGetsFewerPoints) {
  const Superquadric front(Eigen::Vector3d(0.04, 0.04, 0.06), 1.0, 1.0,
                           Eigen::Isometry3d(Eigen::Translation3d(0.2, 0.0, 0.06)));
  const Superquadric back = MovedTo(front, -0.05, 0.0);
  // Camera on the +x side, so the front object hides most of the back one.
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d z_C = Eigen::Vector3d(-1, 0, -0.3).normalized();
  const Eigen::Vector3d x_C(0, -1, 0);
  X_WC.linear() << x_C, z_C.cross(x_C), z_C;
  X_WC.translation() = Eigen::Vector3d(0.8, 0.0, 0.3);
  std::mt19937_64 rng(65);
  const SyntheticView view = RenderView({front, back}, X_WC, ViewOptions{}, rng);
  const int num_front = CountLabel(view, 0);
  const int num_back = CountLabel(view, 1);
  EXPECT_GT(num_back, 0);
  EXPECT_LT(num_back, num_front / 2);
  // Alone, the back object is fully visible.
  const SyntheticView alone = RenderView({back}, X_WC, ViewOptions{}, rng);
  EXPECT_NEAR(CountLabel(alone, 0), 1500, 0.15 * 1500);
}

TEST(RenderView, OutlierCountAndBox) {
  std::mt19937_64 rng(66);
  const std::vector<Superquadric> objects{RandomRestingSuperquadric(rng)};
  const Eigen::Isometry3d X_WC = RandomCameraPose(rng, objects[0].center_W());
  ViewOptions options;
  options.outlier_fraction = 0.1;
  options.depth_noise_m = 0.002;
  const SyntheticView view = RenderView(objects, X_WC, options, rng);
  const int num_object = CountLabel(view, 0);
  const int num_outliers = CountLabel(view, -2);
  EXPECT_EQ(num_outliers, static_cast<int>(std::llround(0.1 * num_object)));
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-1e9);
  for (std::size_t i = 0; i < view.points_C.size(); ++i) {
    if (view.labels[i] != 0) continue;
    lo = lo.cwiseMin(view.points_C[i]);
    hi = hi.cwiseMax(view.points_C[i]);
  }
  for (std::size_t i = 0; i < view.points_C.size(); ++i) {
    if (view.labels[i] != -2) continue;
    EXPECT_TRUE((view.points_C[i].array() >= lo.array() - 0.03 - 1e-12).all());
    EXPECT_TRUE((view.points_C[i].array() <= hi.array() + 0.03 + 1e-12).all());
  }
}

TEST(RenderView, DepthNoiseMovesPointsAlongTheRay) {
  std::mt19937_64 rng(67);
  const std::vector<Superquadric> objects{RandomRestingSuperquadric(rng)};
  const Eigen::Isometry3d X_WC = RandomCameraPose(rng, objects[0].center_W());
  std::mt19937_64 rng_clean(1);
  std::mt19937_64 rng_noisy(1);
  ViewOptions noisy_options;
  noisy_options.depth_noise_m = 0.002;
  const SyntheticView clean = RenderView(objects, X_WC, ViewOptions{}, rng_clean);
  const SyntheticView noisy = RenderView(objects, X_WC, noisy_options, rng_noisy);
  ASSERT_EQ(clean.points_C.size(), noisy.points_C.size());
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < clean.points_C.size(); ++i) {
    const Eigen::Vector3d& p = clean.points_C[i];
    const Eigen::Vector3d& q = noisy.points_C[i];
    EXPECT_LT(p.normalized().cross(q.normalized()).norm(), 1e-12);  // Same ray.
    sum_sq += std::pow(q.norm() - p.norm(), 2);
  }
  const double rms = std::sqrt(sum_sq / static_cast<double>(clean.points_C.size()));
  EXPECT_NEAR(rms, 0.002, 0.0002);
}

TEST(RenderView, DeterministicForASeed) {
  const auto render = [](unsigned seed) {
    std::mt19937_64 rng(seed);
    const std::vector<Superquadric> objects{RandomRestingSuperquadric(rng)};
    const Eigen::Isometry3d X_WC = RandomCameraPose(rng, objects[0].center_W());
    ViewOptions options;
    options.depth_noise_m = 0.002;
    options.outlier_fraction = 0.1;
    return RenderView(objects, X_WC, options, rng);
  };
  const SyntheticView a = render(9);
  const SyntheticView b = render(9);
  ASSERT_EQ(a.points_C.size(), b.points_C.size());
  for (std::size_t i = 0; i < a.points_C.size(); ++i) {
    EXPECT_EQ(a.points_C[i], b.points_C[i]);
    EXPECT_EQ(a.labels[i], b.labels[i]);
  }
  const SyntheticView c = render(10);
  EXPECT_FALSE(a.points_C.size() == c.points_C.size() && a.points_C == c.points_C);
}

TEST(RenderView, ThrowsForBadInput) {
  std::mt19937_64 rng(1);
  const Superquadric sq(Eigen::Vector3d(0.03, 0.03, 0.03), 1.0, 1.0,
                        Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.03)));
  const Eigen::Isometry3d X_WC = RandomCameraPose(rng, sq.center_W());
  EXPECT_THAT([&] { RenderView({}, X_WC, ViewOptions{}, rng); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("empty")));
  ViewOptions options;
  options.depth_noise_m = -1.0;
  EXPECT_THROW(RenderView({sq}, X_WC, options, rng), std::invalid_argument);
  Eigen::Isometry3d below = X_WC;
  below.translation().z() = -0.5;
  EXPECT_THAT([&] { RenderView({sq}, below, ViewOptions{}, rng); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("above the table")));
  // Camera looking away from the object.
  Eigen::Isometry3d away = X_WC;
  away.linear() =
      X_WC.linear() * Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_THAT([&] { RenderView({sq}, away, ViewOptions{}, rng); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("in front")));
}

TEST(LookAtCamera, LooksAtTheTargetWithXHorizontalAndYDown) {
  const Eigen::Vector3d eye(-0.5, 0.2, 0.6), target(0.1, 0.0, 0.05);
  const Eigen::Isometry3d X_WC = LookAtCamera(eye, target);
  EXPECT_TRUE(X_WC.linear().isUnitary(1e-12));
  EXPECT_NEAR(X_WC.linear().determinant(), 1.0, 1e-12);
  EXPECT_LT((X_WC.inverse() * target).head<2>().norm(), 1e-12);  // on the optical axis
  EXPECT_GT((X_WC.inverse() * target).z(), 0.0);                 // in front
  EXPECT_NEAR(X_WC.linear().col(0).z(), 0.0, 1e-12);             // x horizontal
  EXPECT_LT(X_WC.linear().col(1).z(), 0.0);                      // y points down
  EXPECT_THROW(LookAtCamera(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero()),
               std::invalid_argument);
}

TEST(StandingSuperquadric, RestsOnTheTableAtItsPosition) {
  const Superquadric sq =
      StandingSuperquadric(0.1, -0.2, Eigen::Vector3d(0.03, 0.04, 0.05), 0.5, 1.0, 0.3);
  EXPECT_NEAR(-sq.Support(-Eigen::Vector3d::UnitZ()), 0.0, 1e-9);
  EXPECT_NEAR(sq.Support(Eigen::Vector3d::UnitZ()), 0.10, 1e-9);
  EXPECT_EQ(sq.center_W().head<2>(), Eigen::Vector2d(0.1, -0.2));
}

}  // namespace
}  // namespace sqgrasp
