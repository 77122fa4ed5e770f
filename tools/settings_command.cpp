// `wavelux settings [--markdown]`: the settings of `wavelux solve` (pipeline/settings.h) with
// their defaults, ranges and meaning; --markdown prints the README's option table.

#include <cstdio>
#include <memory>

#include "commands.h"
#include "pipeline/settings.h"

namespace wavelux::tools {

void RegisterSettings(CLI::App& app, CommandRegistry& registry) {
    auto markdown = std::make_shared<bool>(false);
    CLI::App* sub = app.add_subcommand(
        "settings", "List the settings of `wavelux solve`: flag, default, range and meaning");
    sub->add_flag("--markdown", *markdown, "Print the README's option table (Markdown)");
    registry.Add(sub, [markdown]() {
        if (*markdown) {
            std::fputs(SettingsMarkdown().c_str(), stdout);
            return 0;
        }
        const SolveSettings defaults;
        for (const SettingSpec& s : SettingTable())
            std::printf(
                "%-22s %-12s %s%s\n    %.*s\n", std::string(s.flag).c_str(),
                s.text(defaults).c_str(), s.RangeText().c_str(),
                s.scope == SettingScope::Solve ? "  (also in a scene's \"solver\" block)" : "",
                int(s.help.size()), s.help.data());
        return 0;
    });
}

}  // namespace wavelux::tools
