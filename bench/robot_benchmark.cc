// sqgrasp-bench-robot: speed of the robot kinematics (issue 5), in Google
// Benchmark.
//
//   BM_UrInverseKinematics/<arm>  UrInverseKinematics() (all solutions, joint
//       limits applied) on 1,024 seeded random reachable flange poses of the
//       UR5 (0) or UR5e (1), cycled through. Counters: solutions (mean per
//       pose).
//   BM_UrForwardKinematics  UrForwardKinematics() of the UR5.
//   BM_BuildUr5Map/<threads>/<self_collision>  ReachabilityMap::BuildUr() of
//       the UR5 in the Reuleaux configuration (0.08 m voxels, 1 m half-side,
//       50 poses per sphere; joint limits, and self-collision with the
//       pruned capsule model when self_collision is 1); threads 0 = all cores.
//       Counters: spheres, reachable_poses, bytes (the serialised map).
//   BM_Reachability  ReachabilityMap::Reachability() at 1,024 random points
//       of that map (the O(1) query).
//   BM_NearestSeed  ReachabilityMap::NearestSeed() at 1,024 random poses.
//   BM_DeserializeUr5Map  reading the serialised map back (from memory; the
//       file read itself is excluded).
//
// Run on a Release build, on an otherwise idle machine; quote the `_median`
// rows (5 repetitions).

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "sqgrasp/robot/reach_map.h"
#include "sqgrasp/robot/ur_kinematics.h"

namespace sqgrasp {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<JointVector6> RandomConfigurations(int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::vector<JointVector6> qs(count);
  for (JointVector6& q : qs) {
    for (int j = 0; j < 6; ++j) q[j] = angle(rng);
  }
  return qs;
}

void BM_UrInverseKinematics(benchmark::State& state) {
  const UrParameters ur = state.range(0) == 0 ? Ur5Parameters() : Ur5eParameters();
  std::vector<Eigen::Isometry3d> poses;
  for (const JointVector6& q : RandomConfigurations(1024, 3)) {
    poses.push_back(UrForwardKinematics(ur, q));
  }
  std::size_t i = 0, solutions = 0, calls = 0;
  for (auto _ : state) {
    const std::vector<JointVector6> s = UrInverseKinematics(ur, poses[i++ & 1023]);
    benchmark::DoNotOptimize(s.data());
    solutions += s.size();
    ++calls;
  }
  state.counters["solutions"] = static_cast<double>(solutions) / static_cast<double>(calls);
}
BENCHMARK(BM_UrInverseKinematics)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("arm")
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_UrForwardKinematics(benchmark::State& state) {
  const UrParameters ur = Ur5Parameters();
  const std::vector<JointVector6> qs = RandomConfigurations(1024, 4);
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Isometry3d X = UrForwardKinematics(ur, qs[i++ & 1023]);
    benchmark::DoNotOptimize(X.matrix().data());
  }
}
BENCHMARK(BM_UrForwardKinematics)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_BuildUr5Map(benchmark::State& state) {
  ReachMapOptions options;
  options.num_threads = static_cast<int>(state.range(0));
  const UrCollisionModel collision = PrunedUrCollisionModel(Ur5Parameters());
  std::size_t poses = 0, spheres = 0, bytes = 0;
  for (auto _ : state) {
    const ReachabilityMap map = ReachabilityMap::BuildUr(
        Ur5Parameters(), options, {}, state.range(1) != 0 ? &collision : nullptr);
    poses = map.num_reachable_poses();
    spheres = map.num_voxels();
    state.PauseTiming();
    bytes = map.Serialize().size();
    state.ResumeTiming();
  }
  state.counters["spheres"] = static_cast<double>(spheres);
  state.counters["reachable_poses"] = static_cast<double>(poses);
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_BuildUr5Map)
    ->ArgsProduct({{0, 1}, {1, 0}})
    ->ArgNames({"threads", "self_collision"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

const ReachabilityMap& Ur5Map() {
  static const ReachabilityMap map = ReachabilityMap::BuildUr(Ur5Parameters(), ReachMapOptions());
  return map;
}

void BM_Reachability(benchmark::State& state) {
  const ReachabilityMap& map = Ur5Map();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  std::vector<Eigen::Vector3d> points(1024);
  for (Eigen::Vector3d& p : points)
    p = Eigen::Vector3d(coordinate(rng), coordinate(rng), coordinate(rng));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(map.Reachability(points[i++ & 1023]));
}
BENCHMARK(BM_Reachability)
    ->Unit(benchmark::kNanosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_NearestSeed(benchmark::State& state) {
  const ReachabilityMap& map = Ur5Map();
  std::vector<Eigen::Isometry3d> poses;
  for (const JointVector6& q : RandomConfigurations(1024, 6)) {
    poses.push_back(UrForwardKinematics(Ur5Parameters(), q));
  }
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(map.NearestSeed(poses[i++ & 1023]));
}
BENCHMARK(BM_NearestSeed)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_DeserializeUr5Map(benchmark::State& state) {
  const std::string bytes = Ur5Map().Serialize();
  for (auto _ : state) {
    const ReachabilityMap map = ReachabilityMap::Deserialize(bytes, "memory");
    benchmark::DoNotOptimize(map.num_voxels());
  }
  state.counters["bytes"] = static_cast<double>(bytes.size());
}
BENCHMARK(BM_DeserializeUr5Map)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace sqgrasp

BENCHMARK_MAIN();
