#pragma once
// Peak memory of one measured run: PeakRssBytes() (util/timer.h) reports the process's
// high-water mark VmHWM, which this can reset.

namespace wavelux::tools {

// Lets VmHWM restart from the current RSS, so that the next run's peak is its own and not an
// earlier run's. Linux only; elsewhere the peak stays process-wide.
void ResetPeakRss();

}  // namespace wavelux::tools
