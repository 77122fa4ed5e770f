#include "util/timer.h"

#include <fstream>
#include <string>

namespace wavelux {
namespace {
std::uint64_t ReadStatusField(const char* field) {
    std::ifstream in("/proc/self/status");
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
    return ReadStatusField("VmHWM:");
}
std::uint64_t CurrentRssBytes() {
    return ReadStatusField("VmRSS:");
}

}  // namespace wavelux
