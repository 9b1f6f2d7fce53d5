#include "sqgrasp/grasp/grasp.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <string>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/geometry/sampling.h"
#include "sqgrasp/testing/grasp_checks.h"

namespace sqgrasp {
namespace {

using Eigen::Vector3d;
using ::testing::HasSubstr;

const Plane kTable(Vector3d::UnitZ(), 0.0);
const Vector3d kCamera(-0.6, 0.0, 0.5);

// A superquadric standing upright on the table z = 0 at (x, y), turned by yaw.
Superquadric Standing(double x, double y, const Vector3d& semi_axes, double e1, double e2,
                      double yaw = 0.0) {
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  X_WO.translation() = Vector3d(x, y, semi_axes.z());
  return Superquadric(semi_axes, e1, e2, X_WO);
}

// Observed points: the whole surface of every object, 4 mm apart, with 1 mm
// of noise (a denser and harder obstacle set than one view gives).
std::vector<Vector3d> SurfacePoints(const std::vector<Superquadric>& objects, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.001);
  std::vector<Vector3d> points;
  for (const Superquadric& sq : objects) {
    for (const Vector3d& p : SampleEqualDistance(sq, 0.004)) {
      points.push_back(p + Vector3d(noise(rng), noise(rng), noise(rng)));
    }
  }
  return points;
}

CollisionWorld World(const std::vector<Superquadric>& objects, const Plane& table = kTable) {
  return CollisionWorld(objects, table, SurfacePoints(objects, 3), kCamera);
}

TEST(PlanObjectGrasps, EveryGraspMeetsTheInvariantsOnRandomClutter) {
  std::mt19937_64 rng(21);
  // One horizontal semi-axis at most 35 mm: every object fits the opening one way.
  std::uniform_real_distribution<double> narrow(0.015, 0.035), axis(0.015, 0.05),
      exponent(0.1, 1.9), yaw(-kPi, kPi);
  const GripperSpec gripper = GripperPreset("franka");
  const GraspOptions options;
  int checked = 0, objects_with_grasps = 0;
  for (int scene = 0; scene < 8; ++scene) {
    std::vector<Superquadric> objects;
    for (int i = 0; i < 4; ++i) {
      objects.push_back(Standing(0.12 * (i % 2), 0.12 * (i / 2),
                                 {narrow(rng), axis(rng), axis(rng)}, exponent(rng), exponent(rng),
                                 yaw(rng)));
    }
    const CollisionWorld world = World(objects);
    for (int k = 0; k < static_cast<int>(objects.size()); ++k) {
      const ObjectGrasps result = PlanObjectGrasps(world, k, gripper, options);
      objects_with_grasps += !result.grasps.empty();
      for (std::size_t g = 0; g < result.grasps.size(); ++g) {
        const Grasp& grasp = result.grasps[g];
        EXPECT_TRUE(test::GraspMeetsInvariants(grasp, objects[k], kTable, gripper, options));
        if (g > 0) {
          EXPECT_LE(grasp.score, result.grasps[g - 1].score);
        }
        EXPECT_GE(grasp.score, 0.0);
        EXPECT_LE(grasp.score, 1.0);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 400);
  // Objects are 12 cm apart and fit the opening: nearly all are graspable.
  EXPECT_GE(objects_with_grasps, 30);
}

TEST(PlanObjectGrasps, UprightBoxIsClosedAcrossItsSmallerHorizontalSide) {
  for (const double yaw : {0.0, 0.7, -1.2}) {
    // 5 cm across x, 9 cm across y (too wide), 12 cm tall.
    const Superquadric box = Standing(0.0, 0.0, {0.025, 0.045, 0.06}, 0.1, 0.1, yaw);
    const CollisionWorld world = World({box});
    const ObjectGrasps result = PlanObjectGrasps(world, 0, GripperPreset("franka"));
    ASSERT_FALSE(result.grasps.empty()) << result.no_grasp_reason;
    const Vector3d x_axis = box.X_WO().linear().col(0);
    EXPECT_GT(std::abs(result.grasps.front().closing_W().dot(x_axis)), 1.0 - 1e-9);
    // Among horizontal closings only the 5 cm side fits the 8 cm opening.
    for (const Grasp& grasp : result.grasps) {
      if (std::abs(grasp.closing_W().z()) < 1e-6) {
        EXPECT_GT(std::abs(grasp.closing_W().dot(x_axis)), 1.0 - 1e-9);
      }
    }
    // With both sides fitting a wide gripper, the best still closes across the smaller.
    GripperSpec wide = GripperPreset("franka");
    wide.max_opening_m = 0.14;
    const ObjectGrasps wide_result = PlanObjectGrasps(world, 0, wide);
    ASSERT_FALSE(wide_result.grasps.empty());
    EXPECT_GT(std::abs(wide_result.grasps.front().closing_W().dot(x_axis)), 1.0 - 1e-9);
  }
}

TEST(PlanObjectGrasps, SphereAdmitsEveryApproachExceptFromBelow) {
  // A ball with the table far below, so that only the approach rule limits it.
  const Plane low_table(Vector3d::UnitZ(), 0.5);
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.translation() = Vector3d(0.0, 0.0, 0.03);
  const Superquadric ball({0.03, 0.03, 0.03}, 1.0, 1.0, X_WO);
  const CollisionWorld world({ball}, low_table, {}, kCamera);
  const GraspOptions options;
  const ObjectGrasps result = PlanObjectGrasps(world, 0, GripperPreset("franka"), options);
  ASSERT_FALSE(result.grasps.empty());
  for (const Grasp& grasp : result.grasps) {
    EXPECT_LE(grasp.approach_W().z(), 1e-9);
    EXPECT_TRUE(
        test::GraspMeetsInvariants(grasp, ball, low_table, GripperPreset("franka"), options));
  }
  // Every approach direction from straight down to horizontal, all around,
  // has a grasp within 12° (the sampling steps are 15°).
  for (int elevation_deg = 0; elevation_deg <= 90; elevation_deg += 10) {
    for (int azimuth_deg = 0; azimuth_deg < 360; azimuth_deg += 20) {
      const double el = elevation_deg * kPi / 180, az = azimuth_deg * kPi / 180;
      const Vector3d approach(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                              -std::sin(el));
      double best = kPi;
      for (const Grasp& grasp : result.grasps) {
        best = std::min(best, std::acos(std::clamp(grasp.approach_W().dot(approach), -1.0, 1.0)));
      }
      EXPECT_LT(best, 12.0 * kPi / 180)
          << "elevation " << elevation_deg << " azimuth " << azimuth_deg;
    }
  }
  EXPECT_EQ(result.rejected.from_below + static_cast<int>(result.grasps.size()) +
                result.rejected.friction + result.rejected.models + result.rejected.points +
                result.rejected.table + result.rejected.contacts,
            result.num_hypotheses);
}

TEST(PlanObjectGrasps, ObjectWiderThanTheOpeningHasAReason) {
  const Superquadric big = Standing(0.0, 0.0, {0.06, 0.07, 0.05}, 0.2, 0.2);
  const ObjectGrasps result = PlanObjectGrasps(World({big}), 0, GripperPreset("franka"));
  EXPECT_TRUE(result.grasps.empty());
  EXPECT_THAT(result.no_grasp_reason, HasSubstr("wider than the gripper's maximum opening"));
  EXPECT_THAT(result.no_grasp_reason, HasSubstr("0.08"));
  EXPECT_EQ(result.rejected.too_wide, result.num_hypotheses);
}

TEST(PlanObjectGrasps, FingersNeverEnterANeighbour) {
  // Two boxes 1 cm apart along y: closing along y would put a finger in the gap.
  const Superquadric left = Standing(0.0, 0.0, {0.03, 0.025, 0.05}, 0.1, 0.1);
  const Superquadric right = Standing(0.0, 0.06, {0.03, 0.025, 0.05}, 0.1, 0.1);
  const std::vector<Superquadric> objects = {left, right};
  const GripperSpec gripper = GripperPreset("franka");
  const GraspOptions options;
  for (const bool with_points : {false, true}) {
    const CollisionWorld world(objects, kTable,
                               with_points ? SurfacePoints(objects, 4) : std::vector<Vector3d>{},
                               kCamera);
    const ObjectGrasps result = PlanObjectGrasps(world, 0, gripper, options);
    ASSERT_FALSE(result.grasps.empty()) << result.no_grasp_reason;
    EXPECT_GT(result.rejected.models, 0);
    for (const Grasp& grasp : result.grasps) {
      // Dense samples of every body must lie outside the neighbour.
      for (const GripperBox& body :
           GripperBodies(gripper, grasp.width_m, options.pregrasp_distance_m)) {
        for (int i = 0; i <= 6; ++i) {
          for (int j = 0; j <= 6; ++j) {
            for (int k = 0; k <= 6; ++k) {
              const Vector3d f(i / 3.0 - 1, j / 3.0 - 1, k / 3.0 - 1);
              const Vector3d p = grasp.X_WG * (body.center_G + f.cwiseProduct(body.half_extents_m));
              ASSERT_GE(right.InsideOutside(p), 1.0) << "a body enters the neighbour";
            }
          }
        }
      }
    }
  }
}

TEST(PlanObjectGrasps, ObservedPointsBlockGrasps) {
  const Superquadric can = Standing(0.0, 0.0, {0.03, 0.03, 0.06}, 0.2, 1.0);
  const GripperSpec gripper = GripperPreset("franka");
  const ObjectGrasps free = PlanObjectGrasps(World({can}), 0, gripper);
  ASSERT_FALSE(free.grasps.empty());
  // An unmodelled obstacle (points only) as a dense slab over the whole can.
  std::vector<Vector3d> points = SurfacePoints({can}, 5);
  for (double x = -0.1; x <= 0.1; x += 0.004) {
    for (double y = -0.1; y <= 0.1; y += 0.004) points.emplace_back(x, y, 0.16);
  }
  const CollisionWorld blocked({can}, kTable, points, kCamera);
  const ObjectGrasps result = PlanObjectGrasps(blocked, 0, gripper);
  EXPECT_GT(result.rejected.points, 0);
  EXPECT_LT(result.grasps.size(), free.grasps.size());
  for (const Grasp& grasp : result.grasps) {
    // What remains comes from the side, under the slab.
    EXPECT_GT(std::acos(-grasp.approach_W().z()), 30.0 * kPi / 180);
  }
}

TEST(PlanObjectGrasps, AThinRodOfPointsBlocksTheFingersItCrosses) {
  // A vertical rod beside a can, as the 1 cm obstacle cells of a real cloud
  // give it: one point per centimetre.
  const Superquadric can = Standing(0.0, 0.0, {0.025, 0.025, 0.05}, 0.2, 1.0);
  std::vector<Vector3d> rod;
  for (double z = 0.015; z < 0.2; z += 0.01) rod.emplace_back(0.0, 0.036, z);
  const GripperSpec gripper = GripperPreset("franka");
  const GraspOptions options;
  const CollisionWorld world({can}, kTable, rod, kCamera);
  const ObjectGrasps result = PlanObjectGrasps(world, 0, gripper, options);
  ASSERT_FALSE(result.grasps.empty()) << result.no_grasp_reason;
  EXPECT_GT(result.rejected.points, 0);
  for (const Grasp& grasp : result.grasps) {
    for (const GripperBox& body :
         GripperBodies(gripper, grasp.width_m, options.pregrasp_distance_m)) {
      for (const Vector3d& p : rod) {
        const Vector3d q = grasp.X_WG.inverse() * p - body.center_G;
        const Vector3d shrunk = (body.half_extents_m.array() - options.point_tolerance_m).matrix();
        EXPECT_FALSE((q.cwiseAbs().array() <= shrunk.array()).all()) << "a rod point in a body";
      }
    }
  }
}

TEST(PlanObjectGrasps, ObjectNarrowerThanTheMinimumOpeningIsRejected) {
  GripperSpec gripper = GripperPreset("franka");
  gripper.min_opening_m = 0.03;
  const Superquadric thin = Standing(0.0, 0.0, {0.011, 0.011, 0.05}, 0.2, 1.0);
  const ObjectGrasps result = PlanObjectGrasps(World({thin}), 0, gripper);
  EXPECT_TRUE(result.grasps.empty());
  EXPECT_GT(result.rejected.too_narrow, 0);
  EXPECT_THAT(result.no_grasp_reason, HasSubstr("narrower than the minimum opening"));
}

TEST(PlanObjectGrasps, LowBoxIsGraspedFromAbove) {
  // 4 cm x 6 cm x 2 cm high: the pads overlap it while the fingertips stay
  // clear of the table.
  const Superquadric low = Standing(0.0, 0.0, {0.02, 0.03, 0.01}, 0.1, 0.1);
  const GraspOptions options;
  const ObjectGrasps result = PlanObjectGrasps(World({low}), 0, GripperPreset("franka"), options);
  ASSERT_FALSE(result.grasps.empty()) << result.no_grasp_reason;
  EXPECT_LT(std::acos(-result.grasps.front().approach_W().z()), 1e-6);
  for (const Grasp& grasp : result.grasps) {
    EXPECT_TRUE(test::GraspMeetsInvariants(grasp, low, kTable, GripperPreset("franka"), options));
  }
  // A 6 mm high chip is too flat for the Franka fingers, whose tips stay
  // 5 mm above the table: the reason says so.
  const Superquadric chip = Standing(0.0, 0.0, {0.02, 0.03, 0.003}, 0.1, 0.1);
  const ObjectGrasps flat = PlanObjectGrasps(World({chip}), 0, GripperPreset("franka"), options);
  EXPECT_TRUE(flat.grasps.empty());
  EXPECT_GT(flat.rejected.shallow, 0);
  EXPECT_THAT(flat.no_grasp_reason, HasSubstr("cannot reach the object"));
}

TEST(PlanObjectGrasps, ALowWideBoxFitsTheFingersOfEveryPreset) {
  // 3 cm high and 1 cm narrower than the opening, 12 cm long: the pads
  // overlap it by the required 1 cm while the fingertips clear the table,
  // for every preset's real finger geometry.
  for (const std::string& name : GripperPresetNames()) {
    const GripperSpec gripper = GripperPreset(name);
    const double across = gripper.max_opening_m - 0.01;
    const Superquadric low = Standing(0.0, 0.0, {0.5 * across, 0.06, 0.015}, 0.1, 0.1);
    const GraspOptions options;
    const ObjectGrasps result = PlanObjectGrasps(World({low}), 0, gripper, options);
    ASSERT_FALSE(result.grasps.empty()) << name << ": " << result.no_grasp_reason;
    for (const Grasp& grasp : result.grasps) {
      EXPECT_TRUE(test::GraspMeetsInvariants(grasp, low, kTable, gripper, options)) << name;
      EXPECT_LT(std::abs(grasp.closing_W().y()), 0.5) << name;  // never along its 12 cm length
    }
    const Grasp& best = result.grasps.front();
    EXPECT_GT(std::abs(best.closing_W().x()), 0.99) << name;  // across its 7-8 cm side
    // One of them straight from above.
    EXPECT_TRUE(std::any_of(result.grasps.begin(), result.grasps.end(), [](const Grasp& grasp) {
      return std::acos(-grasp.approach_W().z()) < 1e-6;
    })) << name;
  }
}

TEST(PlanObjectGrasps, AnObjectBoxedInOnThreeSidesIsTakenAboveLowNeighboursOrSaysWhy) {
  // A 14 cm high box with boxes 8 mm away on three sides (+x, −x, +y): every
  // closing line puts a finger towards one of them. 6 cm high neighbours
  // leave the fingers room above them; 14 cm high ones leave none, and the
  // reason names the collisions.
  const Superquadric target = Standing(0.0, 0.0, {0.025, 0.025, 0.07}, 0.1, 0.1);
  const GripperSpec gripper = GripperPreset("franka");
  const GraspOptions options;
  for (const double neighbour_half_height : {0.03, 0.07}) {
    const std::vector<Superquadric> objects = {
        target, Standing(0.058, 0.0, {0.025, 0.05, neighbour_half_height}, 0.1, 0.1),
        Standing(-0.058, 0.0, {0.025, 0.05, neighbour_half_height}, 0.1, 0.1),
        Standing(0.0, 0.058, {0.025, 0.025, neighbour_half_height}, 0.1, 0.1)};
    const ObjectGrasps result = PlanObjectGrasps(World(objects), 0, gripper, options);
    if (neighbour_half_height < 0.05) {
      ASSERT_FALSE(result.grasps.empty()) << result.no_grasp_reason;
      for (const Grasp& grasp : result.grasps) {
        EXPECT_TRUE(test::GraspMeetsInvariants(grasp, target, kTable, gripper, options));
        for (const GripperBox& body : GripperBodies(gripper, grasp.width_m, 0.0)) {
          for (int corner = 0; corner < 8; ++corner) {
            const Vector3d sign(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
            const Vector3d p =
                grasp.X_WG * (body.center_G + sign.cwiseProduct(body.half_extents_m));
            for (std::size_t k = 1; k < objects.size(); ++k) {
              EXPECT_GT(objects[k].SignedRadialDistance(p), 0.0) << "a body enters " << k;
            }
          }
        }
      }
    } else {
      EXPECT_TRUE(result.grasps.empty());
      EXPECT_GT(result.rejected.models, 0);
      EXPECT_THAT(result.no_grasp_reason, HasSubstr("gripper hits a superquadric"));
    }
  }
}

TEST(PlanObjectGrasps, AnObjectStandingOnAnotherIsTakenClearOfIt) {
  // A 2 cm high box standing on a 6 cm high one 12 cm wide: at the lowest
  // height the fingertips would come down to the lower box's top (within
  // the 5 mm neighbour clearance); one height up they clear it by 1 cm,
  // the pads still overlapping the box by 1 cm.
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  X_WT.translation() = Vector3d(0.0, 0.0, 0.07);
  const Superquadric target({0.025, 0.025, 0.01}, 0.1, 0.1, X_WT);
  const Superquadric below = Standing(0.0, 0.0, {0.06, 0.06, 0.03}, 0.1, 0.1);
  const std::vector<Superquadric> objects = {target, below};
  const GripperSpec gripper = GripperPreset("franka");
  GraspOptions lowest_only;
  lowest_only.extra_heights = 0;
  lowest_only.sampled_headings = 0;
  const ObjectGrasps blocked = PlanObjectGrasps(World(objects), 0, gripper, lowest_only);
  EXPECT_TRUE(blocked.grasps.empty());
  EXPECT_GT(blocked.rejected.models, 0);
  const GraspOptions options;
  const ObjectGrasps result = PlanObjectGrasps(World(objects), 0, gripper, options);
  ASSERT_FALSE(result.grasps.empty()) << result.no_grasp_reason;
  for (const Grasp& grasp : result.grasps) {
    EXPECT_TRUE(test::GraspMeetsInvariants(grasp, target, kTable, gripper, options));
    EXPECT_GT(grasp.X_WG.translation().z(), 0.07);  // higher than the lowest height
    // No body corner within 5 mm of the box below.
    for (const GripperBox& body : GripperBodies(gripper, grasp.width_m, 0.0)) {
      for (int corner = 0; corner < 8; ++corner) {
        const Vector3d sign(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
        const Vector3d p = grasp.X_WG * (body.center_G + sign.cwiseProduct(body.half_extents_m));
        EXPECT_GT(below.SignedRadialDistance(p), 0.0) << "a body enters the box below";
      }
    }
  }
  // The same box on the table is not raised: no further heights are tried.
  const Superquadric on_table = Standing(0.0, 0.0, {0.025, 0.025, 0.01}, 0.1, 0.1);
  const ObjectGrasps flat = PlanObjectGrasps(World({on_table}), 0, gripper, options);
  const ObjectGrasps flat_lowest = PlanObjectGrasps(World({on_table}), 0, gripper, lowest_only);
  ASSERT_FALSE(flat.grasps.empty());
  ASSERT_EQ(flat.grasps.size(), flat_lowest.grasps.size());
  for (std::size_t k = 0; k < flat.grasps.size(); ++k) {
    EXPECT_TRUE(flat.grasps[k].X_WG.isApprox(flat_lowest.grasps[k].X_WG, 1e-12));
  }
}

TEST(PlanObjectGrasps, PastTheDeadlineOnlyTheBaseApproachesAreTried) {
  const Superquadric can = Standing(0.0, 0.0, {0.03, 0.03, 0.06}, 0.5, 1.0);
  const GripperSpec gripper = GripperPreset("franka");
  const ObjectGrasps all = PlanObjectGrasps(World({can}), 0, gripper);
  EXPECT_EQ(all.num_skipped, 0);
  GraspOptions late;
  late.deadline = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  const ObjectGrasps cut = PlanObjectGrasps(World({can}), 0, gripper, late);
  EXPECT_EQ(cut.num_hypotheses, all.num_hypotheses);
  // The base approach of each line (tilt 0) was tried, every tilted one skipped.
  const int num_tilts =
      2 * static_cast<int>(std::floor(late.tilt_range_rad / late.tilt_step_rad + 1e-9)) + 1;
  const int num_lines =
      (all.num_hypotheses - all.rejected.too_wide - all.rejected.too_narrow) / num_tilts;
  EXPECT_EQ(cut.num_skipped, num_lines * (num_tilts - 1));
  ASSERT_FALSE(cut.grasps.empty()) << cut.no_grasp_reason;
  for (const Grasp& grasp : cut.grasps) EXPECT_EQ(grasp.tilt_rad, 0.0);
  EXPECT_LT(cut.grasps.size(), all.grasps.size());
  // Each is one the full search found as well (the same stages, a subset).
  for (const Grasp& grasp : cut.grasps) {
    EXPECT_TRUE(std::any_of(all.grasps.begin(), all.grasps.end(), [&](const Grasp& other) {
      return (other.X_WG.matrix() - grasp.X_WG.matrix()).norm() < 1e-12;
    }));
  }
}

TEST(PlanObjectGrasps, ObjectsLowerThanTheFingertipClearanceCloseAheadOfTheTcp) {
  // A 12 mm die and a marker lying on the table (7 mm radius, 12 cm long):
  // with the fingertips 5 mm above the table the TCP, 1 cm behind them, is
  // above the die's top, so the line through it would miss. The closing
  // line moves ahead of the TCP, towards the fingertips.
  const GripperSpec gripper = GripperPreset("franka");
  const GraspOptions options;
  const Superquadric die = Standing(0.0, 0.0, {0.006, 0.006, 0.006}, 0.1, 0.1);
  Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();
  X_WM.linear() = Eigen::AngleAxisd(kPi / 2, Vector3d::UnitY()).toRotationMatrix();
  X_WM.translation() = Vector3d(0.0, 0.0, 0.007);
  const Superquadric marker(Vector3d(0.007, 0.007, 0.06), 0.1, 1.0, X_WM);
  for (const Superquadric& sq : {die, marker}) {
    const ObjectGrasps result = PlanObjectGrasps(World({sq}), 0, gripper, options);
    ASSERT_FALSE(result.grasps.empty()) << result.no_grasp_reason;
    const Grasp& best = result.grasps.front();
    EXPECT_GT(best.closing_offset_m, 0.003);
    // The TCP stands above the object while the line runs through it.
    EXPECT_GT(best.X_WG.translation().z(), 2.0 * sq.semi_axes().minCoeff());
    for (const Grasp& grasp : result.grasps) {
      EXPECT_TRUE(test::GraspMeetsInvariants(grasp, sq, kTable, gripper, options));
    }
  }
  // Without the offset (a line at most 1 cm − 1 cm = 0 ahead of the TCP)
  // both are too low, for the reason the message names.
  GraspOptions no_offset;
  no_offset.fingertip_contact_margin_m = gripper.tcp_from_fingertip_m;
  for (const Superquadric& sq : {die, marker}) {
    const ObjectGrasps result = PlanObjectGrasps(World({sq}), 0, gripper, no_offset);
    EXPECT_TRUE(result.grasps.empty());
    EXPECT_GT(result.rejected.shallow + result.rejected.friction, 0);
  }
}

TEST(PlanObjectGrasps, SlightlyTiltedLinesOfALyingObjectAreAlsoTriedLevel) {
  // A marker-like model lying along x, its elliptic section (7 mm x 8 mm,
  // unequal: only the two axis lines) rolled 20 degrees about its length,
  // as fits of lying objects often are. On the axis line 20 degrees from
  // the table the lower fingertip meets the table before the line meets the
  // model; the levelled line, which the friction test accepts on this
  // near-round section, grasps it from above.
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = (Eigen::AngleAxisd(20.0 * kPi / 180.0, Vector3d::UnitX()) *
                   Eigen::AngleAxisd(kPi / 2, Vector3d::UnitY()))
                      .toRotationMatrix();
  X_WO.translation() = Vector3d(0.0, 0.0, 0.0075);
  const Superquadric lying(Vector3d(0.007, 0.008, 0.05), 0.1, 0.9, X_WO);
  const GripperSpec gripper = GripperPreset("franka");
  GraspOptions levelled;
  const ObjectGrasps with = PlanObjectGrasps(World({lying}), 0, gripper, levelled);
  ASSERT_FALSE(with.grasps.empty()) << with.no_grasp_reason;
  for (const Grasp& grasp : with.grasps) {
    EXPECT_TRUE(test::GraspMeetsInvariants(grasp, lying, kTable, gripper, levelled));
  }
  const Grasp& best = with.grasps.front();
  EXPECT_LT(std::abs(best.closing_W().z()), 1e-9);  // a level closing line
  GraspOptions exact_only;
  exact_only.level_lines_within_rad = 0.0;
  exact_only.sampled_headings = 0;
  const ObjectGrasps without = PlanObjectGrasps(World({lying}), 0, gripper, exact_only);
  EXPECT_TRUE(without.grasps.empty());
  EXPECT_GT(without.rejected.shallow + without.rejected.table, 0);
  // The fallback of level lines at sampled headings finds a level line too.
  GraspOptions sampled_only = exact_only;
  sampled_only.sampled_headings = GraspOptions{}.sampled_headings;
  const ObjectGrasps sampled = PlanObjectGrasps(World({lying}), 0, gripper, sampled_only);
  ASSERT_FALSE(sampled.grasps.empty()) << sampled.no_grasp_reason;
  EXPECT_EQ(sampled.grasps.front().kind, ClosingKind::kSampled);
  EXPECT_LT(std::abs(sampled.grasps.front().closing_W().z()), 1e-9);
  for (const Grasp& grasp : sampled.grasps) {
    EXPECT_TRUE(test::GraspMeetsInvariants(grasp, lying, kTable, gripper, sampled_only));
  }
}

TEST(PlanObjectGrasps, NeverHoldsANeighbourBetweenTheFingers) {
  // A small ball touching the can's side: closing across it would squeeze
  // the ball along with the can.
  const Superquadric can = Standing(0.0, 0.0, {0.025, 0.025, 0.05}, 0.2, 1.0);
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() = Vector3d(0.0, 0.031, 0.09);
  const Superquadric ball({0.006, 0.006, 0.006}, 1.0, 1.0, X_WB);
  const GripperSpec gripper = GripperPreset("franka");
  const ObjectGrasps result = PlanObjectGrasps(World({can, ball}), 0, gripper);
  ASSERT_FALSE(result.grasps.empty()) << result.no_grasp_reason;
  for (const Grasp& grasp : result.grasps) {
    const Vector3d q = grasp.X_WG.inverse() * ball.center_W();
    const bool between = std::abs(q.x()) < 0.5 * gripper.finger_width_m &&
                         std::abs(q.y()) < 0.5 * grasp.width_m &&
                         q.z() < gripper.tcp_from_fingertip_m &&
                         q.z() > gripper.tcp_from_fingertip_m - gripper.finger_depth_m;
    EXPECT_FALSE(between) << "the ball lies between the fingers";
  }
}

TEST(PlanObjectGrasps, ThesisFormulaIsTheLiteralEquation) {
  const Superquadric can = Standing(0.0, 0.0, {0.03, 0.03, 0.05}, 0.2, 1.0);
  GraspOptions options;
  options.formula = ScoreFormula::kThesis;
  options.thesis_c = 0.5;
  options.reachability = [](const Eigen::Isometry3d&) { return std::optional<double>(40.0); };
  const ObjectGrasps result = PlanObjectGrasps(World({can}), 0, GripperPreset("franka"), options);
  ASSERT_FALSE(result.grasps.empty());
  for (const Grasp& grasp : result.grasps) {
    const GraspQuality& q = grasp.quality;
    ASSERT_TRUE(q.reachability.has_value());
    EXPECT_DOUBLE_EQ(*q.reachability, 40.0);
    EXPECT_NEAR(grasp.score,
                (0.4 + 0.5 * q.travel_m - q.distance_to_centre_m) * q.height_above_table_m, 1e-12);
  }
}

TEST(PlanObjectGrasps, NormalisedScoreIsTheWeightedMeanOfItsTerms) {
  const Superquadric can = Standing(0.0, 0.0, {0.03, 0.03, 0.05}, 0.2, 1.0);
  GraspOptions options;
  const ObjectGrasps result = PlanObjectGrasps(World({can}), 0, GripperPreset("franka"), options);
  ASSERT_FALSE(result.grasps.empty());
  const GraspScoreWeights& w = options.weights;
  for (const Grasp& grasp : result.grasps) {
    const GraspQuality& q = grasp.quality;
    EXPECT_FALSE(q.reachability.has_value());
    const double mean =
        (w.approach * q.approach + w.vertical * q.vertical + w.centre * q.centre +
         w.clearance * q.clearance + w.antipodal * q.antipodal + w.width * q.width) /
        (w.approach + w.vertical + w.centre + w.clearance + w.antipodal + w.width);
    EXPECT_NEAR(grasp.score, mean, 1e-12);
  }
  // The best grasp of an upright can comes from above.
  EXPECT_LT(std::acos(-result.grasps.front().approach_W().z()), 1e-6);
}

TEST(GraspOptions, ValidateNamesTheField) {
  GraspOptions options;
  options.max_approach_angle_rad = 2.0;
  try {
    options.Validate();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("max_approach_angle_rad is 2"));
    EXPECT_THAT(e.what(), HasSubstr("never comes from below"));
  }
  options = GraspOptions();
  options.friction_coefficient = -1;
  EXPECT_THROW(options.Validate(), std::invalid_argument);
  options = GraspOptions();
  options.weights.approach = std::nan("");
  EXPECT_THROW(options.Validate(), std::invalid_argument);
}

TEST(PlanObjectGrasps, RejectsAnIndexOutOfRange) {
  const CollisionWorld world = World({Standing(0, 0, {0.02, 0.02, 0.02}, 1, 1)});
  EXPECT_THROW(PlanObjectGrasps(world, 1, GripperPreset("franka")), std::invalid_argument);
  EXPECT_THROW(PlanObjectGrasps(world, -1, GripperPreset("franka")), std::invalid_argument);
}

}  // namespace
}  // namespace sqgrasp
