#include "util/timer.h"

#include <fstream>
#include <string>

namespace wavelux {
namespace {
std::uint64_t ReadKbField(const char* file, const char* field) {
    std::ifstream in(file);
    std::string key;
    while (in >> key) {
        if (key == field) {
            std::uint64_t kb = 0;
            in >> kb;
            return kb * 1024;
        }
        in.ignore(1 << 16, '\n');
    }
    return 0;
}
}  // namespace

std::uint64_t PeakRssBytes() {
    return ReadKbField("/proc/self/status", "VmHWM:");
}
std::uint64_t CurrentRssBytes() {
    return ReadKbField("/proc/self/status", "VmRSS:");
}
std::uint64_t AvailableMemoryBytes() {
    return ReadKbField("/proc/meminfo", "MemAvailable:");
}

}  // namespace wavelux
