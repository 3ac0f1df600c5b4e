#include "engine/util/data_dir.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace saccade {
namespace fs = std::filesystem;

std::string AssetsDir() {
  if (const char* env = std::getenv("SACCADE_ASSETS_DIR"); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "saccade" / "assets";
    if (fs::is_directory(installed / "head", ec)) return installed.string();
  }
  // Without /proc (a chroot, some containers) the executable's place is unknown: a build run in
  // place has its source tree; an installed package has the system's share directory.
  if (fs::is_directory(fs::path(SACCADE_SOURCE_ASSETS_DIR) / "head", ec)) return SACCADE_SOURCE_ASSETS_DIR;
  for (const char* system : {"/usr/share/saccade/assets", "/usr/local/share/saccade/assets"})
    if (fs::is_directory(fs::path(system) / "head", ec)) return system;
  return SACCADE_SOURCE_ASSETS_DIR;
}

std::string ChooseDataDir(const char* env, const std::string& configured, const char* xdg_data_home, const char* home,
                          const std::string& system) {
  if (env && *env) return env;
  std::error_code ec;
  if (!configured.empty() && fs::is_directory(configured, ec)) return configured;
  // An installed program on a machine other than the one that built it: the build's directory
  // means nothing there.
  std::string user;
  if (xdg_data_home && *xdg_data_home)
    user = (fs::path(xdg_data_home) / "saccade" / "data").string();
  else if (home && *home)
    user = (fs::path(home) / ".local" / "share" / "saccade" / "data").string();
  if (!user.empty() && (fs::is_directory(user, ec) || !fs::is_directory(system, ec))) return user;
  if (fs::is_directory(system, ec)) return system;
  return configured;
}

std::string DataDir() {
  return ChooseDataDir(std::getenv("SACCADE_DATA_DIR"), SACCADE_DEFAULT_DATA_DIR, std::getenv("XDG_DATA_HOME"),
                       std::getenv("HOME"));
}

std::optional<std::string> FindData(const std::string& relative) {
  const std::string root = DataDir();
  if (root.empty()) return std::nullopt;
  const fs::path p = fs::path(root) / relative;
  std::error_code ec;
  if (!fs::exists(p, ec)) return std::nullopt;
  return p.string();
}

}  // namespace saccade
