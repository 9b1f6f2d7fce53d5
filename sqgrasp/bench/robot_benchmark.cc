// sqgrasp-bench-robot: speed of the robot kinematics (issue 5), in Google
// Benchmark.
//
//   BM_UrInverseKinematics/<arm>  UrInverseKinematics() (all solutions, joint
//       limits applied) on 1,024 seeded random reachable flange poses of the
//       UR5 (0) or UR5e (1), cycled through. Counters: solutions (mean per
//       pose).
//   BM_UrForwardKinematics  UrForwardKinematics() of the UR5.
//   BM_PandaInverseKinematics  PandaInverseKinematics() (all solutions for one
//       given q7, joint limits applied) on 1,024 seeded random in-limit
//       configurations of the Panda, each solved with its own q7, cycled
//       through. Counters: solutions (mean per pose).
//   BM_PandaInverseKinematicsSweep/<q7_samples>  PandaInverseKinematicsSweep()
//       on the same poses with 36 q7 samples. Counters: solutions.
//   BM_KdlIk/<arm>  KdlIkSolver::Solve() (KDL LMA, default options: 32
//       restarts, first solution) on the same 1,024 reachable flange poses of
//       the UR5 (0; compare BM_UrInverseKinematics/arm:0) or on 1,024 random
//       reachable poses of the Panda (1), from the bundled URDFs. Counters:
//       solved (share of poses), starts (LMA runs per call).
//   BM_KdlIkUnreachable/<inside>  Solve() of the UR5 for an unreachable
//       target: 2 m away, rejected by the reach-sphere prefilter (0), or 1.1 m
//       above the base, inside the 1.19 m bound but out of reach, which costs
//       every start (1).
//   BM_KdlIkSeeded  Solve() of the UR5 seeded with the exact solution: no LMA
//       iteration, so this is the per-call overhead (solver construction, one
//       forward kinematics, checks).
//   BM_ChainTipPose/<arm>  KinematicChain::TipPose() of the UR5 (0) or Panda (1).
//   BM_BuildMap/<robot>/<threads>/<collision>  ReachabilityMap::Build() in
//       the Reuleaux configuration (0.08 m voxels, 1 m half-side, 50 poses
//       per sphere; joint limits, and with collision 1 self-collision and
//       the floor with the bundled capsule model) of robot 0 the UR5
//       (closed form), 1 the Panda (closed form, q7 swept at 36 values) or 2
//       the UR5 through the KDL fallback (LMA with restarts); threads 0 = all
//       cores. Counters: spheres, reachable_poses, bytes (the serialised map).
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

#include "sqgrasp/common/angles.h"
#include "sqgrasp/robot/kdl_ik.h"
#include "sqgrasp/robot/kinematic_chain.h"
#include "sqgrasp/robot/panda_kinematics.h"
#include "sqgrasp/robot/reach_map.h"
#include "sqgrasp/robot/robot_model.h"
#include "sqgrasp/robot/ur_kinematics.h"

