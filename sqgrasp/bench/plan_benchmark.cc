// sqgrasp-bench-plan: speed of the whole planner (issue 4 target: Plan() on a
// 640x480 scene with 5 objects <= 60 ms wall median, I/O excluded), in
// Google Benchmark.
//
//   BM_Plan/<scene>/<threads>  Planner::Plan() with the default options
//       (Franka hand) on one rendered 640x480 depth view (fx = fy = 540,
//       depth noise 2 mm at 1 m). Scene 0 is the demo scene (`sqgrasp
//       demo`); scenes 1-4 are seeded random layouts of 5 objects
//       (RandomClutter, 3-6 cm gaps, household sizes) seen from a seeded
//       camera. <threads> 0 is all cores, 1 is one thread. Counters (means
//       over the timed runs): perception_ms, fitting_ms, grasps_ms (the
//       stages of PlanResult), objects, graspable (objects with a grasp),
//       points (the view's valid pixels).
//
// Run on a Release build, on an otherwise idle machine:
//   cmake --build build --target sqgrasp-bench-plan && ./build/bin/sqgrasp-bench-plan
// Each benchmark is repeated 5 times and only the aggregates are printed
// (wall time, `UseRealTime`); quote the `_median` rows.

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "sqgrasp/bench/coverage.h"
#include "sqgrasp/pipeline/planner.h"
#include "sqgrasp/synthetic/clutter.h"
#include "sqgrasp/synthetic/depth_camera.h"
#include "sqgrasp/synthetic/view.h"

namespace sqgrasp {
namespace {

constexpr int kScenes = 5;

std::vector<DepthImage> MakeScenes() {
  std::vector<DepthImage> scenes;
  std::mt19937_64 rng(2024);
  const DemoScene demo = MakeDemoScene();
  scenes.push_back(RenderDepthImage(demo.objects_W, demo.X_WC, {}, rng));
  for (int s = 1; s < kScenes; ++s) {
    ClutterOptions clutter;
    clutter.num_objects = 5;
    clutter.min_gap_m = 0.03;
    clutter.max_gap_m = 0.06;
    const std::vector<Superquadric> objects = RandomClutter(rng, clutter);
    CameraPlacementOptions camera;
    camera.min_distance_m = 0.6;
    camera.max_distance_m = 0.8;
    const Eigen::Isometry3d X_WC = RandomCameraPose(rng, Eigen::Vector3d(0, 0, 0.03), camera);
    scenes.push_back(RenderDepthImage(objects, X_WC, {}, rng));
  }
  return scenes;
}

const std::vector<DepthImage>& Scenes() {
  static const std::vector<DepthImage> scenes = MakeScenes();
  return scenes;
}

void BM_Plan(benchmark::State& state) {
  const DepthImage& image = Scenes()[state.range(0)];
  PlannerOptions options;
  options.scene.num_threads = static_cast<int>(state.range(1));
  const Planner planner(options);
  double perception = 0, fitting = 0, grasps = 0;
  int objects = 0, graspable = 0, runs = 0;
  for (auto _ : state) {
    const PlanResult plan = planner.Plan(image.points_C, Eigen::Vector3d::Zero());
    benchmark::DoNotOptimize(plan.ranking.data());
    perception += plan.scene.perception_ms;
    fitting += plan.scene.fitting_ms;
    grasps += plan.grasps_ms;
    objects = static_cast<int>(plan.objects.size());
    graspable = 0;
    for (const PlannedObject& object : plan.objects) graspable += object.num_grasps > 0;
    ++runs;
  }
  state.counters["perception_ms"] = perception / runs;
  state.counters["fitting_ms"] = fitting / runs;
  state.counters["grasps_ms"] = grasps / runs;
  state.counters["objects"] = objects;
  state.counters["graspable"] = graspable;
  state.counters["points"] = static_cast<double>(image.points_C.size());
}
BENCHMARK(BM_Plan)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}})
    ->ArgNames({"scene", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(0.5)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace sqgrasp

// `--coverage DIR [-o OUT.json] [--threads N] [--repeats R] [--set KEY=VALUE]...`
// runs the coverage benchmark (coverage.h) instead of the Google Benchmark
// suite.
int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) != "--coverage") continue;
    sqgrasp::bench::CoverageArgs args;
    for (int k = 1; k < argc; ++k) {
      const std::string flag = argv[k];
      const bool has_value = k + 1 < argc;
      if (flag == "--coverage" && has_value) {
        args.dir = argv[++k];
      } else if ((flag == "-o" || flag == "--output") && has_value) {
        args.output = argv[++k];
      } else if (flag == "--set" && has_value) {
        const std::string pair = argv[++k];
        const std::size_t eq = pair.find('=');
        if (eq == std::string::npos || eq == 0) {
          std::fprintf(stderr, "sqgrasp-bench-plan: --set '%s': use KEY=VALUE\n", pair.c_str());
          return 2;
        }
        args.set.emplace_back(pair.substr(0, eq), pair.substr(eq + 1));
      } else if ((flag == "--threads" || flag == "--repeats") && has_value) {
        const std::string value = argv[++k];
        char* end = nullptr;
        const long number = std::strtol(value.c_str(), &end, 10);
        if (value.empty() || *end != '\0' || number < 0 || number > 1000) {
          std::fprintf(stderr,
                       "sqgrasp-bench-plan: %s is '%s'; pass a whole number from 0 to 1000 "
                       "(--repeats: at least 1)\n",
                       flag.c_str(), value.c_str());
          return 2;
        }
        (flag == "--threads" ? args.threads : args.repeats) = static_cast<int>(number);
      } else {
        std::fprintf(stderr,
                     "sqgrasp-bench-plan: unknown or incomplete argument '%s'; use --coverage "
                     "DIR [-o OUT.json] [--threads N] [--repeats R] [--set KEY=VALUE]...\n",
                     flag.c_str());
        return 2;
      }
    }
    return sqgrasp::bench::RunCoverage(args);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
