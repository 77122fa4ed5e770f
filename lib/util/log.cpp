#include "util/log.h"

#include <atomic>
#include <mutex>

namespace wavelux {
namespace {
std::mutex& SinkMutex() {
    static std::mutex m;
    return m;
}
Log::Sink& SinkRef() {
    static Log::Sink sink;  // empty: messages are dropped
    return sink;
}
std::atomic<int>& LevelRef() {
    static std::atomic<int> level{static_cast<int>(LogLevel::Warning)};
    return level;
}
}  // namespace

void Log::SetSink(Sink sink) {
    std::lock_guard<std::mutex> lock(SinkMutex());
    SinkRef() = std::move(sink);
}
void Log::SetLevel(LogLevel level) {
    LevelRef() = static_cast<int>(level);
}
LogLevel Log::Level() {
    return static_cast<LogLevel>(LevelRef().load());
}

void Log::Write(LogLevel level, std::string_view message) {
    if (level < Level()) return;
    std::lock_guard<std::mutex> lock(SinkMutex());
    if (SinkRef()) SinkRef()(level, message);
}

std::string_view ToString(LogLevel level) {
    switch (level) {
        case LogLevel::Debug:
            return "debug";
        case LogLevel::Info:
            return "info";
        case LogLevel::Warning:
            return "warning";
        case LogLevel::Error:
            return "error";
        case LogLevel::Off:
            return "off";
    }
    return "?";
}

}  // namespace wavelux
