#pragma once
// A scratch directory of this test process under the system's temporary directory, made on first
// use and removed with everything in it when the process ends (ctest runs every test in a process
// of its own, so each test starts with an empty one).

#include <unistd.h>

#include <filesystem>
#include <mutex>
#include <set>
#include <string>

namespace saccade::test {

inline std::filesystem::path ProcessScratchDir(const std::string& prefix) {
  struct Made {
    std::mutex mutex;
    std::set<std::filesystem::path> dirs;
    ~Made() {
      std::error_code ec;
      for (const auto& d : dirs) std::filesystem::remove_all(d, ec);
    }
  };
  static Made made;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::lock_guard lock(made.mutex);
  made.dirs.insert(dir);
  return dir;
}

}  // namespace saccade::test
