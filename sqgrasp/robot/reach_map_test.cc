#include "sqgrasp/robot/reach_map.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/robot/robot_model.h"
#include "sqgrasp/robot/ur_kinematics.h"
#include "sqgrasp/testing/reach_checks.h"

namespace sqgrasp {
namespace {

using ::testing::HasSubstr;

// A coarse UR5 map (0.2 m voxels): 1,000 spheres, quick to build.
ReachMapOptions CoarseOptions() {
  ReachMapOptions options;
  options.resolution_m = 0.2;
  options.radius_m = 1.0;
  return options;
}

const RobotModel& Ur5() {
  static const RobotModel robot = RobotModel::Load("ur5");
  return robot;
}

// Joint limits only (no collision checks): the map of the closed form.
ReachabilityMap BuildUr5(const ReachMapOptions& options) {
  return ReachabilityMap::Build(Ur5().MapArm(false), options);
}

const ReachabilityMap& CoarseUr5Map() {
  static const ReachabilityMap map = BuildUr5(CoarseOptions());
  return map;
}

std::string ErrorOf(const std::string& bytes) {
  try {
    ReachabilityMap::Deserialize(bytes, "map.sqrm");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// `bytes` with `value` written at offset `at` and the checksum recomputed
// (FNV-1a 64 over every byte before the last 8, as Serialize() writes it):
// damage that only the consistency checks can catch.
template <typename T>
std::string Rewritten(std::string bytes, std::size_t at, T value) {
  std::memcpy(&bytes[at], &value, sizeof(T));
  std::uint64_t hash = 1469598103934665603ull;
  for (std::size_t i = 0; i + 8 < bytes.size(); ++i) {
    hash ^= static_cast<unsigned char>(bytes[i]);
    hash *= 1099511628211ull;
  }
  std::memcpy(&bytes[bytes.size() - 8], &hash, sizeof(hash));
  return bytes;
}

// Offset of the resolution, the first header field after the robot name.
std::size_t SamplingOffset(const ReachabilityMap& map) { return 16 + map.robot().size(); }

TEST(SpherePoses, FiftyPosesPointingAtTheCentre) {
  const ReachMapOptions options;
  const std::vector<SpherePose> poses = SpherePoses(options);
  ASSERT_EQ(poses.size(), 50u);
  const Eigen::Vector3d c(0.3, -0.2, 0.4);
  for (const SpherePose& pose : poses) {
    EXPECT_NEAR(pose.direction.norm(), 1.0, 1e-12);
    const Eigen::Isometry3d X = SpherePoseTransform(options, pose, c);
    EXPECT_NEAR((X.linear().transpose() * X.linear() - Eigen::Matrix3d::Identity()).norm(), 0.0,
                1e-12);
    EXPECT_NEAR(X.linear().determinant(), 1.0, 1e-12);
    // On the sphere of radius resolution/2, its z axis at the centre.
    EXPECT_NEAR((X.translation() - c).norm(), 0.5 * options.resolution_m, 1e-12);
    EXPECT_LT((X.translation() + 0.5 * options.resolution_m * X.linear().col(2) - c).norm(), 1e-12);
  }
}

TEST(ReachabilityMap, RiIsTheShareOfReachablePosesAndZeroOutside) {
  const ReachabilityMap& map = CoarseUr5Map();
  ASSERT_EQ(map.cells_per_axis(), 10);
  ASSERT_EQ(map.num_voxels(), 1000u);
  EXPECT_GT(map.num_reachable_poses(), 0u);
  EXPECT_FALSE(map.self_collision_checked());
  EXPECT_DOUBLE_EQ(map.Reachability(Eigen::Vector3d(5.0, 0.0, 0.0)), 0.0);
  std::size_t voxels = 0;
  for (const std::size_t count : map.Histogram()) voxels += count;
  EXPECT_EQ(voxels, map.num_voxels());
  // Recount one voxel by hand.
  const Eigen::Vector3d c = map.VoxelCenter(6, 5, 5);
  int reachable = 0;
  for (const SpherePose& pose : SpherePoses(map.options())) {
    reachable +=
        !UrInverseKinematics(Ur5Parameters(), SpherePoseTransform(map.options(), pose, c)).empty();
  }
  EXPECT_NEAR(map.Reachability(c), 100.0 * reachable / 50, 1e-4);
  EXPECT_GT(reachable, 0);
}

TEST(ReachabilityMap, NothingIsReachableBeyondTheArmsReach) {
  const UrParameters ur = Ur5Parameters();
  const ReachabilityMap& map = CoarseUr5Map();
  // The flange's largest distance from the shoulder over random configurations.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  const Eigen::Vector3d shoulder(0.0, 0.0, ur.d1);
  double reach = 0.0;
  for (int trial = 0; trial < 20000; ++trial) {
    JointVector6 q;
    for (int j = 0; j < 6; ++j) q[j] = angle(rng);
    reach = std::max(reach, (UrForwardKinematics(ur, q).translation() - shoulder).norm());
  }
  const int n = map.cells_per_axis();
  int beyond = 0;
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d c = map.VoxelCenter(i, j, k);
        // A pose on the sphere is at most resolution/2 from its centre; allow 1 cm
        // for the sampled maximum's shortfall.
        if ((c - shoulder).norm() > reach + 0.5 * map.options().resolution_m + 0.01) {
          ++beyond;
          EXPECT_EQ(map.Reachability(c), 0.0) << c.transpose();
        }
      }
    }
  }
  EXPECT_GT(beyond, 100);
}

// Soundness: the flange pose of a random configuration points at a centre
// (resolution/2 ahead along its z axis); the voxel holding that point should
// be reachable. It is for 99.5 % of them; the rest lie on the workspace's
// boundary, where the configuration reaches its own pose but none of the
// 50 sampled poses around the voxel's centre (a centre up to half a voxel
// farther out): every such voxel borders a reachable one.
TEST(ReachabilityMap, PosesOfRandomConfigurationsLandInReachableVoxels) {
  const UrParameters ur = Ur5Parameters();
  const ReachMapOptions options;  // the Reuleaux configuration: 0.08 m, 1 m, 50 poses
  const ReachabilityMap map = BuildUr5(options);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> angle(-2.0 * kPi, 2.0 * kPi);
  int landed = 0, total = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    JointVector6 q;
    for (int j = 0; j < 6; ++j) q[j] = angle(rng);
    const Eigen::Isometry3d X = UrForwardKinematics(ur, q);
    const Eigen::Vector3d target = X.translation() + 0.5 * options.resolution_m * X.linear().col(2);
    if (target.cwiseAbs().maxCoeff() >= options.radius_m) continue;  // outside the cube
    ++total;
    if (map.Reachability(target) > 0.0) {
      ++landed;
      continue;
    }
    EXPECT_GT(test::MaxReachabilityAround(map, target), 0.0)
        << "an unreachable voxel inside the workspace at " << target.transpose();
  }
  EXPECT_GT(total, 4000);
  EXPECT_GE(landed, 0.995 * total) << landed << " of " << total;
}

