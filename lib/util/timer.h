#pragma once
// Wall-clock timing and process memory, used by reports and benchmarks.

#include <chrono>
#include <cstdint>

namespace wavelux {

class Timer {
  public:
    Timer() : start_(std::chrono::steady_clock::now()) {}
    void Reset() { start_ = std::chrono::steady_clock::now(); }
    double Seconds() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    }

  private:
    std::chrono::steady_clock::time_point start_;
};

// Peak resident set size of this process in bytes (VmHWM), 0 if unknown.
std::uint64_t PeakRssBytes();
// Current resident set size in bytes (VmRSS), 0 if unknown.
std::uint64_t CurrentRssBytes();
// Memory the machine can still give processes without swapping (MemAvailable), 0 if unknown.
std::uint64_t AvailableMemoryBytes();

}  // namespace wavelux
