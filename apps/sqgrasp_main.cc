// sqgrasp: the command-line tool. Results go to -o FILE or, without it, to
// stdout as JSON and nothing else; logs go to stderr. Exit codes: 0 success,
// 2 bad input or usage, 1 unexpected internal failure (DESIGN.md §2).

#include <malloc.h>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sqgrasp/apps/cli_io.h"
#include "sqgrasp/fitting/fit.h"
#include "sqgrasp/geometry/metrics.h"
#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/geometry/superquadric.h"
#include "sqgrasp/perception/cloud_io.h"
#include "sqgrasp/perception/depth_io.h"
#include "sqgrasp/perception/segmentation.h"
#include "sqgrasp/pipeline/scene.h"
#include "sqgrasp/synthetic/view.h"

#ifndef SQGRASP_VERSION
#define SQGRASP_VERSION "unknown"
#endif

namespace sqgrasp::cli {
namespace {

constexpr int kExitSuccess = 0;
constexpr int kExitInternalError = 1;
constexpr int kExitUsage = 2;

// The demo: seed of the camera placement and the noise, and
// the depth noise of DESIGN.md §7's reference figures.
constexpr unsigned kDemoSeed = 7;
constexpr double kDemoDepthNoiseM = 0.002;

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Messages must stay on one line.
std::string OneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

// Scene options shared by `segment` and `fit` without --object-only.
struct SceneArgs {
  std::string intrinsics;
  std::string segmentation = "touching";
  std::vector<double> crop;
  std::uint64_t seed = 0;
};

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

struct SegmentArgs {
  std::string input;
  SceneArgs scene;
  std::string labels_out;
  std::string output;
};

struct DemoArgs {
  std::string output = "demo.json";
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
  if (const std::string problem = options.Validate(); !problem.empty()) {
    throw UsageError(problem);
  }
  return options;
}

SegmentationOptions BuildSegmentationOptions(const SceneArgs& args) {
  SegmentationOptions options;
  try {
    options.mode = ParseSegmentationMode(args.segmentation);
  } catch (const std::invalid_argument&) {
    throw UsageError("unknown segmentation mode '" + args.segmentation +
                     "', use euclidean or touching");
  }
  if (!args.crop.empty()) {
    if (args.crop.size() != 6) {
      throw UsageError("--crop takes 6 numbers, got " + std::to_string(args.crop.size()) +
                       ", pass XMIN YMIN ZMIN XMAX YMAX ZMAX");
    }
    const Eigen::Vector3d min_m(args.crop[0], args.crop[1], args.crop[2]);
    const Eigen::Vector3d max_m(args.crop[3], args.crop[4], args.crop[5]);
    if (!min_m.allFinite() || !max_m.allFinite() || !(min_m.array() < max_m.array()).all()) {
      std::ostringstream given;
      given << min_m.transpose() << "  " << max_m.transpose();
      throw UsageError(
          "--crop needs finite corners with XMIN < XMAX, YMIN < YMAX and ZMIN < ZMAX, "
          "got " +
          given.str() + ", pass the box's lower corner first");
    }
    options.crop_box = CropBox{min_m, max_m};
  }
  options.seed = args.seed;
  options.Validate();
  return options;
}

void AddSceneOptions(CLI::App* command, SceneArgs* args, const std::string& mode_flag) {
  command
      ->add_option("--intrinsics", args->intrinsics,
                   "Pinhole intrinsics YAML (width, height, fx, fy, cx, cy, depth_scale) for a "
                   "16-bit depth PNG INPUT.")
      ->type_name("FILE");
  command
      ->add_option(mode_flag, args->segmentation,
                   "How objects are split: touching (cuts the concave seams where objects "
                   "touch; the default, best on mOSD) or euclidean (gaps only; faster).")
      ->type_name("touching|euclidean")
      ->capture_default_str();
  command
      ->add_option("--crop", args->crop,
                   "Workspace box in the cloud's frame, metres; points outside are ignored.")
      ->expected(6)
      ->allow_extra_args(false)
      ->delimiter(',')
      ->type_name("XMIN YMIN ZMIN XMAX YMAX ZMAX");
  command->add_option("--seed", args->seed, "Seed of the table RANSAC.")->capture_default_str();
}

Json BoundsJson(const Eigen::AlignedBox3d& box) {
  Json json;
  json["min_m"] = ToJson(box.min());
  json["max_m"] = ToJson(box.max());
  return json;
}

void WarnWithoutTable(const char* command, const Segmentation& segmentation,
                      const std::string& input) {
  if (segmentation.status != SegmentationStatus::kOk) {
    std::fprintf(stderr, "sqgrasp %s: warning: %s in '%s': no objects\n", command,
                 segmentation.message.c_str(), input.c_str());
  }
}

int RunSegment(const SegmentArgs& args) {
  const SegmentationOptions options = BuildSegmentationOptions(args.scene);
  if (!args.output.empty()) CheckOutputPath(args.output);
  if (!args.labels_out.empty()) CheckOutputPath(args.labels_out);

  const LoadedCloud cloud = ReadCloudInput(args.input, args.scene.intrinsics);
  const Clock::time_point loaded = Clock::now();
  const Segmentation segmentation = SegmentScene(cloud.points, cloud.sensor_origin, options);
  const double perception_ms = MillisecondsSince(loaded);
  WarnWithoutTable("segment", segmentation, args.input);

  Json document;
  document["schema"] = "sqgrasp-segmentation/1";
  document["frame"] = "camera";
  document["input"] = args.input;
  document["mode"] = ToString(options.mode);
  document["status"] = ToString(segmentation.status);
  document["num_file_points"] = cloud.num_file_points;
  document["num_valid_points"] = static_cast<int>(cloud.points.size());
  if (segmentation.table) {
    document["table"] = TableJson(segmentation.table->plane, segmentation.table->hull_m);
    document["table"]["label"] = kTableLabel;
    document["table"]["num_points"] = segmentation.table->num_points;
  } else {
    document["table"] = nullptr;
  }
  document["objects"] = Json::array();
  for (size_t k = 0; k < segmentation.objects.size(); ++k) {
    const SceneObject& object = segmentation.objects[k];
    Json json;
    json["id"] = kFirstObjectLabel + k;
    json["num_points"] = static_cast<int>(object.point_indices.size());
    json["bounds_m"] = BoundsJson(object.bounds);
    document["objects"].push_back(json);
  }
  document["timing_ms"] = {{"perception", perception_ms}, {"total", MillisecondsSince(loaded)}};

  if (!args.labels_out.empty()) {
    WriteLabelledCloud(
        args.input,
        LabelsPerFilePoint(segmentation.labels, cloud.source_indices, cloud.num_file_points),
        args.labels_out, args.scene.intrinsics);
  }
  EmitDocument(document, args.output);
  std::fprintf(stderr, "sqgrasp segment: %zu objects (%s mode) in %.1f ms%s%s\n",
               segmentation.objects.size(), ToString(options.mode).c_str(), segmentation.time_ms,
               args.labels_out.empty() ? "" : "; labels in ",
               args.labels_out.empty() ? "" : args.labels_out.c_str());
  return kExitSuccess;
}

int RunFitObject(const FitArgs& args) {
  if (!args.scene.crop.empty() || args.scene.seed != 0 || args.scene.segmentation != "touching") {
    throw UsageError("--crop, --seed and --segmentation apply to scenes, INPUT '" + args.input +
                     "' is fitted whole with --object-only; drop them or drop --object-only");
  }
  FitOptions options = BuildFitOptions(args);
  if (!args.output.empty()) CheckOutputPath(args.output);

  const LoadedCloud cloud = ReadCloudInput(args.input, args.scene.intrinsics);
  const Clock::time_point loaded = Clock::now();
  if (args.viewpoint.empty()) options.sensor_origin = cloud.sensor_origin;

  TimingMs timing;
  timing.perception = MillisecondsSince(loaded);
  const Clock::time_point fit_start = Clock::now();
  const FitResult fit = FitSuperquadric(cloud.points, options);
  timing.fitting = MillisecondsSince(fit_start);

  Json objects = Json::array();
  objects.push_back(ObjectJson(1, static_cast<int>(cloud.points.size()), fit));
  timing.total = MillisecondsSince(loaded);
  EmitDocument(ResultDocument(options.table, objects, timing), args.output);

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
  options.fit = BuildFitOptions(args);
  if (!args.output.empty()) CheckOutputPath(args.output);

  const LoadedCloud cloud = ReadCloudInput(args.input, args.scene.intrinsics);
  const Eigen::Vector3d sensor_origin =
      args.viewpoint.empty() ? cloud.sensor_origin : options.fit.sensor_origin;
  const SceneResult scene = FitScene(cloud.points, sensor_origin, options);
  WarnWithoutTable("fit", scene.segmentation, args.input);

  Json objects = Json::array();
  int failed = 0;
  for (const SceneObjectFit& object : scene.objects) {
    if (!object.fitted) {
      ++failed;
      std::fprintf(stderr, "sqgrasp fit: warning: object %u (%d points) has no model: %s\n",
                   object.label, object.num_points, object.error.c_str());
      continue;
    }
    objects.push_back(ObjectJson(static_cast<int>(object.label), object.num_points, object.fit));
  }
  TimingMs timing;
  timing.perception = scene.perception_ms;
  timing.fitting = scene.fitting_ms;
  timing.total = scene.total_ms;
  std::optional<Plane> table;
  std::vector<Eigen::Vector3d> hull;
  if (scene.segmentation.table) {
    table = scene.segmentation.table->plane;
    hull = scene.segmentation.table->hull_m;
  }
  EmitDocument(ResultDocument(table, objects, timing, hull), args.output);
  std::fprintf(stderr,
               "sqgrasp fit: %zu objects fitted%s in %.1f ms (segmentation %.1f ms, fits %.1f "
               "ms)\n",
               scene.objects.size() - failed, failed ? " (some without a model)" : "",
               scene.total_ms, scene.perception_ms, scene.fitting_ms);
  return kExitSuccess;
}

int RunFit(const FitArgs& args) {
  return args.object_only ? RunFitObject(args) : RunFitScene(args);
}

// The fitted semi-axes reordered to the true axes they are most parallel to,
// so the demo's rows compare like with like (a fit may name its axes in
// another order).
Eigen::Vector3d SemiAxesAlongTrueAxes(const Superquadric& truth, const Superquadric& fit) {
  const Eigen::Matrix3d R_TF = truth.X_WO().rotation().transpose() * fit.X_WO().rotation();
  std::array<int, 3> order = {0, 1, 2};
  std::array<int, 3> best = order;
  double best_alignment = -1.0;
  do {
    double alignment = 0.0;
    for (int i = 0; i < 3; ++i) alignment += std::abs(R_TF(i, order[i]));
    if (alignment > best_alignment) {
      best_alignment = alignment;
      best = order;
    }
  } while (std::next_permutation(order.begin(), order.end()));
  return {fit.semi_axes()(best[0]), fit.semi_axes()(best[1]), fit.semi_axes()(best[2])};
}

int RunDemo(const DemoArgs& args) {
  if (!args.output.empty()) CheckOutputPath(args.output);

  std::mt19937_64 rng(kDemoSeed);
  // The bundled object: a can-like superquadric (radius 35 mm, height 120 mm)
  // standing on the table z = 0 of the world frame.
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WO.translation() = Eigen::Vector3d(0.0, 0.0, 0.06);
  const Superquadric truth_W(Eigen::Vector3d(0.035, 0.035, 0.06), 0.25, 1.0, X_WO);
  const Eigen::Isometry3d X_WC = RandomCameraPose(rng, truth_W.center_W());
  ViewOptions view_options;
  view_options.depth_noise_m = kDemoDepthNoiseM;
  const SyntheticView view = RenderView({truth_W}, X_WC, view_options, rng);

  const Clock::time_point start = Clock::now();
  FitOptions options;
  options.table = view.table_C;
  TimingMs timing;
  const FitResult fit = FitSuperquadric(view.points_C, options);
  timing.fitting = MillisecondsSince(start);
  Json objects = Json::array();
  objects.push_back(ObjectJson(1, static_cast<int>(view.points_C.size()), fit));
  timing.total = MillisecondsSince(start);

  const Superquadric& truth_C = view.objects_C.front();
  const double iou = VolumetricIoU(truth_C, fit.superquadric);
  const Eigen::Vector3d true_mm = truth_C.semi_axes() * 1000.0;
  const Eigen::Vector3d fitted_mm = SemiAxesAlongTrueAxes(truth_C, fit.superquadric) * 1000.0;
  const double distance_m = (X_WC.translation() - truth_W.center_W()).norm();

  std::fprintf(stderr,
               "sqgrasp demo: a synthetic can on a table (camera seed %u) seen from %.2f m, %zu "
               "points, "
               "depth noise %.1f mm; default fit options with the table plane\n",
               kDemoSeed, distance_m, view.points_C.size(), kDemoDepthNoiseM * 1000.0);
  std::fprintf(stderr, "  %-8s %9s %9s %9s %7s %7s\n", "", "a1 [mm]", "a2 [mm]", "a3 [mm]", "e1",
               "e2");
  std::fprintf(stderr, "  %-8s %9.1f %9.1f %9.1f %7.2f %7.2f\n", "true", true_mm.x(), true_mm.y(),
               true_mm.z(), truth_C.e1(), truth_C.e2());
  std::fprintf(stderr, "  %-8s %9.1f %9.1f %9.1f %7.2f %7.2f\n", "fitted", fitted_mm.x(),
               fitted_mm.y(), fitted_mm.z(), fit.superquadric.e1(), fit.superquadric.e2());
  std::fprintf(stderr,
               "  volumetric IoU %.3f, RMS radial distance %.2f mm, fit %.2f ms (%s, %d "
               "iterations)\n",
               iou, fit.summary.rms_radial_m * 1000.0, fit.summary.time_ms,
               ToString(fit.summary.termination), fit.summary.iterations);
  std::fprintf(stderr,
               "  (fitted semi-axes are listed along the true axes they align with; exponents "
               "are in each model's own frame)\n");

  EmitDocument(ResultDocument(view.table_C, objects, timing), args.output);
  if (!args.output.empty()) {
    std::fprintf(stderr, "sqgrasp demo: result (sqgrasp/1 JSON) written to %s\n",
                 args.output.c_str());
  }
  return kExitSuccess;
}

void AddFitCommand(CLI::App& app, FitArgs* args) {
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
}

void AddSegmentCommand(CLI::App& app, SegmentArgs* args) {
  CLI::App* segment = app.add_subcommand(
      "segment",
      "Find the table and split the objects on it; write the table plane and hull and each "
      "object's point count and bounds as JSON, and optionally a labelled copy of the cloud.");
  segment
      ->add_option("INPUT", args->input,
                   "Scene in the camera frame, metres: .pcd, .ply, or a 16-bit depth .png with "
                   "--intrinsics. A `label` field in INPUT is never read.")
      ->required()
      ->type_name("FILE");
  AddSceneOptions(segment, &args->scene, "--mode");
  segment
      ->add_option("--labels-out", args->labels_out,
                   "Write INPUT again (same points, order and width x height) with a uint32 "
                   "`label` field: 0 invalid or background, 1 table, 2, 3, ... objects (the ids "
                   "of the JSON). Binary PCD, written atomically.")
      ->type_name("LABELS.pcd");
  segment
      ->add_option("-o,--output", args->output,
                   "Write the JSON result to FILE (atomically) instead of stdout.")
      ->type_name("FILE");
  segment->footer(
      "Example:\n"
      "  sqgrasp segment scene.pcd --labels-out labels.pcd -o segments.json\n"
      "Exit codes: 0 success (also when no table or object is found), 2 bad input or usage, "
      "1 internal error.");
}

void AddDemoCommand(CLI::App& app, DemoArgs* args) {
  CLI::App* demo = app.add_subcommand(
      "demo",
      "Render a synthetic single view of a superquadric on a table (fixed seed, 2 mm depth "
      "noise), fit it with the default options and print true vs fitted parameters and the "
      "volumetric IoU on stderr.");
  demo->add_option("-o,--output", args->output, "Where to write the sqgrasp/1 JSON result.")
      ->type_name("FILE")
      ->capture_default_str();
}

// The arguments in CLI11's reversed order. CLI11 takes "-0.5" for a value but
// "-.5" for an option, so a leading "-." becomes "-0.".
std::vector<std::string> ReversedArguments(int argc, char** argv) {
  std::vector<std::string> args;
  for (int i = argc - 1; i >= 1; --i) {
    std::string arg = argv[i];
    if (arg.size() > 2 && arg[0] == '-' && arg[1] == '.' &&
        std::isdigit(static_cast<unsigned char>(arg[2]))) {
      arg.insert(1, "0");
    }
    args.push_back(arg);
  }
  return args;
}

// "sqgrasp fit: " for the subcommand named on the command line, else "sqgrasp: ".
std::string MessagePrefix(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "fit" || arg == "segment" || arg == "demo") return "sqgrasp " + arg + ": ";
  }
  return "sqgrasp: ";
}

