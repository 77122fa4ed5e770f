// Placeholder until the `reference` command lands.
#include "commands.h"
namespace wavelux::tools {
void RegisterReference(CLI::App&, CommandRegistry&) {}
}  // namespace wavelux::tools
