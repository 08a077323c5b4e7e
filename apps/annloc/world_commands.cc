// Placeholder: the world commands are being written.
#include "apps/annloc/commands.h"

namespace annloc::cli {

void RegisterWorldCommands(CLI::App& /*app*/) {}

}  // namespace annloc::cli