int Main(int argc, char** argv) {
  CLI::App app{
      "sqgrasp: tables, objects and superquadric models (and, later, grasps) for unknown "
      "objects seen in one depth view.",
      "sqgrasp"};
  app.set_version_flag("--version", std::string("sqgrasp ") + SQGRASP_VERSION);
  app.require_subcommand(1);
  app.footer(
      "Results go to -o FILE or, without it, to stdout as JSON; logs go to stderr.\n"
      "Exit codes: 0 success, 2 bad input or usage, 1 internal error.\n"
      "Run 'sqgrasp COMMAND --help' for a command's options.");
  FitArgs fit_args;
  SegmentArgs segment_args;
  DemoArgs demo_args;
  AddFitCommand(app, &fit_args);
  AddSegmentCommand(app, &segment_args);
  AddDemoCommand(app, &demo_args);

  const std::string prefix = MessagePrefix(argc, argv);
  try {
    app.parse(ReversedArguments(argc, argv));
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) {
      return app.exit(e);  // --help or --version, on stdout.
    }
    std::cerr << prefix << OneLine(e.what()) << ", run with --help for the options" << std::endl;
    return kExitUsage;
  }

  try {
    if (app.got_subcommand("fit")) return RunFit(fit_args);
    if (app.got_subcommand("segment")) return RunSegment(segment_args);
    if (app.got_subcommand("demo")) return RunDemo(demo_args);
    std::cerr << prefix << "no command given, run with --help" << std::endl;
    return kExitUsage;
  } catch (const UsageError& e) {
    std::cerr << prefix << OneLine(e.what()) << std::endl;
    return kExitUsage;
  } catch (const std::invalid_argument& e) {
    // The library's bad-input errors name the function, the value and a fix.
    std::cerr << prefix << OneLine(e.what()) << std::endl;
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << prefix << "internal error: " << OneLine(e.what()) << std::endl;
    return kExitInternalError;
  } catch (...) {
    std::cerr << prefix << "internal error of unknown type" << std::endl;
    return kExitInternalError;
  }
}

}  // namespace
}  // namespace sqgrasp::cli

int main(int argc, char** argv) {
  // Keep freed memory in the heap instead of returning it to the kernel: the
  // loader's buffers (a 640x480 PCD is several MB) are then reused by the
  // segmentation, which saves thousands of first-touch page faults in the
  // timed part of a run (costly on virtual machines: segmentation of the
  // mOSD scenes learn36 and learn38 in a fresh process took 41-60 ms
  // before, 27-37 ms after).
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  return sqgrasp::cli::Main(argc, argv);
}
