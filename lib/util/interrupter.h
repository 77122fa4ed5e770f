#pragma once
// One interface for progress and cancellation, passed into every long algorithm. The library
// reports phases and fractions; tools/ draws a bar. Implementations must be thread-safe:
// Progress() is called from worker threads.

#include <atomic>
#include <cstdint>
#include <string>
#include <string_view>

namespace wavelux {

class Interrupter {
  public:
    virtual ~Interrupter() = default;
    // A named phase starts ("Refine", "Solve", "Render").
    virtual void Begin(std::string_view /*phase*/) {}
    // Fraction of the current phase done, in [0, 1]. Returns false to request cancellation.
    virtual bool Progress(double /*fraction*/) { return true; }
    // The current phase ended.
    virtual void End() {}
};

// Does nothing and never cancels.
class NullInterrupter final : public Interrupter {};

// Counts work items of one phase from many threads and forwards throttled progress. Throws
// wavelux::Cancelled from Advance() when the interrupter asks to stop.
class ProgressTask {
  public:
    ProgressTask(Interrupter* interrupter, std::string_view phase, std::uint64_t total);
    ~ProgressTask();
    ProgressTask(const ProgressTask&) = delete;
    ProgressTask& operator=(const ProgressTask&) = delete;

    void Advance(std::uint64_t n = 1);
    // Change the amount of work expected (e.g. a refinement round adds candidates).
    void SetTotal(std::uint64_t total);
    // Throws Cancelled if cancellation was requested.
    void ThrowIfCancelled() const;

  private:
    Interrupter* interrupter_;
    std::atomic<std::uint64_t> done_{0};
    std::atomic<std::uint64_t> total_;
    std::atomic<std::uint64_t> next_report_{0};
    std::atomic<bool> cancelled_{false};
};

}  // namespace wavelux
