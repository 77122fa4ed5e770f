#include "commands.h"
namespace wavelux::tools {
void RegisterSolve(CLI::App&, CommandRegistry&) {}
}
