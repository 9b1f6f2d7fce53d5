// sqgrasp-bench-fit: the fitting benchmark of DESIGN.md §7. Generates random
// superquadrics resting on a table, renders one view of each by exact ray
// casting, fits every view with each mirror mode and fit mode side by side
// (same views for all), and writes JSON with IoU, Chamfer and time figures.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "sqgrasp/bench/statistics.h"
#include "sqgrasp/fitting/fit.h"
#include "sqgrasp/geometry/metrics.h"
#include "sqgrasp/synthetic/view.h"

namespace sqgrasp {
namespace {

struct Condition {
  std::string name;
  double depth_noise_m;
  double outlier_fraction;
};

struct Config {
  MirrorMode mirror;
  FitMode mode;
  ResidualKind residual;
};

struct Sample {
  double iou = 0.0;
  double chamfer_m = 0.0;
  double time_ms = 0.0;
  double rms_m = 0.0;
  int iterations = 0;
  bool failed = false;
};

using bench::Quantile;

nlohmann::json Quartiles(const std::vector<double>& v) {
  return {{"q1", Quantile(v, 0.25)}, {"median", Quantile(v, 0.5)}, {"q3", Quantile(v, 0.75)}};
}

int Run(int argc, char** argv) {
  CLI::App app{"sqgrasp-bench-fit: single-view superquadric fitting benchmark (DESIGN.md §7)"};
  int num_objects = 200;
  unsigned seed = 2026;
  std::string output;
  double chamfer_spacing = 0.002;
  int target_points = 1500;
  bool quick = false;
  double report_below = -1.0;
  FitOptions tuned;  // solver settings shared by every config
  std::vector<std::string> mirror_names = {"none", "bbox", "estimated"};
  std::vector<std::string> mode_names = {"shape", "full"};
  std::vector<std::string> residual_names = {"radial"};
  app.add_option("-n,--objects", num_objects, "Objects (views) per condition")
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "Seed of shapes, cameras and noise");
  app.add_option("--points", target_points, "Points per view (ray grid is scaled to it)")
      ->check(CLI::PositiveNumber);
  app.add_option("--chamfer-spacing", chamfer_spacing,
                 "Surface sample spacing of the Chamfer distance, metres")
      ->check(CLI::PositiveNumber);
  app.add_option("--mirror", mirror_names, "Mirror modes to compare")
      ->check(CLI::IsMember({"none", "bbox", "estimated"}));
  app.add_option("--mode", mode_names, "Fit modes to compare")
      ->check(CLI::IsMember({"shape", "full"}));
  app.add_option("--residual", residual_names, "Residuals to compare")
      ->check(CLI::IsMember({"radial", "solina"}));
  app.add_flag("--quick", quick, "Only sigma = 2 mm, with and without outliers");
  app.add_option("--report-below", report_below,
                 "Print truth and fit of every object whose IoU is below this (stderr)");
  app.add_option("-o,--output", output, "Write the JSON here (default: stdout)");
  app.add_option("--subsample", tuned.subsample_size, "FitOptions::subsample_size");
  app.add_option("--screening-iterations", tuned.screening_iterations,
                 "FitOptions::screening_iterations");
  app.add_option("--finalists", tuned.num_finalists, "FitOptions::num_finalists");
  app.add_option("--max-iterations", tuned.max_iterations, "FitOptions::max_iterations");
  app.add_option("--refine-iterations", tuned.max_refine_iterations,
                 "FitOptions::max_refine_iterations");
  app.add_option("--loss-scale", tuned.loss_scale_m, "FitOptions::loss_scale_m (metres)");
  bool no_restarts = false;
  app.add_flag("--no-restarts", no_restarts, "FitOptions::axis_restarts = false");
  CLI11_PARSE(app, argc, argv);
  tuned.axis_restarts = !no_restarts;

