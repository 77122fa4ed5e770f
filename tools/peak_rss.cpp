#include "peak_rss.h"

#include <cstdio>

namespace wavelux::tools {

void ResetPeakRss() {
    // Writing "5" to clear_refs resets the peak RSS to the current RSS (proc(5)).
    if (std::FILE* f = std::fopen("/proc/self/clear_refs", "w")) {
        std::fputs("5", f);
        std::fclose(f);
    }
}

}  // namespace wavelux::tools
