// sqgrasp-bench-robot: speed of the robot kinematics (issue 5), in Google
// Benchmark.
//
//   BM_UrInverseKinematics/<arm>  UrInverseKinematics() (all solutions, joint
//       limits applied) on 1,024 seeded random reachable flange poses of the
//       UR5 (0) or UR5e (1), cycled through. Counters: solutions (mean per
//       pose).
//   BM_UrForwardKinematics  UrForwardKinematics() of the UR5.
//
// Run on a Release build, on an otherwise idle machine; quote the `_median`
// rows (5 repetitions).

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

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

}  // namespace
}  // namespace sqgrasp

BENCHMARK_MAIN();
