// annloc: mobile-robot localization with artificial neural networks.
// See README.md for a tour of the commands.

#include <cstdio>
#include <exception>

#include "CLI/CLI.hpp"
#include "annloc/common/error.h"
#include "annloc/version.h"
#include "apps/annloc/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"annloc: mobile-robot localization with neural networks"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "annloc " ANNLOC_VERSION);
  annloc::cli::RegisterWorldCommands(app);
  annloc::cli::RegisterSimCommands(app);
  annloc::cli::RegisterNnCommands(app);
  annloc::cli::RegisterLocalizeCommands(app);
  annloc::cli::RegisterMapCommands(app);
  annloc::cli::RegisterExperimentCommands(app);
  annloc::cli::RegisterBagCommands(app);
  annloc::cli::RegisterViewCommands(app);
  annloc::cli::RegisterTrainCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {
    // Raised by a command that ran but failed (e.g. reproduce with a failed
    // experiment); its message was already printed.
    if (*e.what() != '\0') std::fprintf(stderr, "annloc: error: %s\n", e.what());
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "annloc: error: %s\n", e.what());
    return 2;
  } catch (const annloc::InputError& e) {
    std::fprintf(stderr, "annloc: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "annloc: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
