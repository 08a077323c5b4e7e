#ifndef ANNLOC_APPS_ANNLOC_COMMANDS_H_
#define ANNLOC_APPS_ANNLOC_COMMANDS_H_

#include "CLI/CLI.hpp"

namespace annloc::cli {

// Each group of subcommands lives in its own file and registers itself on the
// root app. Callbacks throw annloc::InputError for bad input; main() turns it
// into "annloc: error: ..." and exit status 2.
void RegisterWorldCommands(CLI::App& app);       // world list|render, scan
void RegisterSimCommands(CLI::App& app);         // collect, drive
void RegisterNnCommands(CLI::App& app);          // nn train|test|run|info
void RegisterLocalizeCommands(CLI::App& app);    // localize, replay
void RegisterMapCommands(CLI::App& app);         // map (mapping with known poses)
void RegisterExperimentCommands(CLI::App& app);  // experiment ..., reproduce
void RegisterBagCommands(CLI::App& app);         // bag from-carmen|to-carmen|info
void RegisterViewCommands(CLI::App& app);        // view (replay page of a run)
void RegisterTrainCommands(CLI::App& app);       // train (a localization model)

// Validators shared by the commands (cli_checks.cc).
// A seed: a decimal integer in [0, 2^64 - 1] (CLI11 alone wraps "-1" and
// values past 2^64 silently).
CLI::Validator SeedCheck();

}  // namespace annloc::cli

#endif  // ANNLOC_APPS_ANNLOC_COMMANDS_H_
