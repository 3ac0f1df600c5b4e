// libFuzzer: Wavefront OBJ + MTL (devices/sim/mesh.cpp), as a scene's mesh is loaded: the input is
// the .obj, and after a line "#%%mtl%%" the .mtl; a small texture image is beside them
// (texture_map.png), so a material can name it. A mesh that loads must pass Validate().
#include <opencv2/imgcodecs.hpp>
#include <string_view>

#include "devices/sim/mesh.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace saccade;
  static const bool texture =
      cv::imwrite((fuzz::ScratchDir() / "texture_map.png").string(), cv::Mat(8, 8, CV_8UC3, cv::Scalar(40, 120, 200)));
  (void)texture;
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  constexpr std::string_view kSplit = "#%%mtl%%";
  const size_t at = input.find(kSplit);
  const std::string_view obj = input.substr(0, at);
  const std::string_view mtl = at == std::string_view::npos ? std::string_view() : input.substr(at + kSplit.size());
  fuzz::WriteScratch("textured.mtl", reinterpret_cast<const uint8_t*>(mtl.data()), mtl.size());
  const std::string file = fuzz::WriteScratch("textured.obj", reinterpret_cast<const uint8_t*>(obj.data()), obj.size());
  fuzz::ExpectParsedOrRefused(fuzz::ScratchDir().string(), [&] {
    sim::MeshLoadOptions options;
    options.texels_per_metre = 2000;
    const sim::TexturedMesh mesh = sim::LoadObjectFolder(fuzz::ScratchDir().string(), options);
    mesh.Validate();
  });
  return 0;
}
