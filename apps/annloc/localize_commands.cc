// Placeholder: the localize commands are being written.
#include "apps/annloc/commands.h"

namespace annloc::cli {

void RegisterLocalizeCommands(CLI::App& /*app*/) {}

}  // namespace annloc::cli
