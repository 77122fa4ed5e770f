// Placeholder until the `compare` command lands.
#include "commands.h"
namespace wavelux::tools {
void RegisterCompare(CLI::App&, CommandRegistry&) {}
}  // namespace wavelux::tools
