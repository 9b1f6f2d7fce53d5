#include "sqgrasp/synthetic/clutter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "sqgrasp/common/angles.h"

namespace sqgrasp {
namespace {

TEST(RandomClutter, ObjectsRestOnTheTableWithoutOverlapAndClose) {
  std::mt19937_64 rng(5);
  ClutterOptions options;
  options.num_objects = 10;
  const std::vector<Superquadric> objects = RandomClutter(rng, options);
  ASSERT_EQ(objects.size(), 10u);
  for (size_t i = 0; i < objects.size(); ++i) {
    // Lowest point on the table z = 0.
    EXPECT_NEAR(-objects[i].Support(-Eigen::Vector3d::UnitZ()), 0.0, 1e-9);
    // No two objects share a point: sample i's surface, test against j.
    for (size_t j = 0; j < objects.size(); ++j) {
      if (i == j) continue;
      for (int k = 0; k < 200; ++k) {
        const double eta = -kPi / 2 + kPi * (k % 20 + 0.5) / 20;
        const double omega = 2 * kPi * (k / 20 + 0.5) / 10;
        const Eigen::Vector3d p = objects[i].SurfacePoint(eta, omega);
        ASSERT_GT(objects[j].InsideOutside(p), 1.0 - 1e-6) << i << " inside " << j;
      }
    }
  }
  // Packed: every object is within a few footprints of the origin.
  for (const Superquadric& object : objects) {
    EXPECT_LT(object.center_W().head<2>().norm(), 0.4);
  }
}

TEST(RandomClutter, IsDeterministicAndRejectsBadOptions) {
  std::mt19937_64 a(9), b(9);
  const auto first = RandomClutter(a);
  const auto second = RandomClutter(b);
  ASSERT_EQ(first.size(), second.size());
  for (size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(first[i].center_W(), second[i].center_W());
  }
  ClutterOptions options;
  options.num_objects = 0;
  EXPECT_THROW(RandomClutter(a, options), std::invalid_argument);
  options = ClutterOptions();
  options.max_gap_m = -1.0;
  try {
    RandomClutter(a, options);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_gap_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sqgrasp
