#pragma once

// The subcommands of `sqgrasp`, one file each (docs/architecture.md, "Add a
// CLI subcommand"): each registers itself with its options on the app and
// returns what runs it once the command line is parsed.

#include <CLI/CLI.hpp>
#include <functional>

namespace sqgrasp::cli {

/// A registered subcommand: `run` executes it when `app` was named on the
/// command line, and returns the exit code (or throws UsageError, or a
/// library's std::invalid_argument, for bad input: exit code 2).
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command AddPlanCommand(CLI::App& app);     // plan_command.cc
Command AddFitCommand(CLI::App& app);      // fit_command.cc
Command AddSegmentCommand(CLI::App& app);  // segment_command.cc
Command AddDemoCommand(CLI::App& app);     // demo_command.cc
Command AddReachCommand(CLI::App& app);    // reach_command.cc: build, query, info, base

}  // namespace sqgrasp::cli
