// sqgrasp-sim: the simulated clutter-removal benchmark (VGN/GIGA protocol,
// DESIGN.md §7; docs/sim.md). Runs rounds of `packed` or `pile` scenes in
// MuJoCo, one noisy depth view per attempt, a planner per view, and reports
// GSR and DR with 95 % intervals. `--shard I/N` runs a slice of the rounds
// and `sqgrasp-sim merge` puts the slices' RESULTS.json together (docs/sim.md,
// "Sweeps on a cluster").

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/apps/cli_io.h"
#include "sqgrasp/common/stopwatch.h"
#include "sqgrasp/robot/reach_map.h"
#include "sqgrasp/sim/arm.h"
#include "sqgrasp/sim/clutter_removal.h"
#include "sqgrasp/sim/results.h"

namespace sqgrasp::cli {
namespace {

struct SimArgs {
  std::string scenario = "packed";
  int rounds = 100;
  int objects_per_round = 5;
  std::string objects = "../shared/data/ycb";
  std::string planner = "sqgrasp";
  std::string planner_cmd;
  std::uint64_t seed = 1;
  std::string output;
  std::string views_dir;
  std::string plot;
  double friction = 1.0;
  double finger_force = 70.0;
  double timestep = 0.002;
  int solver_iterations = 50;
  bool push_through = false;
  double max_object_width = 0.0;
  std::string shard;  // I/N; empty: the whole run
  std::string robot;  // empty: the free-floating hand
  std::vector<double> robot_base;
  bool no_robot_filter = false;
  std::string reach;
};

struct MergeArgs {
  std::vector<std::string> shards;
  std::string output;
  std::string plot;
};

// Success per object type as a PNG bar chart (gnuplot); a missing gnuplot
// is a warning, not a failure of the run.
void WritePlot(const std::vector<sim::ObjectTypeTally>& per_type, const std::string& title,
               const std::string& path) {
  const std::string data = path + ".dat";
  {
    std::FILE* out = std::fopen(data.c_str(), "w");
    if (out == nullptr) throw UsageError("--plot '" + path + "' cannot be written");
    int row = 0;
    for (const sim::ObjectTypeTally& tally : per_type) {
      std::fprintf(out, "%d \"%s\" %.4f %d\n", row++, tally.object.c_str(),
                   tally.attempts > 0 ? static_cast<double>(tally.successes) / tally.attempts : 0.0,
                   tally.attempts);
    }
    std::fclose(out);
  }
  const std::string script =
      "set terminal pngcairo size 1200,600 noenhanced\n"
      "set output '" +
      path +
      ".tmp'\n"
      "set title '" +
      title +
      "'\n"
      "set ylabel 'grasp success rate'\nset yrange [0:1.05]\nset style fill solid 0.6\n"
      "set boxwidth 0.7\nset xtics rotate by -45 nomirror\nset grid ytics\nunset key\n"
      "plot '" +
      data +
      "' using 1:3:xtic(2) with boxes, '' using 1:($3+0.03):(sprintf('%d',$4)) "
      "with labels\n";
  std::FILE* gnuplot = ::popen("gnuplot 2>/dev/null", "w");
  const bool ok =
      gnuplot != nullptr && std::fputs(script.c_str(), gnuplot) >= 0 && ::pclose(gnuplot) == 0;
  std::filesystem::remove(data);
  if (!ok || !std::filesystem::exists(path + ".tmp")) {
    std::filesystem::remove(path + ".tmp");
    std::fprintf(stderr,
                 "sqgrasp-sim: warning: gnuplot failed, no plot written (install "
                 "gnuplot-nox)\n");
    return;
  }
  std::filesystem::rename(path + ".tmp", path);
}

// The protocol's options from the arguments, validated.
sim::ClutterOptions ClutterOptionsFrom(const SimArgs& args) {
  sim::ClutterOptions options;
  if (args.scenario == "packed") {
    options.scenario = sim::Scenario::kPacked;
  } else if (args.scenario == "pile") {
    options.scenario = sim::Scenario::kPile;
  } else {
    throw UsageError("--scenario '" + args.scenario + "' is unknown, use packed or pile");
  }
  options.rounds = args.rounds;
  options.objects_per_round = args.objects_per_round;
  options.seed = args.seed;
  options.physics.sliding_friction = args.friction;
  options.physics.finger_force_n = args.finger_force;
  options.physics.timestep_s = args.timestep;
  options.physics.solver_iterations = args.solver_iterations;
  options.physics.stop_approach_at_contact = !args.push_through;
  options.views_dir = args.views_dir;
  if (!args.shard.empty()) options.shard = ParseShard(args.shard, "--shard");
  if (args.robot.empty() &&
      (!args.robot_base.empty() || args.no_robot_filter || !args.reach.empty())) {
    throw UsageError(
        "--robot-base, --no-robot-filter and --reach need --robot, pass e.g. --robot ur5");
  }
  if (!args.robot.empty()) {
    std::optional<Eigen::Isometry3d> X_WB;
    if (!args.robot_base.empty()) X_WB = ParsePose(args.robot_base, "--robot-base");
    try {
      options.physics.arm = sim::SimArm::Load(args.robot, X_WB, sim::HandBoxesOf(options.physics));
    } catch (const std::invalid_argument& e) {
      throw UsageError("--robot " + args.robot + ": " + OneLine(e.what()));
    }
  }
  options.Validate();
  return options;
}

// The output paths and the width limit, before any work.
void CheckRunArgs(const SimArgs& args) {
  if (!args.output.empty()) CheckOutputPath(args.output);
  if (!args.plot.empty()) CheckOutputPath(args.plot);
  if (!args.views_dir.empty() && !std::filesystem::is_directory(args.views_dir)) {
    throw UsageError("--views-dir '" + args.views_dir + "' is not a directory, create it first");
  }
  if (!(args.max_object_width >= 0.0) || !std::isfinite(args.max_object_width)) {
    throw UsageError("--max-object-width " + std::to_string(args.max_object_width) +
                     " is not a width; give metres > 0 (e.g. 0.08, the hand's opening) or 0 "
                     "to keep every object");
  }
}

// The object set, without the types wider than --max-object-width (named on
// stderr); `info` records what was kept and left out.
std::vector<sim::ObjectType> LoadSet(const SimArgs& args, sim::Scenario scenario,
                                     sim::ObjectSetInfo* info) {
  std::vector<sim::ObjectType> set =
      args.objects == "primitives" ? sim::PrimitiveObjectSet() : sim::LoadObjectSet(args.objects);
  std::vector<std::string> excluded;
  if (args.max_object_width > 0.0) {
    set = sim::ObjectsThatFit(set, scenario, args.max_object_width, &excluded);
    if (set.empty()) {
      throw UsageError("--max-object-width " + std::to_string(args.max_object_width) +
                       " leaves no object of '" + args.objects + "'; raise it or pass 0");
    }
    std::cerr << "sqgrasp-sim: " << excluded.size() << " object types wider than "
              << args.max_object_width << " m at the largest scale left out";
    for (std::size_t i = 0; i < excluded.size(); ++i) {
      std::cerr << (i == 0 ? ": " : ", ") << excluded[i];
    }
    std::cerr << "\n";
  }
  info->dir = args.objects;
  info->max_object_width_m = args.max_object_width;
  for (const sim::ObjectType& type : set) info->types.push_back(type.name);
  info->excluded = excluded;
  return set;
}

// The planner of --planner or --planner-cmd and its name in RESULTS.json; an
// external one works in `scratch` (created here, removed by the caller).
sim::SimPlanner MakePlanner(const SimArgs& args, const sim::ClutterOptions& options,
                            std::string* name, std::filesystem::path* scratch) {
  *name = args.planner;
  const bool arm_aware = options.physics.arm && !args.no_robot_filter;
  if ((args.no_robot_filter || !args.reach.empty()) &&
      (args.planner != "sqgrasp" || !args.planner_cmd.empty())) {
    throw UsageError(
        "--no-robot-filter and --reach choose variants of the sqgrasp planner; "
        "drop them or use --planner sqgrasp");
  }
  if (args.no_robot_filter && !args.reach.empty()) {
    throw UsageError(
        "--reach adds the map's index to the robot filter's planner; drop "
        "--no-robot-filter or --reach");
  }
  if (!args.planner_cmd.empty()) {
    *name = "external";
    *scratch =
        std::filesystem::temp_directory_path() / ("sqgrasp-sim-" + std::to_string(::getpid()));
    std::filesystem::create_directories(*scratch);
    return sim::ExternalPlanner(args.planner_cmd, scratch->string());
  }
  if (args.planner == "sqgrasp") {
    if (!arm_aware) return sim::SqgraspPlanner();
    std::shared_ptr<const ReachabilityMap> map;
    *name = "sqgrasp+ik-filter";
    if (!args.reach.empty()) {
      try {
        map = std::make_shared<const ReachabilityMap>(ReachabilityMap::Load(args.reach));
      } catch (const std::exception& e) {
        throw UsageError("--reach '" + args.reach + "': " + OneLine(e.what()));
      }
      if (map->robot() != options.physics.arm->robot().name() ||
          map->dof() != options.physics.arm->dof()) {
        throw UsageError("--reach map '" + args.reach + "' is for " + map->robot() +
                         ", not --robot " + options.physics.arm->robot().name() +
                         ", build it for the same arm");
      }
      *name += "+reach";
    }
    return sim::SqgraspPlanner(options.physics.arm, map);
  }
  if (args.planner == "baseline") return sim::BaselinePlanner();
  throw UsageError("--planner '" + args.planner +
                   "' is unknown, use sqgrasp or baseline (or --planner-cmd)");
}

// The --plot of a run (or of a merged one).
void WriteRunPlot(const std::vector<sim::RoundRecord>& rounds, const std::string& scenario,
                  const std::string& planner, const std::string& path) {
  WritePlot(sim::SuccessPerObjectType(rounds),
            "sqgrasp-sim " + scenario + ", " + planner + ": success per object (" +
                std::to_string(sim::Summarize(rounds).attempts) + " attempts)",
            path);
}

// The one-line summary on stderr; `what` follows the round count.
void PrintSummary(const std::vector<sim::RoundRecord>& rounds, const std::string& scenario,
                  const std::string& planner, const std::string& what, double wall_s, bool arm) {
  const sim::ClutterSummary summary = sim::Summarize(rounds);
  std::fprintf(stderr,
               "sqgrasp-sim: %s, %s planner, %d rounds%s: GSR %.1f %% [%.1f, %.1f], DR %.1f %% "
               "[%.1f, %.1f] (%d of %d attempts, %d of %d objects) in %.0f s\n",
               scenario.c_str(), planner.c_str(), summary.rounds, what.c_str(), 100 * summary.gsr,
               100 * summary.gsr_ci95[0], 100 * summary.gsr_ci95[1], 100 * summary.dr,
               100 * summary.dr_ci95[0], 100 * summary.dr_ci95[1], summary.successes,
               summary.attempts, summary.removed, summary.placed, wall_s);
  int unreachable = 0, arm_collision = 0, detours = 0;
  for (const sim::RoundRecord& round : rounds) {
    for (const sim::AttemptRecord& a : round.attempts) {
      unreachable += a.outcome.result == sim::GraspResult::kUnreachable;
      arm_collision += a.outcome.result == sim::GraspResult::kArmCollision;
      detours += a.outcome.detour;
    }
  }
  if (arm) {
    std::fprintf(stderr, "sqgrasp-sim: the arm: %d unreachable, %d arm collisions, %d detours\n",
                 unreachable, arm_collision, detours);
  }
}

int Run(const SimArgs& args) {
  const sim::ClutterOptions options = ClutterOptionsFrom(args);
  CheckRunArgs(args);
  sim::ObjectSetInfo object_set;
  const std::vector<sim::ObjectType> set = LoadSet(args, options.scenario, &object_set);
  std::string planner_name;
  std::filesystem::path scratch;
  const sim::SimPlanner planner = MakePlanner(args, options, &planner_name, &scratch);

  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  const Stopwatch stopwatch;
  auto elapsed_s = [&] { return stopwatch.ElapsedSeconds(); };
  std::vector<sim::RoundRecord> rounds;
  try {
    rounds = sim::RunClutterRemoval(set, planner, options, [&](int done, int total) {
      if (!terminal) return;
      const double eta = elapsed_s() * (total - done) / done;
      std::fprintf(stderr, "\rsqgrasp-sim: round %d of %d, ETA %.0f s   ", done, total, eta);
    });
  } catch (...) {
    if (!scratch.empty()) std::filesystem::remove_all(scratch);
    throw;
  }
  if (!scratch.empty()) std::filesystem::remove_all(scratch);
  if (terminal) std::fprintf(stderr, "\n");
  const double wall_s = elapsed_s();

  if (!args.plot.empty()) WriteRunPlot(rounds, args.scenario, planner_name, args.plot);
  EmitText(sim::ResultsJson(rounds, options, planner_name, object_set, wall_s), args.output);
  PrintSummary(rounds, args.scenario, planner_name,
               options.shard.whole() ? "" : " (shard " + options.shard.Name() + ")", wall_s,
               options.physics.arm != nullptr);
  return kExitSuccess;
}

// sqgrasp-sim merge: the RESULTS.json of the whole run from its shards'.
int RunMerge(const MergeArgs& args) {
  if (!args.output.empty()) CheckOutputPath(args.output);
  if (!args.plot.empty()) CheckOutputPath(args.plot);
  std::vector<std::pair<std::string, std::string>> documents;
  for (const std::string& path : args.shards) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw UsageError("shard results '" + path + "' cannot be opened, check the path");
    std::ostringstream text;
    text << in.rdbuf();
    documents.emplace_back(path, text.str());
  }
  const sim::MergedRun run = sim::MergeShardResults(documents);
  const std::string scenario = run.options.scenario == sim::Scenario::kPacked ? "packed" : "pile";
  if (!args.plot.empty()) WriteRunPlot(run.rounds, scenario, run.planner, args.plot);
  EmitText(sim::ResultsJson(run.rounds, run.options, run.planner, run.object_set, run.wall_time_s),
           args.output);
  PrintSummary(run.rounds, scenario, run.planner,
               " (merged from " + std::to_string(args.shards.size()) + " shards)", run.wall_time_s,
               run.options.physics.arm != nullptr);
  return kExitSuccess;
}

// Runs `body` and maps its errors to exit codes.
template <typename Body>
int Guarded(const Body& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::cerr << "sqgrasp-sim: " << OneLine(e.what()) << std::endl;
    return kExitUsage;
  } catch (const std::invalid_argument& e) {
    std::cerr << "sqgrasp-sim: " << OneLine(e.what()) << std::endl;
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "sqgrasp-sim: internal error: " << OneLine(e.what()) << std::endl;
    return kExitInternalError;
  }
}