TEST(ReachabilityMap, SameMapWhateverTheThreadCount) {
  ReachMapOptions one = CoarseOptions(), two = CoarseOptions();
  one.num_threads = 1;
  two.num_threads = 2;
  const RobotModel ur5e = RobotModel::Load("ur5e");
  EXPECT_EQ(ReachabilityMap::Build(ur5e.MapArm(true), one).Serialize(),
            ReachabilityMap::Build(ur5e.MapArm(true), two).Serialize());
}

TEST(ReachabilityMap, NearestSeedReproducesAStoredPose) {
  const ReachabilityMap& map = CoarseUr5Map();
  const Eigen::Vector3d c = map.VoxelCenter(6, 5, 5);
  const std::vector<SpherePose> poses = SpherePoses(map.options());
  int checked = 0;
  for (const SpherePose& pose : poses) {
    const Eigen::Isometry3d X = SpherePoseTransform(map.options(), pose, c);
    if (UrInverseKinematics(Ur5Parameters(), X).empty()) continue;
    const std::optional<ReachabilityMap::Seed> seed = map.NearestSeed(X);
    ASSERT_TRUE(seed.has_value());
    ASSERT_EQ(seed->q.size(), 6);
    const Eigen::Isometry3d X_seed = UrForwardKinematics(Ur5Parameters(), JointVector6(seed->q));
    EXPECT_LT((X_seed.matrix() - X.matrix()).cwiseAbs().maxCoeff(), 1e-5);  // float joints
    ++checked;
  }
  EXPECT_GT(checked, 0);
  EXPECT_FALSE(map.NearestSeed(Eigen::Isometry3d(Eigen::Translation3d(5, 5, 5))).has_value());
}

