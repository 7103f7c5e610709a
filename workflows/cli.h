// The arbormesh command line (DESIGN.md §4): parses arguments into the same config structs
// the YAML runner fills and calls the same stage functions. The options of the stage
// commands that set stage parameters are generated from the parameter registry
// (workflows/parameters.h); the others (inputs, outputs, the phantom's shape) are here.
#pragma once

#include <string>
#include <vector>

#include "workflows/parameters.h"
#include "workflows/stages.h"

namespace arbor {

enum class CliCommand { none, run, segment, surface, phantom, outlets, volume, demo };

/// What a command line asks for.
struct CliRequest {
  CliCommand command = CliCommand::none;
  bool quiet = false;    ///< -q/--quiet (before or after the command word)
  bool verbose = false;  ///< -v/--verbose (before or after the command word)
  // run
  std::string workflow;           ///< WORKFLOW.yaml
  std::string output_dir;         ///< --output-dir ("" = the workflow's)
  std::vector<std::string> sets;  ///< --set key.path=value, in order
  bool force = false;             ///< --force
  // segment, surface, outlets, volume: the stage configs (registry options and files)
  StageConfigs stages;
  PhantomConfig phantom;              ///< phantom
  std::string demo_dir = "out/demo";  ///< demo DIR
};

/// Parses `argv` into `request`. Returns -1 when there is a command to run, otherwise the
/// exit status: 0 after printing --help or --version (stdout), 2 after printing a usage or
/// option error (one line "arbormesh: error: <what>" per problem on stderr). Registry
/// options are checked as the YAML loader checks their keys (type, range, choices).
int parse_command_line(int argc, const char* const* argv, CliRequest& request);

/// The `--help` text of a command ("" = the top level), as `arbormesh COMMAND --help` prints it.
std::string command_help(const std::string& command);

/// Sets the verbosity and runs the request's command. Returns the exit status: 0, or
/// 2 / 3 after printing the error (exit_status_for).
int run_command_line(const CliRequest& request);

/// Prints each line of `msg` as "arbormesh: error: <line>" on stderr.
void print_cli_error(const std::string& msg);

}  // namespace arbor
