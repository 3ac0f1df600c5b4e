#pragma once
// Where the program finds its assets (head description, scenes) and the real test data.

#include <optional>
#include <string>

namespace saccade {

/// The assets directory: $SACCADE_ASSETS_DIR if set, else the installed share/saccade/assets
/// next to the executable, else the source tree's assets/ (for builds run in place), else
/// /usr/share/saccade/assets or /usr/local/share/saccade/assets (an installed package where
/// /proc/self/exe cannot be read).
std::string AssetsDir();

/// The real-data directory (../shared/data/README.md): $SACCADE_DATA_DIR if set, else the
/// directory configured at build time (CMake cache variable SACCADE_DATA_DIR) when it exists (a
/// build run where it was built), else the user's $XDG_DATA_HOME/saccade/data
/// (~/.local/share/saccade/data) when it exists or /usr/share/saccade/data does not, else
/// /usr/share/saccade/data. May not exist.
std::string DataDir();

/// The rule of DataDir() over its inputs (null: unset), for tests.
std::string ChooseDataDir(const char* env, const std::string& configured, const char* xdg_data_home, const char* home,
                          const std::string& system = "/usr/share/saccade/data");

/// DataDir()/relative if that exists, otherwise nothing.
std::optional<std::string> FindData(const std::string& relative);

}  // namespace saccade
