// sqgrasp-bench-render: speed of the simulator's depth renderer (target: a
// 640x480 view of 5 YCB objects well under 100 ms), in Google Benchmark.
//
//   BM_RenderYcb/<pixels>/<threads>/<cached>  DepthRenderer::Render() of
//       five YCB meshes (../shared/data/ycb, 16k triangles each) standing on
//       the table, seen from 0.7 m at 46° elevation with the default noise.
//       <pixels> 1 is the 640x480 view; 0 is a 1x1 view, i.e. the per-call
//       cost of checking and hashing the meshes and building the scene.
//       <threads> 0 is all cores, 1 is one thread. <cached> 1 renders the
//       same meshes again (their BVHs cached, the sim's steady state), 0
//       uses a new renderer each time (every BVH built: the first view).
//       Counters: triangles, returns (pixels with a depth).
//
// Run on a Release build, on an otherwise idle machine:
//   cmake --build build --target sqgrasp-bench-render && ./build/bin/sqgrasp-bench-render
// Quote the `_median` rows (wall time, `UseRealTime`; the CPU column is the
// whole process's, TBB workers included).

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sqgrasp/sim/depth_renderer.h"
#include "sqgrasp/testing/obj_reader.h"

namespace sqgrasp::sim {
namespace {

struct YcbScene {
  std::vector<TriangleMesh> meshes;
  std::vector<std::pair<const TriangleMesh*, Eigen::Isometry3d>> meshes_W;
  int triangles = 0;
};

// Empty when the shared data is absent.
const YcbScene& Scene() {
  static const std::unique_ptr<YcbScene> scene = [] {
    auto s = std::make_unique<YcbScene>();
    const std::string dir = std::string(SQGRASP_SHARED_DATA_DIR) + "/ycb/";
    const char* names[] = {"003_cracker_box", "005_tomato_soup_can", "006_mustard_bottle",
                           "011_banana", "025_mug"};
    for (const char* name : names) {
      const std::string path = dir + name + "/textured.obj";
      if (!std::filesystem::exists(path)) return std::make_unique<YcbScene>();
      s->meshes.push_back(test::ReadObjForTest(path));
      s->triangles += static_cast<int>(s->meshes.back().triangles.size());
    }
    const double xy[5][2] = {
        {-0.12, -0.08}, {0.0, -0.12}, {0.12, -0.05}, {-0.08, 0.1}, {0.09, 0.1}};
    for (std::size_t k = 0; k < s->meshes.size(); ++k) {
      s->meshes_W.emplace_back(&s->meshes[k],
                               test::StandOnTable(s->meshes[k], xy[k][0], xy[k][1], 0.7 * k));
    }
    return s;
  }();
  return *scene;
}

void BM_RenderYcb(benchmark::State& state) {
  const YcbScene& scene = Scene();
  if (scene.meshes.empty()) {
    state.SkipWithError("the YCB meshes under ../shared/data/ycb are absent");
    return;
  }
  std::unique_ptr<tbb::global_control> threads;
  if (state.range(1) > 0) {
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    state.range(1));
  }
  CameraModel camera;
  if (state.range(0) == 0) {
    camera.intrinsics.width = camera.intrinsics.height = 1;
    camera.intrinsics.cx = camera.intrinsics.cy = 0.0;
  }
  auto renderer = std::make_unique<DepthRenderer>(0.5);
  const Eigen::Isometry3d X_WC = LookAtCamera({0.0, 0.0, 0.05}, 0.7, 0.8, 0.4);
  std::uint64_t seed = 0;
  int returns = 0;
  for (auto _ : state) {
    if (state.range(2) == 0) {
      // A new renderer: the meshes' BVHs are built again.
      state.PauseTiming();
      renderer = std::make_unique<DepthRenderer>(0.5);
      state.ResumeTiming();
    }
    const DepthView view = renderer->Render(scene.meshes_W, X_WC, camera, DepthNoise{}, ++seed);
    benchmark::DoNotOptimize(view.depth_m.data());
    returns = static_cast<int>(
        std::count_if(view.depth_m.begin(), view.depth_m.end(), [](float z) { return z > 0.0f; }));
  }
  state.counters["triangles"] = scene.triangles;
  state.counters["returns"] = returns;
}
BENCHMARK(BM_RenderYcb)
    ->ArgsProduct({{1, 0}, {0, 1}, {1, 0}})
    ->ArgNames({"pixels", "threads", "cached"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->MinTime(0.5)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace sqgrasp::sim

BENCHMARK_MAIN();
