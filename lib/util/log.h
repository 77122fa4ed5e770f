#pragma once
// The library's only way to say something. Messages go to a sink the program installs
// (tools/ writes them to stderr); the default sink drops everything below Warning.

#include <fmt/format.h>

#include <functional>
#include <string>
#include <string_view>

namespace wavelux {

enum class LogLevel { Debug = 0, Info = 1, Warning = 2, Error = 3, Off = 4 };

class Log {
  public:
    using Sink = std::function<void(LogLevel, std::string_view)>;

    static void SetSink(Sink sink);
    static void SetLevel(LogLevel level);
    static LogLevel Level();
    static void Write(LogLevel level, std::string_view message);

    template <typename... Args>
    static void Debug(fmt::format_string<Args...> f, Args&&... args) {
        if (Level() <= LogLevel::Debug)
            Write(LogLevel::Debug, fmt::format(f, std::forward<Args>(args)...));
    }
    template <typename... Args>
    static void Info(fmt::format_string<Args...> f, Args&&... args) {
        if (Level() <= LogLevel::Info)
            Write(LogLevel::Info, fmt::format(f, std::forward<Args>(args)...));
    }
    template <typename... Args>
    static void Warning(fmt::format_string<Args...> f, Args&&... args) {
        if (Level() <= LogLevel::Warning)
            Write(LogLevel::Warning, fmt::format(f, std::forward<Args>(args)...));
    }
    template <typename... Args>
    static void Error(fmt::format_string<Args...> f, Args&&... args) {
        if (Level() <= LogLevel::Error)
            Write(LogLevel::Error, fmt::format(f, std::forward<Args>(args)...));
    }
};

std::string_view ToString(LogLevel level);

}  // namespace wavelux