TEST(ReachabilityMap, PoseReachableIsTheQuantisedPoseInTheMap) {
  const ReachabilityMap& map = CoarseUr5Map();
  // A voxel where some poses are reachable and some are not.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i = 5; i < map.cells_per_axis(); ++i) {
    c = map.VoxelCenter(i, 5, 5);
    if (map.Reachability(c) > 0.0 && map.Reachability(c) < 100.0) break;
  }
  int reachable = 0, unreachable = 0;
  for (const SpherePose& pose : SpherePoses(map.options())) {
    Eigen::Isometry3d X = SpherePoseTransform(map.options(), pose, c);
    const bool solvable = !UrInverseKinematics(Ur5Parameters(), X).empty();
    EXPECT_EQ(map.PoseReachable(X), solvable);
    // A small turn and shift keep the same quantised pose.
    X.linear() = X.linear() * Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X.translation() += Eigen::Vector3d(0.01, -0.01, 0.005);
    EXPECT_EQ(map.PoseReachable(X), solvable);
    (solvable ? reachable : unreachable)++;
  }
  EXPECT_GT(reachable, 0);
  EXPECT_GT(unreachable, 0);
  EXPECT_FALSE(map.PoseReachable(Eigen::Isometry3d(Eigen::Translation3d(5, 5, 5))));
}

TEST(ReachabilityMap, CollisionChecksOnlyRemovePoses) {
  ReachMapOptions options = CoarseOptions();
  const ReachabilityMap free = ReachabilityMap::Build(Ur5().MapArm(true), options);
  const ReachabilityMap& any = CoarseUr5Map();
  EXPECT_TRUE(free.self_collision_checked());
  EXPECT_LT(free.num_reachable_poses(), any.num_reachable_poses());
  int seeds = 0;
  for (std::size_t v = 0; v < free.num_voxels(); ++v) {
    const int n = free.cells_per_axis();
    const Eigen::Vector3d c = free.VoxelCenter(v % n, (v / n) % n, v / (n * n));
    EXPECT_LE(free.Reachability(c), any.Reachability(c));
  }
  free.VisitReachablePoses(
      [&](const Eigen::Vector3d&, const Eigen::Isometry3d& X, const Eigen::VectorXd& q) {
        // Stored as floats: within 1e-6 rad of a free configuration.
        EXPECT_FALSE(Ur5().InSelfCollision(q));
        EXPECT_LT((Ur5().ToolPose(q).matrix() - X.matrix()).cwiseAbs().maxCoeff(), 1e-5);
        ++seeds;
      });
  EXPECT_GT(seeds, 1000);
}

TEST(ReachabilityMap, SerializationRoundTripsAndRejectsDamage) {
  const ReachabilityMap& map = CoarseUr5Map();
  const std::string bytes = map.Serialize();
  const ReachabilityMap back = ReachabilityMap::Deserialize(bytes, "map.sqrm");
  EXPECT_EQ(back.Serialize(), bytes);
  EXPECT_EQ(back.robot(), "ur5");
  EXPECT_EQ(back.dof(), 6);
  EXPECT_EQ(back.num_reachable_poses(), map.num_reachable_poses());

  EXPECT_THAT(ErrorOf("hello, this is not a map at all"),
              HasSubstr("not an sqgrasp reachability map"));
  EXPECT_THAT(ErrorOf(""), HasSubstr("not an sqgrasp reachability map"));
  // Every truncation is refused (a sample of lengths, including inside the header).
  for (std::size_t length : {std::size_t{12}, std::size_t{40}, std::size_t{80}, bytes.size() / 2,
                             bytes.size() - 9, bytes.size() - 1}) {
    EXPECT_FALSE(ErrorOf(bytes.substr(0, length)).empty()) << length;
  }
  // A flipped byte anywhere is caught.
  for (std::size_t at : {std::size_t{20}, bytes.size() / 3, bytes.size() - 20}) {
    std::string damaged = bytes;
    damaged[at] ^= 0x5a;
    EXPECT_FALSE(ErrorOf(damaged).empty()) << at;
  }
  // A newer format version names both versions.
  std::string newer = bytes;
  newer[8] = 3;
  EXPECT_THAT(ErrorOf(newer), HasSubstr("format version 3"));
  EXPECT_THAT(ErrorOf(newer), HasSubstr("build the map again"));
  // So does a version-1 map (six joints implied, no joint count).
  std::string older = bytes;
  older[8] = 1;
  EXPECT_THAT(ErrorOf(older), HasSubstr("format version 1, this sqgrasp reads version 2"));
}

