// Placeholder: the experiment commands are being written.
#include "apps/annloc/commands.h"

namespace annloc::cli {

void RegisterExperimentCommands(CLI::App& /*app*/) {}

}  // namespace annloc::cli
