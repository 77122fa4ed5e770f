#pragma once
// Command-line flags made from the settings table (pipeline/settings.h): each flag takes text,
// which the table checks (naming the flag) and applies over the defaults and a scene file's
// "solver" block.

#include <CLI/CLI.hpp>

#include <deque>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>

#include "pipeline/settings.h"

namespace wavelux::tools {

class SettingFlags {
  public:
    // Adds a flag for each setting named in `keys` (every Solve and Image setting when empty);
    // `renamed` maps a key to the flag it has on this command (flatland's --min-length for
    // min_area); `defaults` are this command's.
    void Add(CLI::App& sub, std::initializer_list<std::string_view> keys = {},
             std::initializer_list<std::pair<std::string_view, std::string_view>> renamed = {},
             const SolveSettings& defaults = {});
    // The command's defaults, then the scene's "solver" block (when given), then the flags
    // that were given; combinations are checked.
    SolveSettings Resolve(const Scene* scene) const;
    // Whether the flag of setting `key` was given.
    bool Given(std::string_view key) const;

  private:
    struct Flag {
        const SettingSpec* spec;
        std::string name;  // the flag as the user types it
        std::string text;
        CLI::Option* option = nullptr;
    };
    std::deque<Flag> flags_;  // stable: the options write into their text
    SolveSettings defaults_;
};

}  // namespace wavelux::tools
