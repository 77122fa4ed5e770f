#include "commands.h"
namespace wavelux::tools {
void RegisterBench(CLI::App&, CommandRegistry&) {}
}
