#include "sqgrasp/grasp/collision_world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "sqgrasp/geometry/sampling.h"

namespace sqgrasp {
namespace {

using Eigen::Vector3d;

const Plane kTable(Vector3d::UnitZ(), 0.0);
const Vector3d kCamera(0.0, 0.0, 1.0);

Eigen::Isometry3d At(const Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p;
  return X;
}

CollisionWorld WorldOf(const std::vector<Superquadric>& objects, bool exact,
                       double spacing_m = 0.005) {
  CollisionWorldOptions options;
  options.exact_models = exact;
  options.model_sample_spacing_m = spacing_m;
  return CollisionWorld(objects, kTable, {}, kCamera, options);
}

TEST(CollisionWorld, TheExactTestRejectsANearMissTheSamplesPass) {
  // A flat pad 4 cm square and 2 mm thick, tangent to a ball of 3 cm
  // radius and dipping 0.3 mm into it 12 mm off the pad's centre: the
  // overlap is a cap 8 mm across that holds none of the pad's corners or its
  // centre. Of the pads around the ball, one whose cap lies between the
  // surface samples (1 cm apart) is taken (the premise, asserted).
  const Vector3d c(0, 0, 0.05);
  const Superquadric ball({0.03, 0.03, 0.03}, 1.0, 1.0, At(c));
  const Vector3d half(0.02, 0.02, 0.001);
  const double spacing = 0.01;
  const std::vector<Vector3d> samples = SampleEqualDistance(ball, spacing);
  const auto pad_at = [&](double polar, double azimuth, double lift) {
    const Vector3d d(std::sin(polar) * std::cos(azimuth), std::sin(polar) * std::sin(azimuth),
                     std::cos(polar));
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), d).toRotationMatrix();
    X.translation() =
        c + (0.03 - 0.0003 + lift + half.z()) * d + X.linear() * Vector3d(0.012, 0, 0);
    return X;
  };
  const auto samples_in = [&](const Eigen::Isometry3d& X) {
    int inside = 0;
    for (const Vector3d& p : samples) {
      inside += ((X.inverse() * p).cwiseAbs().array() <= half.array()).all();
    }
    return inside;
  };
  double polar = 0.5, azimuth = 0.0;
  for (; polar < 1.2 && samples_in(pad_at(polar, azimuth, 0.0)) > 0;) {
    azimuth += 0.05;
    if (azimuth > 6.28) {
      azimuth = 0.0;
      polar += 0.1;
    }
  }
  ASSERT_LT(polar, 1.2) << "no pad between the samples";
  const Eigen::Isometry3d X_WB = pad_at(polar, azimuth, 0.0);
  const CollisionWorld sampled = WorldOf({ball}, false, spacing);
  EXPECT_EQ(sampled.CountInBox(X_WB, half, 0.0, 0).models, 0);
  EXPECT_FALSE(sampled.BoxCornerInsideModel(X_WB, half));
  EXPECT_FALSE(sampled.BoxHitsModel(X_WB, half));
  const CollisionWorld exact = WorldOf({ball}, true);
  EXPECT_TRUE(exact.BoxHitsModel(X_WB, half));
  EXPECT_EQ(exact.num_model_points(), 0);  // nothing is sampled
  // 0.6 mm farther out it clears the ball by 0.3 mm: the exact test says so.
  EXPECT_FALSE(exact.BoxHitsModel(pad_at(polar, azimuth, 0.0006), half));
}