// Fuzzing (fuzz/reach_map_fuzzer.cc) found that reading a map without a
// reachable pose passed memcpy() a null pointer (undefined behaviour; UBSan).
TEST(ReachabilityMap, MapWithoutReachablePosesRoundTrips) {
  ReachabilityMap::Arm arm;
  arm.name = "nothing";
  arm.dof = 2;
  arm.solve = [](const Eigen::Isometry3d&, Eigen::VectorXd*) { return false; };
  arm.max_reach_m = 1.0;
  ReachMapOptions options;
  options.resolution_m = 0.5;
  const ReachabilityMap map = ReachabilityMap::Build(arm, options);
  ASSERT_EQ(map.num_reachable_poses(), 0u);
  const ReachabilityMap back = ReachabilityMap::Deserialize(map.Serialize(), "empty.sqrm");
  EXPECT_EQ(back.num_reachable_poses(), 0u);
  EXPECT_EQ(back.Serialize(), map.Serialize());
  EXPECT_FALSE(back.NearestSeed(Eigen::Isometry3d::Identity()).has_value());
}

// Maps with a valid checksum that Build() never writes, on which the fuzzer's
// checks fail. Found by fuzzing: NaN joint angles (handed out as IK seeds) and
// an RI of -4.5e-13 for a voxel without poses (within the old 1e-3 tolerance;
// Reachability() < 0). Found by inputs made for those checks: a grid moved far
// from the base (at 1e17 m the voxel centres round onto each other, so a
// stored pose is not found again) and a collision flag other than 0 or 1 (not
// written back as read). Each is refused.
TEST(ReachabilityMap, DeserializeRefusesAnInconsistentHeaderOrJointAngles) {
  const ReachabilityMap& map = CoarseUr5Map();
  const std::string bytes = map.Serialize();
  const std::size_t sampling = SamplingOffset(map);
  // After resolution, radius, azimuths, elevations and rolls: cells per
  // axis, joints, the grid's lower corner, the collision flag, then the voxel
  // and pose counts and the RI array.
  const std::size_t cells_at = sampling + 28, min_at = sampling + 36, flag_at = sampling + 44;
  const std::size_t ri_at = sampling + 61;
  // The offsets are right: rewriting a field with its own value changes nothing.
  ASSERT_TRUE(Rewritten(bytes, cells_at, std::int32_t{10}) == bytes);
  ASSERT_TRUE(Rewritten(bytes, sampling + 32, std::int32_t{6}) == bytes);
  ASSERT_TRUE(Rewritten(bytes, min_at, -1.0) == bytes);
  ASSERT_TRUE(Rewritten(bytes, flag_at, std::uint8_t{0}) == bytes);
  ASSERT_EQ(map.Reachability(map.VoxelCenter(0, 0, 0)), 0.0);
  ASSERT_TRUE(Rewritten(bytes, ri_at, 0.0f) == bytes);

  EXPECT_THAT(ErrorOf(Rewritten(bytes, min_at, 1e17)),
              HasSubstr("a grid of 10 cells per axis from 1e+17 m; radius 1 m and resolution "
                        "0.2 m make 10 from -1 m"));
  EXPECT_THAT(ErrorOf(Rewritten(bytes, min_at, -0.9)), HasSubstr("from -0.9 m"));
  EXPECT_THAT(ErrorOf(Rewritten(bytes, cells_at, std::int32_t{9})),
              HasSubstr("a grid of 9 cells per axis"));
  EXPECT_THAT(ErrorOf(Rewritten(bytes, flag_at, std::uint8_t{2})),
              HasSubstr("collision flag 2, not 0 or 1"));
  EXPECT_THAT(ErrorOf(Rewritten(bytes, ri_at, -4.5e-13f)),
              HasSubstr("voxel 0 is inconsistent; corrupt file."));
  EXPECT_THAT(ErrorOf(Rewritten(bytes, ri_at, 1e-4f)), HasSubstr("voxel 0 is inconsistent"));
  const std::size_t last_angle = bytes.size() - 8 - sizeof(float);
  EXPECT_THAT(ErrorOf(Rewritten(bytes, last_angle, std::numeric_limits<float>::quiet_NaN())),
              HasSubstr("joint angle 5 of reachable pose " +
                        std::to_string(map.num_reachable_poses() - 1) + " is not finite"));
  EXPECT_THAT(ErrorOf(Rewritten(bytes, last_angle, std::numeric_limits<float>::infinity())),
              HasSubstr("is not finite; corrupt file."));
}

