// sqgrasp fit: superquadrics for the objects of a scene, or for one object's
// points (--object-only), as sqgrasp/1 JSON without grasps.

#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "sqgrasp/apps/cli_io.h"
#include "sqgrasp/apps/commands.h"
#include "sqgrasp/apps/scene_args.h"
#include "sqgrasp/common/stopwatch.h"
#include "sqgrasp/fitting/fit.h"
#include "sqgrasp/perception/depth_io.h"
#include "sqgrasp/pipeline/plan_output.h"
#include "sqgrasp/pipeline/scene.h"

namespace sqgrasp::cli {
namespace {

struct FitArgs {
  std::string input;
  bool object_only = false;
  SceneArgs scene;
  std::vector<double> table;
  std::string mirror;
  std::string mode;
  std::string residual;
  std::vector<double> viewpoint;
  std::string output;
};

// Only what the user passed overrides the library's defaults (fitting/fit.h).
FitOptions BuildFitOptions(const FitArgs& args) {
  FitOptions options;
  options.mirror = ParseMirrorMode(args.mirror);
  options.mode = ParseFitMode(args.mode);
  options.residual = ParseResidualKind(args.residual);
  // CLI11 enforces the counts; the checks keep the indexing below safe.
  if (!args.table.empty() && args.table.size() != 4) {
    throw UsageError("--table takes 4 numbers, got " + std::to_string(args.table.size()) +
                     ", pass NX NY NZ D");
  }
  if (!args.viewpoint.empty() && args.viewpoint.size() != 3) {
    throw UsageError("--viewpoint takes 3 numbers, got " + std::to_string(args.viewpoint.size()) +
                     ", pass X Y Z");
  }
  if (!args.table.empty()) {
    try {
      options.table =
          Plane(Eigen::Vector3d(args.table[0], args.table[1], args.table[2]), args.table[3]);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--table: ") + e.what());
    }
  }
  if (!args.viewpoint.empty()) {
    const Eigen::Vector3d viewpoint(args.viewpoint[0], args.viewpoint[1], args.viewpoint[2]);
    if (!viewpoint.allFinite()) {
      std::ostringstream value;
      value << viewpoint.x() << " " << viewpoint.y() << " " << viewpoint.z();
      throw UsageError("--viewpoint has a non-finite value, " + value.str() +
                       ", pass three finite numbers in metres");
    }
    options.sensor_origin = viewpoint;
  }
  try {
    options.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  return options;
}

int RunFitObject(const FitArgs& args) {
  if (!args.scene.crop.empty() || args.scene.seed != 0 || args.scene.segmentation != "touching" ||
      args.scene.min_object_points != SegmentationOptions().min_object_points) {
    throw UsageError(
        "--crop, --seed, --segmentation and --min-object-points apply to scenes, INPUT '" +
        args.input + "' is fitted whole with --object-only; drop them or drop --object-only");
  }
  FitOptions options = BuildFitOptions(args);
  if (!args.output.empty()) CheckOutputPath(args.output);

  const PointCloud cloud = ReadCloudInput(args.input, args.scene.intrinsics);
  const Stopwatch loaded;
  if (args.viewpoint.empty()) options.sensor_origin = cloud.sensor_origin;

  TimingMs timing;
  timing.perception = loaded.ElapsedMs();
  const Stopwatch fitting;
  const FitResult fit = FitSuperquadric(cloud.points, options);
  timing.fitting = fitting.ElapsedMs();
  timing.total = loaded.ElapsedMs();
  EmitText(ObjectFitJson(fit, static_cast<int>(cloud.points.size()), options.table, timing),
           args.output);
  if (fit.summary.termination == FitTermination::kFailed) {
    std::fprintf(stderr, "sqgrasp fit: warning: no model for '%s': %s\n", args.input.c_str(),
                 fit.summary.message.c_str());
  }

  if (!args.output.empty()) {
    std::fprintf(stderr, "sqgrasp fit: %zu points, %s after %d iterations (%.1f ms); wrote %s\n",
                 cloud.points.size(), ToString(fit.summary.termination), fit.summary.iterations,
                 fit.summary.time_ms, args.output.c_str());
  }
  return kExitSuccess;
}

int RunFitScene(const FitArgs& args) {
  if (!args.table.empty()) {
    throw UsageError("--table is for --object-only, INPUT '" + args.input +
                     "', drop it: the scene's table is detected");
  }
  SceneOptions options;
  options.segmentation = BuildSegmentationOptions(args.scene);
  options.model_split = !args.scene.no_model_split;
  options.model_merge = !args.scene.no_model_merge;
  options.fit = BuildFitOptions(args);
  if (!args.output.empty()) CheckOutputPath(args.output);

  const PointCloud cloud = ReadSceneCloud(args.input, args.scene.intrinsics);
  CloudView view = cloud;
  if (!args.viewpoint.empty()) view.sensor_origin = options.fit.sensor_origin;
  const SceneResult scene = FitScene(view, options);
  WarnWithoutTable("fit", scene.segmentation, args.input);

  int failed = 0;
  for (const SceneObjectFit& object : scene.objects) {
    if (object.fitted) continue;
    ++failed;
    std::fprintf(stderr, "sqgrasp fit: warning: object %u (%d points) has no model: %s\n",
                 object.label, object.num_points, object.error.c_str());
  }
  EmitText(SceneFitJson(scene), args.output);
  std::fprintf(stderr,
               "sqgrasp fit: %zu objects fitted%s in %.1f ms (segmentation %.1f ms, fits %.1f "
               "ms)\n",
               scene.objects.size() - failed, failed ? " (some without a model)" : "",
               scene.total_ms, scene.perception_ms, scene.fitting_ms);
  return kExitSuccess;
}

}  // namespace

Command AddFitCommand(CLI::App& app) {
  auto args = std::make_shared<FitArgs>();
  const FitOptions defaults;
  args->mirror = CliName(defaults.mirror);
  args->mode = CliName(defaults.mode);
  args->residual = CliName(defaults.residual);

  CLI::App* fit = app.add_subcommand(
      "fit",
      "Fit superquadrics to the objects of a scene (or, with --object-only, to one object's "
      "points) and write the sqgrasp/1 JSON result.");
  fit->add_option("INPUT", args->input,
                  "Scene (or one object's points) in the camera frame, metres: .pcd (ascii, "
                  "binary or binary_compressed; organised or not; extra fields such as rgb or "
                  "label are ignored), .ply, or a 16-bit depth .png with --intrinsics. NaN/Inf "
                  "points are skipped; the PCD VIEWPOINT translation is the sensor origin, its "
                  "rotation is ignored.")
      ->required()
      ->type_name("FILE");
  fit->add_flag("--object-only", args->object_only,
                "INPUT holds a single object's points. Without it INPUT is a scene: the table "
                "is found, the objects are split (see `sqgrasp segment`) and each is fitted, "
                "in parallel, with the table as the support plane.");
  AddSceneOptions(fit, &args->scene, "--segmentation");
  fit->add_option("--table", args->table,
                  "With --object-only: support plane n.p + d = 0 in the cloud's frame, with n "
                  "pointing up, towards the camera's side (need not be unit length; negative "
                  "values are fine). Enables the table-aligned pose and the rest-on-table "
                  "constraint.")
      ->expected(4)
      ->allow_extra_args(false)
      ->delimiter(',')
      ->type_name("NX NY NZ D");
  fit->add_option("--mirror", args->mirror,
                  "How the unseen back of the object is filled: none (complete scans), bbox "
                  "(the original's reflection through the visible points' box centre; for "
                  "comparison), estimated (reflection through an estimated true centre).")
      ->type_name("none|bbox|estimated")
      ->capture_default_str();
  fit->add_option("--mode", args->mode,
                  "Parameters optimised: shape (a1 a2 a3 e1 e2 with the initial pose fixed) or "
                  "full (all 11, pose included).")
      ->type_name("shape|full")
      ->capture_default_str();
  fit->add_option("--residual", args->residual,
                  "Least-squares residual: radial (radial distance, metres) or solina (Solina's "
                  "volume-weighted sqrt(a1 a2 a3)(F^e1 - 1)).")
      ->type_name("radial|solina")
      ->capture_default_str();
  fit->add_option("--viewpoint", args->viewpoint,
                  "Sensor origin in the cloud's frame, metres (default: the PCD VIEWPOINT "
                  "translation, or 0 0 0).")
      ->expected(3)
      ->allow_extra_args(false)
      ->delimiter(',')
      ->type_name("X Y Z");
  fit->add_option("-o,--output", args->output,
                  "Write the JSON result to FILE (atomically: no partial file on failure) "
                  "instead of stdout.")
      ->type_name("FILE");
  fit->footer(
      "Examples:\n"
      "  sqgrasp fit scene.pcd -o scene.json\n"
      "  sqgrasp fit mug.pcd --object-only --table 0 -0.7 -0.71 0.52 -o mug.json\n"
      "Exit codes: 0 success, 2 bad input or usage, 1 internal error.");
  return {fit, [args] { return args->object_only ? RunFitObject(*args) : RunFitScene(*args); }};
}

}  // namespace sqgrasp::cli
