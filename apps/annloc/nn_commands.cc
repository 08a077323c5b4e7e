// Placeholder: the nn commands are being written.
#include "apps/annloc/commands.h"

namespace annloc::cli {

void RegisterNnCommands(CLI::App& /*app*/) {}

}  // namespace annloc::cli
