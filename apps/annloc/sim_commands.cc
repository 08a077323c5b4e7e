// Placeholder: the sim commands are being written.
#include "apps/annloc/commands.h"

namespace annloc::cli {

void RegisterSimCommands(CLI::App& /*app*/) {}

}  // namespace annloc::cli