namespace sqgrasp {
namespace {

std::vector<JointVector6> RandomConfigurations(int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::vector<JointVector6> qs(count);
  for (JointVector6& q : qs) {
    for (int j = 0; j < 6; ++j) q[j] = angle(rng);
  }
  return qs;
}

// Every timed benchmark here: microseconds, the aggregates of 5 repetitions.
void MicrosecondsFiveTimes(benchmark::internal::Benchmark* b) {
  b->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);
}
// ... run for arm 0 and arm 1 (each benchmark says which arms those are).
void ForBothArms(benchmark::internal::Benchmark* b) {
  MicrosecondsFiveTimes(b->Arg(0)->Arg(1)->ArgName("arm"));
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
BENCHMARK(BM_UrInverseKinematics)->Apply(ForBothArms);

void BM_UrForwardKinematics(benchmark::State& state) {
  const UrParameters ur = Ur5Parameters();
  const std::vector<JointVector6> qs = RandomConfigurations(1024, 4);
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Isometry3d X = UrForwardKinematics(ur, qs[i++ & 1023]);
    benchmark::DoNotOptimize(X.matrix().data());
  }
}
BENCHMARK(BM_UrForwardKinematics)->Apply(MicrosecondsFiveTimes);

std::vector<JointVector7> RandomPandaConfigurations(const PandaParameters& panda, int count,
                                                    unsigned seed) {
  std::mt19937_64 rng(seed);
  std::vector<JointVector7> qs(count);
  for (JointVector7& q : qs) {
    for (int j = 0; j < 7; ++j) {
      q[j] = std::uniform_real_distribution<double>(panda.lower[j], panda.upper[j])(rng);
    }
  }
  return qs;
}

void BM_PandaInverseKinematics(benchmark::State& state) {
  const PandaParameters panda = PandaDefaultParameters();
  const std::vector<JointVector7> qs = RandomPandaConfigurations(panda, 1024, 7);
  std::vector<Eigen::Isometry3d> poses;
  for (const JointVector7& q : qs) poses.push_back(PandaForwardKinematics(panda, q));
  std::size_t i = 0, solutions = 0, calls = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & 1023;
    const std::vector<JointVector7> s = PandaInverseKinematics(panda, poses[k], qs[k][6]);
    benchmark::DoNotOptimize(s.data());
    solutions += s.size();
    ++calls;
  }
  state.counters["solutions"] = static_cast<double>(solutions) / static_cast<double>(calls);
}
BENCHMARK(BM_PandaInverseKinematics)->Apply(MicrosecondsFiveTimes);

void BM_PandaInverseKinematicsSweep(benchmark::State& state) {
  const PandaParameters panda = PandaDefaultParameters();
  std::vector<Eigen::Isometry3d> poses;
  for (const JointVector7& q : RandomPandaConfigurations(panda, 1024, 7)) {
    poses.push_back(PandaForwardKinematics(panda, q));
  }
  const int samples = static_cast<int>(state.range(0));
  std::size_t i = 0, solutions = 0, calls = 0;
  for (auto _ : state) {
    const std::vector<JointVector7> s =
        PandaInverseKinematicsSweep(panda, poses[i++ & 1023], samples);
    benchmark::DoNotOptimize(s.data());
    solutions += s.size();
    ++calls;
  }
  state.counters["solutions"] = static_cast<double>(solutions) / static_cast<double>(calls);
}
BENCHMARK(BM_PandaInverseKinematicsSweep)
    ->Arg(36)
    ->ArgName("q7_samples")
    ->Apply(MicrosecondsFiveTimes);

KinematicChain BundledChain(int arm) {
  return RobotModel::Load(arm == 0 ? "ur5" : "panda").chain();
}

// 1,024 reachable tip poses: for the UR5 those of BM_UrInverseKinematics, for
// the Panda the tips of random in-limit configurations.
std::vector<Eigen::Isometry3d> ReachablePoses(const KinematicChain& chain, int arm) {
  std::vector<Eigen::Isometry3d> poses;
  if (arm == 0) {
    for (const JointVector6& q : RandomConfigurations(1024, 3)) poses.push_back(chain.TipPose(q));
    return poses;
  }
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 1024; ++i) {
    Eigen::VectorXd q(chain.dof());
    for (int j = 0; j < chain.dof(); ++j) {
      q[j] = chain.lower()[j] + (chain.upper()[j] - chain.lower()[j]) * unit(rng);
    }
    poses.push_back(chain.TipPose(q));
  }
  return poses;
}

void BM_KdlIk(benchmark::State& state) {
  const int arm = static_cast<int>(state.range(0));
  const KdlIkSolver solver(BundledChain(arm));
  const std::vector<Eigen::Isometry3d> poses = ReachablePoses(solver.chain(), arm);
  std::size_t i = 0, solved = 0, starts = 0, calls = 0;
  for (auto _ : state) {
    KdlIkSummary summary;
    const std::vector<Eigen::VectorXd> s = solver.Solve(poses[i++ & 1023], nullptr, &summary);
    benchmark::DoNotOptimize(s.data());
    solved += !s.empty();
    starts += summary.starts;
    ++calls;
  }
  state.counters["solved"] = static_cast<double>(solved) / static_cast<double>(calls);
  state.counters["starts"] = static_cast<double>(starts) / static_cast<double>(calls);
}
BENCHMARK(BM_KdlIk)->Apply(ForBothArms);

