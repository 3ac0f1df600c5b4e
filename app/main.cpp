// saccade: learn objects with a foveated stereo head and a human teacher.
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>

#include "app/commands.h"
#include "engine/util/data_dir.h"

int main(int argc, char** argv) {
  CLI::App app{
      "saccade: a robot head with foveal and peripheral stereo cameras learns objects that a "
      "teacher moves, and recognises them afterwards"};
  // The version, and where this binary finds its assets and data (an installed package finds
  // /usr/share/saccade/assets beside its bin/).
  app.set_version_flag("--version", [] {
    const std::string data = saccade::DataDir();
    return std::string("saccade ") + SACCADE_VERSION + "\nassets: " + saccade::AssetsDir() + "\ndata: " +
           (data.empty() ? "(none; set SACCADE_DATA_DIR)"
                         : data + (std::filesystem::is_directory(data)
                                       ? ""
                                       : " (does not exist: put the data there or set SACCADE_DATA_DIR)"));
  });
  app.footer(
      "\nA bad input (scene, calibration, mesh, joint state, photograph, database, device file, device)\n"
      "prints a message naming the file or device and the problem, and exits with status 1. Units are\n"
      "metres and radians; the world frame has x forward from the head, y left, z up, the table top at\n"
      "z = 0. `saccade COMMAND --help` gives each command's options and what it writes.");
  app.require_subcommand(0, 1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  std::vector<saccade::app::Command> commands;
  saccade::app::RegisterEngineCommands(app, commands);
#ifdef SACCADE_HAVE_SIM
  saccade::app::RegisterSimCommands(app, commands);
  saccade::app::RegisterExperimentCommand(app, commands);
  saccade::app::RegisterDeviceCommands(app, commands);
#endif
#ifdef SACCADE_HAVE_UI
  saccade::app::RegisterGuiCommand(app, commands);
#endif
  saccade::app::RegisterLearnCommand(app, commands);
  saccade::app::RegisterDbCommands(app, commands);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  spdlog::set_level(spdlog::level::from_str(log_level));
  for (const auto& command : commands) {
    if (!command.subcommand->parsed()) continue;
    try {
      command.run();
      return 0;
    } catch (const std::exception& e) {
      std::string name = command.subcommand->get_name();
      for (const CLI::App* p = command.subcommand->get_parent(); p && p != &app; p = p->get_parent())
        name = p->get_name() + " " + name;
      std::fprintf(stderr, "saccade %s: error: %s\n", name.c_str(), e.what());
      return 1;
    }
  }
#ifdef SACCADE_HAVE_UI
  // No command: the teaching program's window.
  try {
    saccade::app::RunDefaultGui();
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saccade: error: %s\n(`saccade --help` lists the commands)\n", e.what());
    return 1;
  }
#else
  std::fputs(app.help().c_str(), stdout);
  return 0;
#endif
}
