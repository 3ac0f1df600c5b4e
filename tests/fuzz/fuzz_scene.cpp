// libFuzzer: scene files (devices/sim/scene.cpp), as `saccade render --scene FILE` reads them.
// A scene that parses must also survive being written and read again, unchanged.
#include <cstdio>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "devices/sim/scene.h"
#include "engine/geometry/head_model.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace saccade;
  static const Head head = LoadHead(DefaultHeadDirectory());
  const std::string file = fuzz::WriteScratch("scene.json", data, size);
  fuzz::ExpectParsedOrRefused(file, [&] {
    const sim::Scene scene = sim::ReadSceneFile(file, head.model);
    const std::string written = sim::SceneToJson(scene).dump();
    const sim::Scene again = sim::ParseScene(written, file, head.model);
    if (sim::SceneToJson(again).dump() != written) {
      std::fprintf(stderr, "fuzz: %s: the scene read back differs from the one written\n", file.c_str());
      std::abort();
    }
  });
  return 0;
}