int MergeMain(int argc, char** argv) {
  CLI::App app{
      "sqgrasp-sim merge: the RESULTS.json of a whole run from the RESULTS.json of its shards "
      "(sqgrasp-sim --shard I/N, any order). The shards must be all N of one run (the same "
      "options, planner, object set and seed). The result is the document the unsharded run "
      "writes, byte for byte, but for wall_time_s: the sum of the shards'. Totals, intervals, "
      "per-object tallies and planning times are recomputed from the rounds.",
      "sqgrasp-sim merge"};
  MergeArgs args;
  app.add_option("SHARD_RESULTS", args.shards, "The shards' RESULTS.json, one per shard.")
      ->required()
      ->type_name("RESULTS.json");
  app.add_option("-o,--output", args.output, "Write the merged RESULTS.json there, not stdout.");
  app.add_option("--plot", args.plot, "Write a PNG of success per object type of the whole run.");
  app.footer("Exit codes: 0 success, 2 bad input or usage, 1 internal error.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    std::cerr << "sqgrasp-sim merge: " << OneLine(e.what()) << ", run with --help for the options"
              << std::endl;
    return kExitUsage;
  }
  return Guarded([&] { return RunMerge(args); });
}

int Main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "merge") return MergeMain(argc - 1, argv + 1);
  CLI::App app{
      "sqgrasp-sim: the simulated clutter-removal benchmark (VGN/GIGA): rounds of packed or "
      "pile scenes in MuJoCo, one noisy depth view per attempt, a planner per view; reports "
      "GSR and DR with 95 % intervals.",
      "sqgrasp-sim"};
  SimArgs args;
  app.add_option("--scenario", args.scenario, "packed or pile.")->capture_default_str();
  app.add_option("--rounds", args.rounds, "Rounds to run.")->capture_default_str();
  app.add_option("--objects-per-round", args.objects_per_round, "Objects placed per round.")
      ->capture_default_str();
  app.add_option("--objects", args.objects,
                 "A directory of YCB-style object folders (textured.obj, textured_vhacd.stl, "
                 "object.urdf), or 'primitives' for boxes, cylinders and spheres.")
      ->capture_default_str();
  app.add_option("--planner", args.planner, "sqgrasp or baseline.")->capture_default_str();
  app.add_option("--planner-cmd", args.planner_cmd,
                 "An external planner: a command with {pcd} {camera_pose} {out_json}; it writes "
                 "sqgrasp/1 grasps.");
  app.add_option("--seed", args.seed, "Seed of the scenes and views.")->capture_default_str();
  app.add_option("-o,--output", args.output, "Write RESULTS.json there instead of stdout.");
  app.add_option("--views-dir", args.views_dir,
                 "Keep every view there as an organised PCD (camera frame) and its camera pose.");
  app.add_option("--plot", args.plot, "Write a PNG of success per object type.");
  app.add_option("--friction", args.friction, "Sliding friction coefficient of every contact.")
      ->capture_default_str();
  app.add_option("--finger-force", args.finger_force, "Finger force limit, N (Franka hand: 70).")
      ->capture_default_str();
  app.add_option("--timestep", args.timestep, "Physics time step, s.")->capture_default_str();
  app.add_option("--solver-iterations", args.solver_iterations, "MuJoCo solver iterations.")
      ->capture_default_str();
  app.add_option("--max-object-width", args.max_object_width,
                 "Leave out object types whose upright footprint is wider than this (m) at the "
                 "scenario's largest scale (0.08: those that always fit the hand); 0 keeps all.")
      ->capture_default_str();
  app.add_flag("--push-through", args.push_through,
               "The approach pushes on until blocked instead of stopping at the first contact "
               "(VGN's rule, the default).");
  app.add_option("--shard", args.shard,
                 "Run only shard I of N: the rounds r with r % N == I, each exactly as in the "
                 "whole run. RESULTS.json then says which shard it is; `sqgrasp-sim merge` "
                 "puts the N shards' together (docs/sim.md, \"Sweeps on a cluster\").")
      ->type_name("I/N");
  app.add_option("--robot", args.robot,
                 "Carry the hand on an arm (ur5, ur5e, panda or a robot YAML) standing beside "
                 "the table; every attempt is planned (IK, checked joint and Cartesian moves) "
                 "and executed by the arm's servos (docs/sim.md, \"An arm in the loop\"). "
                 "Without it the hand floats free.");
  app.add_option("--robot-base", args.robot_base,
                 "The arm's base pose in the world frame (default: 0.5 m from the workspace "
                 "centre along -x, on the table).")
      ->expected(7)
      ->type_name("X Y Z QW QX QY QZ");
  app.add_flag("--no-robot-filter", args.no_robot_filter,
               "With --robot, execute the robot-agnostic ranking (the first grasp as without "
               "an arm) instead of the grasps the arm's IK can execute.");
  app.add_option("--reach", args.reach,
                 "With --robot, add this reachability map's index to the score (as plan "
                 "--reach); the map must be for the same arm.");
  app.footer(
      "Sweeps: sqgrasp-sim merge [-o RESULTS.json] SHARD_RESULTS... merges the results of "
      "--shard runs (sqgrasp-sim merge --help).\n"
      "Exit codes: 0 success, 2 bad input or usage, 1 internal error.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    std::cerr << "sqgrasp-sim: " << OneLine(e.what()) << ", run with --help for the options"
              << std::endl;
    return kExitUsage;
  }
  return Guarded([&] { return Run(args); });
}

}  // namespace
}  // namespace sqgrasp::cli

int main(int argc, char** argv) { return sqgrasp::cli::Main(argc, argv); }
