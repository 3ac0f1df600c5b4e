// libFuzzer: device files (devices/real/device_file.cpp), as `saccade devices check FILE` reads
// them: the file, then the head description and calibrations it names. The shipped head's files
// are beside it, so inputs can name them ("head_description": ".", "peripheral_left.yml").
#include <filesystem>

#include "devices/real/device_file.h"
#include "engine/util/data_dir.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace saccade;
  static const bool copied = [] {
    for (const auto& f : std::filesystem::directory_iterator(std::filesystem::path(AssetsDir()) / "head"))
      std::filesystem::copy_file(f.path(), fuzz::ScratchDir() / f.path().filename(),
                                 std::filesystem::copy_options::overwrite_existing);
    return true;
  }();
  (void)copied;
  const std::string file = fuzz::WriteScratch("devices.json", data, size);
  fuzz::ExpectParsedOrRefused(file, [&] {
    const DeviceFile devices = ReadDeviceFile(file);
    (void)LoadDeviceHead(devices);
  });
  return 0;
}
