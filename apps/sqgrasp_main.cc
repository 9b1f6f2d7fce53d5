// sqgrasp: the command-line tool. Results go to -o FILE or, without it, to
// stdout as JSON and nothing else; logs go to stderr. Exit codes: 0 success,
// 2 bad input or usage, 1 unexpected internal failure (DESIGN.md §2).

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

struct FitArgs {
  std::string input;
  bool object_only = false;
  std::vector<double> table;
  std::string mirror;
  std::string mode;
  std::string residual;
  std::vector<double> viewpoint;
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

int RunFit(const FitArgs& args) {
  if (!args.object_only) {
    throw UsageError(
        "scene segmentation (table and object splitting) is not available yet, INPUT '" +
        args.input + "', pass --object-only with a cloud that holds one object's points");
  }
  FitOptions options = BuildFitOptions(args);
  if (!args.output.empty()) CheckOutputPath(args.output);

  const LoadedCloud cloud = ReadPointCloud(args.input);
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
      "fit", "Fit a superquadric to one object's points and write the sqgrasp/1 JSON result.");
  fit->add_option("INPUT", args->input,
                  "Point cloud of one object in the camera frame, metres: .pcd (ascii, binary or "
                  "binary_compressed; organised or not; extra fields such as rgb or label are "
                  "ignored) or .ply. NaN/Inf points are skipped; the PCD VIEWPOINT translation "
                  "is the sensor origin, its rotation is ignored.")
      ->required()
      ->type_name("FILE");
  fit->add_flag("--object-only", args->object_only,
                "INPUT holds a single object's points (required for now: scene segmentation "
                "into table and objects comes later).");
  fit->add_option("--table", args->table,
                  "Support plane n.p + d = 0 in the cloud's frame, with n pointing up, towards "
                  "the camera's side (need not be unit length; negative values are fine). "
                  "Enables the table-aligned pose and the rest-on-table constraint.")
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
      "Example:\n"
      "  sqgrasp fit mug.pcd --object-only --table 0 -0.7 -0.71 0.52 -o mug.json\n"
      "Exit codes: 0 success, 2 bad input or usage, 1 internal error.");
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
    if (arg == "fit" || arg == "demo") return "sqgrasp " + arg + ": ";
  }
  return "sqgrasp: ";
}

int Main(int argc, char** argv) {
  CLI::App app{
      "sqgrasp: superquadric models (and, later, grasps) for unknown objects seen in one depth "
      "view.",
      "sqgrasp"};
  app.set_version_flag("--version", std::string("sqgrasp ") + SQGRASP_VERSION);
  app.require_subcommand(1);
  app.footer(
      "Results go to -o FILE or, without it, to stdout as JSON; logs go to stderr.\n"
      "Exit codes: 0 success, 2 bad input or usage, 1 internal error.\n"
      "Run 'sqgrasp COMMAND --help' for a command's options.");
  FitArgs fit_args;
  DemoArgs demo_args;
  AddFitCommand(app, &fit_args);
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

int main(int argc, char** argv) { return sqgrasp::cli::Main(argc, argv); }