TEST(CollisionWorld, TheExactTestAgreesWithDenseSamplingOnRandomBoxes) {
  // Boxes around a rounded box-like model: a hit exactly when a dense grid
  // of the box's points (1 mm) has one inside the model, up to that grid's
  // resolution (boxes within 1.5 mm of touching are not compared).
  const Superquadric model({0.03, 0.02, 0.04}, 0.4, 0.7, At(Vector3d(0, 0, 0.04)));
  const CollisionWorld exact = WorldOf({model}, true);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> position(-0.06, 0.06), size(0.002, 0.02);
  int compared = 0, hits = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Vector3d half(size(rng), size(rng), size(rng));
    Eigen::Isometry3d X_WB = At(Vector3d(position(rng), position(rng), 0.04 + position(rng)));
    X_WB.linear() = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    bool any_inside = false, any_near = false;
    const Eigen::Vector3i n = (2.0 * half / 0.001).array().ceil().cast<int>().max(1);
    for (int i = 0; i <= n.x(); ++i) {
      for (int j = 0; j <= n.y(); ++j) {
        for (int k = 0; k <= n.z(); ++k) {
          const Vector3d f(2.0 * i / n.x() - 1, 2.0 * j / n.y() - 1, 2.0 * k / n.z() - 1);
          const double d = model.SignedRadialDistance(X_WB * f.cwiseProduct(half));
          any_inside |= d < 0.0;
          any_near |= std::abs(d) < 0.0015;
        }
      }
    }
    if (any_near && !any_inside) continue;
    ++compared;
    hits += any_inside;
    EXPECT_EQ(exact.BoxHitsModel(X_WB, half), any_inside) << "trial " << trial;
  }
  EXPECT_GT(compared, 300);
  EXPECT_GT(hits, 30);
  EXPECT_LT(hits, compared - 30);
}

TEST(CollisionWorld, AModelIsNoObstacleWhereTheViewShowsEmptySpace) {
  // A camera 1 m above a table sees the table through the region where a
  // (wrong) model of a neighbour claims a solid: the rays prove it empty.
  const Superquadric guess({0.03, 0.03, 0.03}, 1.0, 1.0, At(Vector3d(0, 0, 0.05)));
  std::vector<Vector3d> view;
  for (double x = -0.2; x <= 0.2; x += 0.002) {
    for (double y = -0.2; y <= 0.2; y += 0.002) view.emplace_back(x, y, 0.0);
  }
  const Vector3d half(0.005, 0.005, 0.005);
  for (const bool exact : {true, false}) {
    CollisionWorldOptions options;
    options.exact_models = exact;
    options.view_points_W = view;
    const CollisionWorld with_view(std::vector<Superquadric>{guess}, kTable, {}, kCamera, options);
    EXPECT_TRUE(with_view.InObservedFreeSpace(Vector3d(0, 0, 0.05)));
    EXPECT_FALSE(with_view.InObservedFreeSpace(Vector3d(0, 0, 0.005)));   // within the margin
    EXPECT_FALSE(with_view.InObservedFreeSpace(Vector3d(0, 0, -0.05)));   // behind the table
    EXPECT_FALSE(with_view.InObservedFreeSpace(Vector3d(0.5, 0, 0.05)));  // no ray there
    EXPECT_FALSE(with_view.BoxHitsModel(At(Vector3d(0, 0, 0.05)), half)) << exact;
    options.view_points_W = {};
    const CollisionWorld no_view(std::vector<Superquadric>{guess}, kTable, {}, kCamera, options);
    EXPECT_TRUE(no_view.BoxHitsModel(At(Vector3d(0, 0, 0.05)), half)) << exact;
    // The same ball where the view saw a surface in front of it: not free.
    std::vector<Vector3d> roof = view;
    for (Vector3d& p : roof) p.z() = 0.2;
    options.view_points_W = roof;
    const CollisionWorld hidden(std::vector<Superquadric>{guess}, kTable, {}, kCamera, options);
    EXPECT_TRUE(hidden.BoxHitsModel(At(Vector3d(0, 0, 0.05)), half)) << exact;
  }
}

TEST(CollisionWorld, RefusesBadOptions) {
  const Superquadric ball({0.03, 0.03, 0.03}, 1.0, 1.0, At(Vector3d(0, 0, 0.05)));
  CollisionWorldOptions options;
  options.num_threads = -1;
  EXPECT_THROW(CollisionWorld({ball}, kTable, {}, kCamera, options), std::invalid_argument);
  options = CollisionWorldOptions();
  options.exact_models = false;
  options.model_sample_spacing_m = 0.0;
  EXPECT_THROW(CollisionWorld({ball}, kTable, {}, kCamera, options), std::invalid_argument);
  options = CollisionWorldOptions();
  options.free_space_margin_m = std::nan("");
  EXPECT_THROW(CollisionWorld({ball}, kTable, {}, kCamera, options), std::invalid_argument);
}

}  // namespace
}  // namespace sqgrasp