void BM_KdlIkUnreachable(benchmark::State& state) {
  const KdlIkSolver solver(BundledChain(0));
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();
  X_BT.translation() =
      state.range(0) == 0 ? Eigen::Vector3d(2.0, 0.0, 0.3) : Eigen::Vector3d(0.0, 0.0, 1.1);
  for (auto _ : state) benchmark::DoNotOptimize(solver.Solve(X_BT).size());
}
BENCHMARK(BM_KdlIkUnreachable)->Arg(0)->Arg(1)->ArgName("inside")->Apply(MicrosecondsFiveTimes);

void BM_KdlIkSeeded(benchmark::State& state) {
  const KdlIkSolver solver(BundledChain(0));
  std::vector<Eigen::VectorXd> seeds;
  std::vector<Eigen::Isometry3d> poses;
  for (const JointVector6& q : RandomConfigurations(1024, 3)) {
    seeds.push_back(q);
    poses.push_back(solver.chain().TipPose(q));
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & 1023;
    benchmark::DoNotOptimize(solver.Solve(poses[k], &seeds[k]).size());
  }
}
BENCHMARK(BM_KdlIkSeeded)->Apply(MicrosecondsFiveTimes);

void BM_ChainTipPose(benchmark::State& state) {
  const KinematicChain chain = BundledChain(static_cast<int>(state.range(0)));
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::vector<Eigen::VectorXd> qs(1024, Eigen::VectorXd(chain.dof()));
  for (Eigen::VectorXd& q : qs) {
    for (int j = 0; j < chain.dof(); ++j) q[j] = angle(rng);
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Isometry3d X = chain.TipPose(qs[i++ & 1023]);
    benchmark::DoNotOptimize(X.matrix().data());
  }
}
BENCHMARK(BM_ChainTipPose)->Apply(ForBothArms);

// The bundled robot `name`, or with kdl the UR5 with its closed form
// replaced by the KDL fallback (same URDF, same capsules).
RobotModel BenchRobot(int which) {
  if (which == 0) return RobotModel::Load("ur5");
  if (which == 1) return RobotModel::Load("panda");
  auto [yaml, urdf] = RobotModel::BundledRobotFiles("ur5");
  const std::size_t from = yaml.find("  solver: ur");
  const std::size_t to = yaml.find("collision:");
  // 8 restarts: the UR5 needs 1.2 starts per reachable pose on average, and
  // an unreachable pose inside the reach sphere costs every start.
  yaml.replace(from, to - from, "  solver: kdl\n  restarts: 8\n");
  return RobotModel::FromYaml(yaml, "ur5 (kdl)", [&](const std::string&) { return urdf; });
}

void BM_BuildMap(benchmark::State& state) {
  const RobotModel robot = BenchRobot(static_cast<int>(state.range(0)));
  ReachMapOptions options;
  options.num_threads = static_cast<int>(state.range(1));
  std::size_t poses = 0, spheres = 0, bytes = 0;
  for (auto _ : state) {
    const ReachabilityMap map = ReachabilityMap::Build(robot.MapArm(state.range(2) != 0), options);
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
// UR5 and Panda, all cores and one, with and without collision checks.
BENCHMARK(BM_BuildMap)
    ->ArgsProduct({{0, 1}, {0, 1}, {1, 0}})
    ->ArgNames({"robot", "threads", "collision"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);
// The KDL fallback on the UR5 (robot 2), once: minutes, not seconds.
BENCHMARK(BM_BuildMap)
    ->Args({2, 0, 1})
    ->ArgNames({"robot", "threads", "collision"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(1);

const ReachabilityMap& Ur5Map() {
  static const ReachabilityMap map =
      ReachabilityMap::Build(RobotModel::Load("ur5").MapArm(true), ReachMapOptions());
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
BENCHMARK(BM_NearestSeed)->Apply(MicrosecondsFiveTimes);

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
