#pragma once
// What only the program does: draw progress bars, print log messages and statistics.

#include <atomic>
#include <mutex>
#include <string>

#include "util/interrupter.h"
#include "util/log.h"

namespace wavelux::tools {

// Sends library log messages to stderr ("wavelux: warning: ...").
void InstallStderrLog(bool quiet, bool verbose);

// A progress bar on stderr for each phase; silent when stderr is not a terminal or quiet.
// Ctrl-C (SIGINT) requests cancellation of the running phase.
class TerminalProgress final : public Interrupter {
  public:
    explicit TerminalProgress(bool quiet);
    ~TerminalProgress() override;
    void Begin(std::string_view phase) override;
    bool Progress(double fraction) override;
    void End() override;

  private:
    void Draw(double fraction, bool final);
    bool enabled_;
    std::mutex mutex_;
    std::string phase_;
    int last_permille_ = -1;
    double start_ = 0;
};

// Prints every non-zero counter as "Category/Name  value" to stdout.
void PrintStats();

}  // namespace wavelux::tools
