#pragma once
// Subcommand registration. A subcommand's options are parsed by CLI11 into a closure that the
// registry runs after parsing, so errors are handled in one place (main.cpp).

#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace wavelux::tools {

class CommandRegistry {
  public:
    // Registers the action to run when `sub` was selected.
    void Add(CLI::App* sub, std::function<int()> action) {
        actions_.emplace_back(sub, std::move(action));
    }
    int Run() const {
        for (const auto& [sub, action] : actions_)
            if (sub->parsed()) return action();
        return 2;
    }

  private:
    std::vector<std::pair<CLI::App*, std::function<int()>>> actions_;
};

void RegisterInfo(CLI::App& app, CommandRegistry& registry);
void RegisterBench(CLI::App& app, CommandRegistry& registry);
void RegisterSolve(CLI::App& app, CommandRegistry& registry);
void RegisterReference(CLI::App& app, CommandRegistry& registry);
void RegisterCompare(CLI::App& app, CommandRegistry& registry);
void RegisterConvert(CLI::App& app, CommandRegistry& registry);
void RegisterGenerate(CLI::App& app, CommandRegistry& registry);
void RegisterFlatland(CLI::App& app, CommandRegistry& registry);
void RegisterStudy(CLI::App& app, CommandRegistry& registry);
void RegisterSettings(CLI::App& app, CommandRegistry& registry);
void RegisterView(CLI::App& app, CommandRegistry& registry);

}  // namespace wavelux::tools
