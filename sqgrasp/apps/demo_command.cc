// sqgrasp demo: grasps on the bundled synthetic scene, with a table of the
// objects on stderr.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>

#include "sqgrasp/apps/cli_io.h"
#include "sqgrasp/apps/commands.h"
#include "sqgrasp/common/angles.h"
#include "sqgrasp/geometry/metrics.h"
#include "sqgrasp/pipeline/plan_output.h"
#include "sqgrasp/pipeline/planner.h"
#include "sqgrasp/synthetic/depth_camera.h"

namespace sqgrasp::cli {
namespace {

// The demo: seed of the camera placement and the noise, and
// the depth noise of DESIGN.md §7's reference figures.
constexpr unsigned kDemoSeed = 7;

struct DemoArgs {
  std::string output = "demo.json";
  std::string html = "demo.html";
};

// The demo: the bundled synthetic scene (synthetic/depth_camera.h), seen by
// a 640x480 depth camera, planned with the default options and the Franka
// hand, output in the table's world frame.
int RunDemo(const DemoArgs& args) {
  if (!args.output.empty()) CheckOutputPath(args.output);
  if (!args.html.empty()) CheckOutputPath(args.html);
  const DemoScene demo = MakeDemoScene();
  std::mt19937_64 rng(kDemoSeed);
  const DepthImage image = RenderDepthImage(demo.objects_W, demo.X_WC, {}, rng);

  const PlannerOptions options;
  const Planner planner(options);
  const PlanResult plan = planner.Plan(image.points_C, Eigen::Vector3d::Zero());
  OutputFrame frame;
  frame.X_WC = demo.X_WC;
  EmitPlan(plan, options, frame, 0, image.points_C, Eigen::Vector3d::Zero(),
           "sqgrasp demo: five objects on a table", args.output, args.html);

  std::fprintf(stderr,
               "sqgrasp demo: %zu objects on a table, one 640x480 depth view (%zu points, "
               "noise %.1f mm at 1 m) from %.2f m; gripper %s (opening %.3f m)\n",
               demo.objects_W.size(), image.points_C.size(),
               DepthImageOptions().depth_noise_at_1m_m * 1000.0,
               (demo.X_WC.translation() - Eigen::Vector3d(0, 0, 0.03)).norm(),
               options.gripper.name.c_str(), options.gripper.max_opening_m);
  std::fprintf(stderr, "  %-3s %-18s %6s %22s %6s %7s %6s %9s %7s\n", "id", "true object", "IoU",
               "fitted semi-axes [mm]", "grasps", "score", "width", "approach", "shift");
  for (std::size_t k = 0; k < plan.objects.size(); ++k) {
    const SceneObjectFit& fit = plan.scene.objects[k];
    const PlannedObject& planned = plan.objects[k];
    // The true object is the one whose centre is nearest the fitted centre.
    std::size_t truth = 0;
    double best_iou = 0.0;
    if (fit.fitted) {
      double nearest = 1e9;
      for (std::size_t t = 0; t < image.objects_C.size(); ++t) {
        const double d = (image.objects_C[t].center_W() - fit.fit.superquadric.center_W()).norm();
        if (d < nearest) {
          nearest = d;
          truth = t;
        }
      }
      best_iou = VolumetricIoU(image.objects_C[truth], fit.fit.superquadric);
    }
    const Eigen::Vector3d mm = fit.fitted
                                   ? Eigen::Vector3d(fit.fit.superquadric.semi_axes() * 1000.0)
                                   : Eigen::Vector3d::Zero();
    char axes[64];
    std::snprintf(axes, sizeof(axes), "%.0f %.0f %.0f", mm.x(), mm.y(), mm.z());
    if (planned.grasps.empty()) {
      std::fprintf(stderr, "  %-3u %-18s %6.2f %22s %6d  %s\n", fit.label, demo.names[truth],
                   best_iou, axes, 0, planned.no_grasp_reason.c_str());
      continue;
    }
    const Grasp& best = planned.grasps.front();
    const Eigen::Vector3d approach_W = demo.X_WC.linear() * best.approach_W();
    const double from_vertical_deg =
        RadiansToDegrees(std::acos(std::clamp(-approach_W.z(), -1.0, 1.0)));
    std::fprintf(stderr, "  %-3u %-18s %6.2f %22s %6d %7.3f %6.3f %7.0f°  %5.3f\n", fit.label,
                 demo.names[truth], best_iou, axes, planned.num_grasps, best.score, best.width_m,
                 from_vertical_deg, best.shift_m);
  }
  std::fprintf(stderr,
               "  (grasps: admissible grasps found; score, width [m], approach angle from "
               "vertical and shift [m] back from the centre are the best grasp's)\n");
  if (plan.pick_first) {
    std::fprintf(stderr, "  pick first: object %u\n", plan.scene.objects[*plan.pick_first].label);
  }
  std::fprintf(stderr,
               "  time: %.1f ms (perception %.1f, fitting %.1f, grasps %.1f)\n"
               "sqgrasp demo: wrote %s and %s (open it in a browser)\n",
               plan.total_ms, plan.scene.perception_ms, plan.scene.fitting_ms, plan.grasps_ms,
               args.output.empty() ? "the JSON to stdout" : args.output.c_str(),
               args.html.empty() ? "no page" : args.html.c_str());
  return kExitSuccess;
}

}  // namespace

Command AddDemoCommand(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* demo = app.add_subcommand(
      "demo",
      "Render the built-in synthetic scene (a table and five objects: box, cylinder, ball, "
      "a lying rounded box, a pinched shape; one 640x480 depth view with noise), plan grasps "
      "for the Franka hand, print the objects and best grasps on stderr, and write the JSON "
      "result and the HTML viewer.");
  demo->add_option("-o,--output", args->output, "Where to write the sqgrasp/1 JSON result.")
      ->type_name("FILE")
      ->capture_default_str();
  demo->add_option("--html", args->html, "Where to write the viewer page (empty: none).")
      ->type_name("FILE")
      ->capture_default_str();
  return {demo, [args] { return RunDemo(*args); }};
}

}  // namespace sqgrasp::cli
