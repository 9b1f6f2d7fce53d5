// sqgrasp: the command-line tool. Results go to -o FILE or, without it, to
// stdout as JSON and nothing else; logs go to stderr. Exit codes: 0 success,
// 2 bad input or usage, 1 unexpected internal failure (DESIGN.md §2). Each
// subcommand is a file of its own (commands.h); this one parses the command
// line, runs the command named and turns errors into exit codes.

#include <malloc.h>

#include <CLI/CLI.hpp>
#include <cctype>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sqgrasp/apps/cli_io.h"
#include "sqgrasp/apps/commands.h"

#ifndef SQGRASP_VERSION
#define SQGRASP_VERSION "unknown"
#endif

namespace sqgrasp::cli {
namespace {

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
std::string MessagePrefix(int argc, char** argv, const std::vector<Command>& commands) {
  for (int i = 1; i < argc; ++i) {
    for (const Command& command : commands) {
      if (argv[i] == command.app->get_name()) return "sqgrasp " + command.app->get_name() + ": ";
    }
  }
  return "sqgrasp: ";
}

int Main(int argc, char** argv) {
  CLI::App app{
      "sqgrasp: tables, objects, superquadric models and parallel-jaw grasps for unknown "
      "objects seen in one depth view.",
      "sqgrasp"};
  app.set_version_flag("--version", std::string("sqgrasp ") + SQGRASP_VERSION);
  app.require_subcommand(1);
  app.footer(
      "Results go to -o FILE or, without it, to stdout as JSON; logs go to stderr.\n"
      "Exit codes: 0 success, 2 bad input or usage, 1 internal error.\n"
      "Run 'sqgrasp COMMAND --help' for a command's options.");
  // The order of --help.
  const std::vector<Command> commands = {AddPlanCommand(app), AddFitCommand(app),
                                         AddSegmentCommand(app), AddDemoCommand(app),
                                         AddReachCommand(app)};
  const std::string prefix = MessagePrefix(argc, argv, commands);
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
    for (const Command& command : commands) {
      if (command.app->parsed()) return command.run();
    }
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
