#pragma once
// Shared by the libFuzzer targets: each writes its input where the project reads such files from
// (a file of the expected name in a scratch directory of this process), calls the parser the
// program calls, and accepts only two outcomes: the parse succeeds, or it throws an exception
// derived from std::exception whose message names the file (the project's rule for bad input).
// Anything else — a crash, a sanitizer report, an exception of another type, a message without
// the file — stops the fuzzer with the input saved.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

namespace saccade::fuzz {

/// A scratch directory for this process, removed at exit.
inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path d = std::filesystem::temp_directory_path() / ("saccade_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(
          std::filesystem::temp_directory_path() / ("saccade_fuzz_" + std::to_string(::getpid())), ec);
    });
    return d;
  }();
  return dir;
}

/// Writes bytes to ScratchDir()/name and returns the path.
inline std::string WriteScratch(const std::string& name, const uint8_t* data, size_t size) {
  const std::filesystem::path p = ScratchDir() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", p.c_str());
    std::abort();
  }
  return p.string();
}

/// Runs parse(); a std::exception is accepted when its message names `file`.
template <typename Parse>
void ExpectParsedOrRefused(const std::string& file, Parse&& parse) {
  try {
    parse();
  } catch (const std::exception& e) {
    if (std::string(e.what()).find(file) == std::string::npos) {
      std::fprintf(stderr, "fuzz: refused without naming %s: %s\n", file.c_str(), e.what());
      std::abort();
    }
  } catch (...) {
    std::fprintf(stderr, "fuzz: %s: an exception not derived from std::exception\n", file.c_str());
    std::abort();
  }
}

}  // namespace saccade::fuzz
