#include "terminal.h"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>

#include "util/stats.h"

namespace wavelux::tools {
namespace {
std::atomic<bool> g_interrupted{false};
extern "C" void OnSigint(int) {
    g_interrupted = true;
}

double Now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}
}  // namespace

void InstallStderrLog(bool quiet, bool verbose) {
    Log::SetLevel(verbose ? LogLevel::Debug : (quiet ? LogLevel::Warning : LogLevel::Info));
    Log::SetSink([](LogLevel level, std::string_view message) {
        if (level >= LogLevel::Warning) {
            std::fprintf(stderr, "wavelux: %s: %.*s\n", std::string(ToString(level)).c_str(),
                         int(message.size()), message.data());
        } else {
            std::fprintf(stderr, "%.*s\n", int(message.size()), message.data());
        }
    });
}

TerminalProgress::TerminalProgress(bool quiet) : enabled_(!quiet && isatty(STDERR_FILENO)) {
    std::signal(SIGINT, OnSigint);
}

TerminalProgress::~TerminalProgress() {
    std::signal(SIGINT, SIG_DFL);
}

void TerminalProgress::Begin(std::string_view phase) {
    std::lock_guard<std::mutex> lock(mutex_);
    phase_ = std::string(phase);
    last_permille_ = -1;
    start_ = Now();
}

bool TerminalProgress::Progress(double fraction) {
    if (g_interrupted) return false;
    if (!enabled_) return true;
    std::lock_guard<std::mutex> lock(mutex_);
    Draw(fraction, false);
    return true;
}

void TerminalProgress::End() {
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    Draw(1.0, true);
}

void TerminalProgress::Draw(double fraction, bool final) {
    const int permille = int(fraction * 1000);
    if (!final && permille == last_permille_) return;
    last_permille_ = permille;
    constexpr int kWidth = 30;
    const int filled = int(fraction * kWidth + 0.5);
    std::string bar(std::size_t(filled), '=');
    bar.resize(kWidth, ' ');
    std::fprintf(stderr, "\r%-12s [%s] %5.1f%% %6.1fs%s", phase_.c_str(), bar.c_str(),
                 fraction * 100.0, Now() - start_, final ? "\n" : "");
    std::fflush(stderr);
}

void PrintStats() {
    for (const auto& [name, value] : stats::Snapshot())
        if (value != 0) std::printf("%-40s %lld\n", name.c_str(), (long long)value);
}

}  // namespace wavelux::tools
