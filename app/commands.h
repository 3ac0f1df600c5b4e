#pragma once
// Subcommands of the `saccade` executable. Each Register* function adds its subcommands to the
// CLI11 app together with what to run; main() runs the one that was given after parsing and
// turns an exception into a message on stderr and exit code 1.

#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

namespace saccade::app {

struct Command {
  CLI::App* subcommand;
  std::function<void()> run;
};

void RegisterEngineCommands(CLI::App& app, std::vector<Command>& commands);
void RegisterSimCommands(CLI::App& app, std::vector<Command>& commands);
void RegisterLearnCommand(CLI::App& app, std::vector<Command>& commands);
void RegisterDbCommands(CLI::App& app, std::vector<Command>& commands);
void RegisterExperimentCommand(CLI::App& app, std::vector<Command>& commands);
void RegisterGuiCommand(CLI::App& app, std::vector<Command>& commands);
void RegisterDeviceCommands(CLI::App& app, std::vector<Command>& commands);
/// `saccade` with no command: the window with its defaults.
void RunDefaultGui();

}  // namespace saccade::app
