// A built-in object as a mesh folder, for the data-fetching test (tests/data/fetch_data_test.sh):
//   saccade_test_object write NAME DIR   writes the built-in object NAME as DIR/textured.obj,
//                                        textured.mtl and texture_map.png
//   saccade_test_object check NAME DIR   loads DIR as the simulator does and compares it with NAME
// Exit status 0 on success, 1 with a message otherwise.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <opencv2/core.hpp>
#include <string>

#include "devices/sim/builtin_objects.h"
#include "devices/sim/mesh.h"

namespace {

using saccade::sim::TexturedMesh;

// The largest distance of a loaded vertex from the original's, over the triangles' corners.
float LargestVertexError(const TexturedMesh& a, const TexturedMesh& b) {
  float error = 0;
  for (size_t t = 0; t < a.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      error = std::max(error, (a.positions[a.triangles[t][k]] - b.positions[b.triangles[t][k]]).norm());
  return error;
}

int Check(const std::string& name, const std::string& folder) {
  const TexturedMesh original = saccade::sim::MakeBuiltinObject(name);
  const TexturedMesh loaded = saccade::sim::LoadObjectFolder(folder);
  if (loaded.triangles.size() != original.triangles.size()) {
    std::fprintf(stderr, "%s: %zu triangles, the built-in %s has %zu\n", folder.c_str(), loaded.triangles.size(),
                 name.c_str(), original.triangles.size());
    return 1;
  }
  const float error = LargestVertexError(original, loaded);
  if (error > 1e-6f) {
    std::fprintf(stderr, "%s: vertices up to %g m from the built-in %s's\n", folder.c_str(), error, name.c_str());
    return 1;
  }
  if (loaded.texture.size() != original.texture.size() ||
      cv::norm(loaded.texture, original.texture, cv::NORM_INF) != 0) {
    std::fprintf(stderr, "%s: the texture differs from the built-in %s's\n", folder.c_str(), name.c_str());
    return 1;
  }
  std::printf("%s: the built-in %s (%zu triangles)\n", folder.c_str(), name.c_str(), loaded.triangles.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 || (std::string(argv[1]) != "write" && std::string(argv[1]) != "check")) {
    std::fprintf(stderr, "usage: %s write|check BUILTIN_NAME DIR\n", argv[0]);
    return 2;
  }
  try {
    if (std::string(argv[1]) == "write") {
      saccade::sim::WriteObjectFolder(saccade::sim::MakeBuiltinObject(argv[2]), argv[3]);
      return 0;
    }
    return Check(argv[2], argv[3]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
