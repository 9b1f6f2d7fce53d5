// libFuzzer target for the reachability map file: every input, less its first
// byte, is read with ReachabilityMap::Deserialize(). The file ends with an
// FNV-1a checksum that random mutations nearly always break, so when the first
// byte is odd the fuzzer writes the right checksum over the last 8 bytes
// first. Deserialize() may reject the bytes only with std::invalid_argument. A
// map it accepts must answer every query (Reachability, NearestSeed,
// PoseReachable, Histogram, VisitReachablePoses) consistently, without a
// crash, and serialize to the same bytes. Anything else (another exception, a
// crash, a sanitizer report, a failed check here, a timeout, running out of
// memory) is a finding. Run it with scripts/fuzz.sh.

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "sqgrasp/common/hash.h"
#include "sqgrasp/robot/reach_map.h"

namespace {

using sqgrasp::ReachabilityMap;

// A broken invariant: report it and abort, so libFuzzer saves the input.
void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "reach_map_fuzzer: check failed: %s\n", what);
    std::abort();
  }
}

// Queries at a tool pose X_B6 anywhere, finite or not: they must agree.
void CheckQueriesAt(const ReachabilityMap& map, const Eigen::Isometry3d& X_B6) {
  const double ri = map.Reachability(X_B6.translation());
  Check(ri >= 0.0 && ri <= 100.0, "Reachability() is in [0, 100]");
  const std::optional<ReachabilityMap::Seed> seed = map.NearestSeed(X_B6);
  if (seed) {
    Check(seed->pose >= 0 && seed->pose < map.options().poses_per_sphere(),
          "NearestSeed() gives a pose of the sphere");
    Check(seed->q.size() == map.dof() && seed->q.allFinite(),
          "NearestSeed() gives dof() finite joint angles");
  }
  Check(!map.PoseReachable(X_B6) || seed.has_value(),
        "a reachable pose has a seed (both look in the same voxel)");
}

// A pose of a random orientation at p_B.
Eigen::Isometry3d RandomPose(std::mt19937_64* rng, const Eigen::Vector3d& p_B) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond rotation(normal(*rng), normal(*rng), normal(*rng), normal(*rng));
  if (rotation.norm() < 1e-9) rotation = Eigen::Quaterniond::Identity();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = rotation.normalized().toRotationMatrix();
  X.translation() = p_B;
  return X;
}

void Exercise(const ReachabilityMap& map, const std::string& bytes) {
  const int n = map.cells_per_axis();
  Check(n >= 1 && map.num_voxels() == static_cast<std::size_t>(n) * n * n,
        "num_voxels() is cells_per_axis()^3");
  Check(map.dof() >= 1, "dof() is positive");

  const std::vector<std::size_t> histogram = map.Histogram();
  std::size_t counted = 0;
  for (const std::size_t count : histogram) counted += count;
  Check(histogram.size() == 10 && counted == map.num_voxels(),
        "Histogram() counts every voxel once in 10 bins");

  // Every stored pose, and the queries at up to 64 of them: the pose itself
  // is reachable and its seed is its own joint solution.
  std::size_t visited = 0;
  const std::size_t stride = map.num_reachable_poses() / 64 + 1;
  map.VisitReachablePoses([&](const Eigen::Vector3d& center_B, const Eigen::Isometry3d& X_B6,
                              const Eigen::VectorXd& q) {
    Check(q.size() == map.dof() && q.allFinite(), "a stored solution is dof() finite angles");
    if (visited++ % stride != 0) return;
    Check(map.Reachability(center_B) > 0.0, "a voxel with a stored pose has RI > 0");
    Check(map.PoseReachable(X_B6), "a stored pose is reachable");
    const std::optional<ReachabilityMap::Seed> seed = map.NearestSeed(X_B6);
    Check(seed.has_value() && seed->q == q, "a stored pose's seed is its own solution");
  });
  Check(visited == map.num_reachable_poses(), "VisitReachablePoses() visits every pose once");

  // Poses in and around the grid (one voxel beyond each side), at the voxel
  // centres of the corners, and far away or not finite.
  const double resolution = map.options().resolution_m;
  const Eigen::Vector3d lo = map.VoxelCenter(0, 0, 0).array() - 1.5 * resolution;
  const Eigen::Vector3d hi = map.VoxelCenter(n - 1, n - 1, n - 1).array() + 1.5 * resolution;
  std::mt19937_64 rng(sqgrasp::Fnv1a(bytes.data(), bytes.size()));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 16; ++trial) {
    const Eigen::Vector3d u(unit(rng), unit(rng), unit(rng));
    CheckQueriesAt(map, RandomPose(&rng, lo.array() + u.array() * (hi - lo).array()));
  }
  for (const Eigen::Vector3d& p_B :
       {map.VoxelCenter(0, 0, 0), map.VoxelCenter(n - 1, n - 1, n - 1),
        map.VoxelCenter(n / 2, n / 2, n / 2), Eigen::Vector3d(0.0, 0.0, 0.0)}) {
    CheckQueriesAt(map, RandomPose(&rng, p_B));
    CheckQueriesAt(map, Eigen::Translation3d(p_B) * Eigen::Isometry3d::Identity());
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Eigen::Vector3d& p_B :
       {Eigen::Vector3d(1e300, -1e300, 0.0), Eigen::Vector3d(kInf, 0.0, 0.0),
        Eigen::Vector3d(nan, 0.0, 0.0)}) {
    CheckQueriesAt(map, RandomPose(&rng, p_B));
  }
  Eigen::Isometry3d X_nan = Eigen::Isometry3d::Identity();
  X_nan.linear()(0, 2) = nan;
  CheckQueriesAt(map, X_nan);

  // The format is canonical: what was read is written back byte for byte.
  Check(map.Serialize() == bytes, "Serialize() gives back the bytes Deserialize() read");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool fix_checksum = (data[0] & 1) != 0;
  std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (fix_checksum && bytes.size() >= sizeof(std::uint64_t)) {
    const std::size_t body = bytes.size() - sizeof(std::uint64_t);
    const std::uint64_t checksum = sqgrasp::Fnv1a(bytes.data(), body);
    std::memcpy(&bytes[body], &checksum, sizeof(checksum));
  }
  ReachabilityMap map;
  try {
    map = ReachabilityMap::Deserialize(bytes, "fuzz");
  } catch (const std::invalid_argument&) {
    return 0;  // the one documented way to reject an input
  }
  Exercise(map, bytes);
  return 0;
}