  std::vector<Condition> conditions = {{"sigma_0mm", 0.0, 0.0},
                                       {"sigma_1mm", 0.001, 0.0},
                                       {"sigma_2mm", 0.002, 0.0},
                                       {"sigma_4mm", 0.004, 0.0},
                                       {"sigma_2mm_outliers_10pct", 0.002, 0.1}};
  if (quick) conditions = {conditions[2], conditions[4]};
  std::vector<Config> configs;
  for (const auto& r : residual_names)
    for (const auto& m : mirror_names)
      for (const auto& f : mode_names) {
        Config c;
        c.mirror = m == "none"   ? MirrorMode::kNone
                   : m == "bbox" ? MirrorMode::kBoundingBox
                                 : MirrorMode::kEstimated;
        c.mode = f == "shape" ? FitMode::kShape : FitMode::kFull;
        c.residual = r == "radial" ? ResidualKind::kRadial : ResidualKind::kSolina;
        configs.push_back(c);
      }

  nlohmann::json results = nlohmann::json::array();
  for (const Condition& condition : conditions) {
    // The same shapes and cameras for every condition and config.
    std::mt19937_64 rng(seed);
    std::vector<std::vector<Sample>> samples(configs.size());
    std::vector<double> num_points;
    int num_lying = 0;
    for (int i = 0; i < num_objects; ++i) {
      const Superquadric object_W = RandomRestingSuperquadric(rng);
      num_lying += std::abs(object_W.X_WO().linear()(2, 2)) < 0.5;
      const Eigen::Isometry3d X_WC = RandomCameraPose(rng, object_W.center_W());
      ViewOptions view_options;
      view_options.target_points = target_points;
      view_options.depth_noise_m = condition.depth_noise_m;
      view_options.outlier_fraction = condition.outlier_fraction;
      const SyntheticView view = RenderView({object_W}, X_WC, view_options, rng);
      num_points.push_back(static_cast<double>(view.points_C.size()));
      const Superquadric& truth = view.objects_C.front();
      for (size_t c = 0; c < configs.size(); ++c) {
        FitOptions options = tuned;
        options.mirror = configs[c].mirror;
        options.mode = configs[c].mode;
        options.residual = configs[c].residual;
        options.table = view.table_C;
        Sample s;
        try {
          const FitResult fit = FitSuperquadric(view.points_C, options);
          if (fit.summary.termination == FitTermination::kFailed) {
            throw std::runtime_error(fit.summary.message);
          }
          s.iou = VolumetricIoU(truth, fit.superquadric);
          s.chamfer_m = ChamferDistance(truth, fit.superquadric, chamfer_spacing);
          s.time_ms = fit.summary.time_ms;
          s.rms_m = fit.summary.rms_radial_m;
          s.iterations = fit.summary.iterations;
          if (s.iou < report_below) {
            const Superquadric& f = fit.superquadric;
            const Eigen::Vector3d up = view.table_C.normal();
            auto vertical = [&](const Superquadric& q) {
              const Eigen::Vector3d v = q.X_WO().linear().transpose() * up;
              int k = 0;
              v.cwiseAbs().maxCoeff(&k);
              return k;
            };
            std::fprintf(
                stderr,
                "  obj %3d %-9s %-5s IoU %.3f truth a %.3f %.3f %.3f e %.2f %.2f up%d  fit a "
                "%.3f %.3f %.3f e %.2f %.2f up%d  centre err %.1f mm  n %zu it %d\n",
                i, ToString(configs[c].mirror), ToString(configs[c].mode), s.iou, truth.a1(),
                truth.a2(), truth.a3(), truth.e1(), truth.e2(), vertical(truth), f.a1(), f.a2(),
                f.a3(), f.e1(), f.e2(), vertical(f), 1e3 * (f.center_W() - truth.center_W()).norm(),
                view.points_C.size(), s.iterations);
          }
        } catch (const std::exception& e) {
          s.failed = true;
          std::cerr << "object " << i << ": " << e.what() << "\n";
        }
        samples[c].push_back(s);
      }
    }
    for (size_t c = 0; c < configs.size(); ++c) {
      std::vector<double> iou, chamfer, time, rms;
      int above = 0, failed = 0;
      for (const Sample& s : samples[c]) {
        if (s.failed) {
          ++failed;
          iou.push_back(0.0);
          continue;
        }
        iou.push_back(s.iou);
        chamfer.push_back(s.chamfer_m);
        time.push_back(s.time_ms);
        rms.push_back(s.rms_m);
        above += s.iou > 0.8;
      }
      const double share = static_cast<double>(above) / static_cast<double>(samples[c].size());
      results.push_back({{"condition", condition.name},
                         {"depth_noise_m", condition.depth_noise_m},
                         {"outlier_fraction", condition.outlier_fraction},
                         {"mirror", ToString(configs[c].mirror)},
                         {"mode", ToString(configs[c].mode)},
                         {"residual", ToString(configs[c].residual)},
                         {"objects", samples[c].size()},
                         {"lying_objects", num_lying},
                         {"failed", failed},
                         {"iou", Quartiles(iou)},
                         {"share_iou_above_0_8", share},
                         {"chamfer_m", Quartiles(chamfer)},
                         {"rms_radial_m", Quartiles(rms)},
                         {"time_ms", Quartiles(time)},
                         {"points_per_view", Quartiles(num_points)}});
      std::fprintf(stderr,
                   "%-26s %-9s %-5s %-6s IoU median %.3f q1 %.3f  >0.8 %5.1f%%  Chamfer %.2f mm  "
                   "time %.2f ms  (%d failed)\n",
                   condition.name.c_str(), ToString(configs[c].mirror), ToString(configs[c].mode),
                   ToString(configs[c].residual), Quantile(iou, 0.5), Quantile(iou, 0.25),
                   100 * share, 1e3 * Quantile(chamfer, 0.5), Quantile(time, 0.5), failed);
    }
  }
  nlohmann::json doc = {
      {"schema", "sqgrasp-bench-fit/1"},
      {"protocol",
       {{"description",
         "random superquadrics resting on a table (semi-axes 2-12 cm, exponents 0.1-1.9, 25% "
         "lying on a side), one camera at 0.6-0.9 m and 30-60 deg elevation, exact ray casting "
         "with table occlusion, depth noise along the ray; outliers uniform in the view's box "
         "grown by 3 cm; the true table plane is given to the fitter"},
        {"objects_per_condition", num_objects},
        {"seed", seed},
        {"target_points", target_points},
        {"chamfer_spacing_m", chamfer_spacing},
        {"hardware_threads", std::thread::hardware_concurrency()},
        {"solver",
         {{"subsample_size", tuned.subsample_size},
          {"screening_iterations", tuned.screening_iterations},
          {"num_finalists", tuned.num_finalists},
          {"max_iterations", tuned.max_iterations},
          {"max_refine_iterations", tuned.max_refine_iterations},
          {"loss_scale_m", tuned.loss_scale_m},
          {"axis_restarts", tuned.axis_restarts}}},
        {"timing", "fit.time_ms: single-thread wall time of FitSuperquadric"}}},
      {"results", results}};
  const std::string text = doc.dump(2) + "\n";
  if (output.empty()) {
    std::cout << text;
  } else {
    const std::string tmp = output + ".tmp";
    {
      std::ofstream out(tmp);
      out << text;
      if (!out) {
        std::cerr << "sqgrasp-bench-fit: cannot write " << tmp << "\n";
        return 2;
      }
    }
    if (std::rename(tmp.c_str(), output.c_str()) != 0) {
      std::cerr << "sqgrasp-bench-fit: cannot rename " << tmp << " to " << output << "\n";
      return 2;
    }
    std::cerr << "wrote " << output << "\n";
  }
  return 0;
}

}  // namespace
}  // namespace sqgrasp

int main(int argc, char** argv) { return sqgrasp::Run(argc, argv); }