// The error of `call`, or "" when it does not throw std::invalid_argument.
template <typename Call>
std::string ThrownBy(const Call& call) {
  try {
    call();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// Shard i of 3 of the coarse UR5 map (joint limits only).
ReachabilityMap CoarseUr5Shard(int index, int count = 3) {
  return ReachabilityMap::Build(Ur5().MapArm(false), CoarseOptions(), {}, Shard{index, count});
}

TEST(ReachabilityMap, ShardsMergeIntoTheBytesOfOneBuild) {
  const ReachabilityMap& whole = CoarseUr5Map();
  std::vector<ReachabilityMap> parts;
  std::size_t poses = 0;
  for (const int index : {2, 0, 1}) {  // any order
    std::size_t calls = 0, last_done = 0, last_total = 0;
    const ReachabilityMap shard = ReachabilityMap::Build(
        Ur5().MapArm(false), CoarseOptions(),
        [&](std::size_t done, std::size_t total) {
          ++calls;
          last_done = done;
          last_total = total;
        },
        Shard{index, 3});
    EXPECT_TRUE(shard.is_shard());
    EXPECT_EQ(shard.shard().index, index);
    EXPECT_GE(calls, 1u);
    EXPECT_EQ(last_total, index == 0 ? 334u : 333u);  // 1,000 voxels round-robin
    EXPECT_EQ(last_done, last_total);
    // Its own voxels are the whole map's; the others hold nothing.
    for (std::size_t v = 0; v < whole.num_voxels(); v += 7) {
      const int n = whole.cells_per_axis();
      const Eigen::Vector3d c = whole.VoxelCenter(v % n, (v / n) % n, v / (n * n));
      EXPECT_EQ(shard.Reachability(c), v % 3 == std::size_t(index) ? whole.Reachability(c) : 0.0)
          << "voxel " << v;
    }
    poses += shard.num_reachable_poses();
    // A shard file reads back as the same shard, byte for byte.
    const std::string bytes = shard.Serialize();
    EXPECT_EQ(bytes.substr(0, 8), std::string("SQGRSHD\0", 8));
    parts.push_back(ReachabilityMap::DeserializeShard(bytes, "part.map"));
    EXPECT_EQ(parts.back().Serialize(), bytes);
  }
  EXPECT_EQ(poses, whole.num_reachable_poses());
  const ReachabilityMap merged = ReachabilityMap::Merge(parts);
  EXPECT_FALSE(merged.is_shard());
  EXPECT_EQ(merged.Serialize(), whole.Serialize());
}

TEST(ReachabilityMap, AShardIsNotAMapAndAMapIsNotAShard) {
  const std::string shard = CoarseUr5Shard(1).Serialize();
  EXPECT_THAT(ErrorOf(shard), HasSubstr("map.sqrm: shard 1/3 of a map, not a whole map; merge "
                                        "all shards with `sqgrasp reach merge"));
  const std::string whole = CoarseUr5Map().Serialize();
  EXPECT_THAT(ThrownBy([&] { ReachabilityMap::DeserializeShard(whole, "map.sqrm"); }),
              HasSubstr("map.sqrm: a whole map, not a shard of one"));
  EXPECT_THAT(ThrownBy([&] { ReachabilityMap::DeserializeShard("junk", "x.map"); }),
              HasSubstr("x.map: not a shard of an sqgrasp reachability map"));
  // A shard with poses in a voxel of another shard (the checksum made right).
  std::string foreign = shard;
  const std::size_t count_at = 16;  // after the magic, version and index
  foreign = Rewritten(foreign, count_at, std::uint32_t{4});
  EXPECT_THAT(ThrownBy([&] { ReachabilityMap::DeserializeShard(foreign, "x.map"); }),
              HasSubstr("is not in shard 1/4 but has poses; corrupt file."));
  foreign = Rewritten(shard, count_at, std::uint32_t{1});
  EXPECT_THAT(ThrownBy([&] { ReachabilityMap::DeserializeShard(foreign, "x.map"); }),
              HasSubstr("corrupt header (shard 1 of 1)"));
}

TEST(ReachabilityMap, MergeRefusesMissingRepeatedAndForeignShards) {
  const ReachabilityMap a = CoarseUr5Shard(0), b = CoarseUr5Shard(1), c = CoarseUr5Shard(2);
  EXPECT_THAT(ThrownBy([&] { ReachabilityMap::Merge({}); }), HasSubstr("no parts"));
  EXPECT_THAT(ThrownBy([&] {
                ReachabilityMap::Merge({a, c}, {"a.map", "c.map"});
              }),
              HasSubstr("shard 1/3 is missing; pass all 3 shards."));
  EXPECT_THAT(ThrownBy([&] {
                ReachabilityMap::Merge({a, b, b}, {"a.map", "b.map", "b2.map"});
              }),
              HasSubstr("b.map and b2.map are both shard 1/3; pass each shard once."));
  EXPECT_THAT(ThrownBy([&] {
                ReachabilityMap::Merge({a, CoarseUr5Map()});
              }),
              HasSubstr("part 1 is a whole map, not a shard"));
  EXPECT_THAT(ThrownBy([&] {
                ReachabilityMap::Merge({a, CoarseUr5Shard(1, 2)});
              }),
              HasSubstr("are shards of different builds: shard counts 2 and 3"));
  ReachMapOptions finer = CoarseOptions();
  finer.resolution_m = 0.25;
  const ReachabilityMap other = ReachabilityMap::Build(Ur5().MapArm(false), finer, {}, Shard{1, 3});
  EXPECT_THAT(ThrownBy([&] {
                ReachabilityMap::Merge({a, other, c});
              }),
              HasSubstr("part 1 and part 0 are shards of different builds: resolution and "
                        "radius 0.25 m, 1 m and 0.2 m, 1 m"));
  const ReachabilityMap checked =
      ReachabilityMap::Build(Ur5().MapArm(true), CoarseOptions(), {}, Shard{1, 3});
  EXPECT_THAT(ThrownBy([&] {
                ReachabilityMap::Merge({a, checked, c});
              }),
              HasSubstr("collision checks on and off"));
  EXPECT_THAT(ThrownBy([&] {
                ReachabilityMap::Merge({a, b}, {"only one name"});
              }),
              HasSubstr("1 names for 2 parts"));
}

TEST(ReachabilityMap, BuildRefusesAShardThatDoesNotExist) {
  for (const Shard shard : {Shard{0, 0}, Shard{3, 2}, Shard{-1, 2}, Shard{2, 2}}) {
    EXPECT_THAT(
        ThrownBy([&] { ReachabilityMap::Build(Ur5().MapArm(false), CoarseOptions(), {}, shard); }),
        HasSubstr("ReachabilityMap::Build(): shard " + std::to_string(shard.index) + " of " +
                  std::to_string(shard.count) + " does not exist"));
  }
}

TEST(ReachMapOptions, ValidateNamesTheField) {
  ReachMapOptions options;
  options.resolution_m = 0.0;
  EXPECT_THROW(options.Validate(), std::invalid_argument);
  options = ReachMapOptions();
  options.azimuth_samples = 0;
  try {
    options.Validate();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("azimuth_samples is 0"));
  }
}

}  // namespace
}  // namespace sqgrasp
