// libFuzzer: OpenCV YAML calibration files (engine/geometry/calibration_io.cpp): one input is read
// as a camera's calibration and as a stereo calibration, as the head description and
// `saccade stereo --calib FILE` read them.
#include "engine/geometry/calibration_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace saccade;
  const std::string file = fuzz::WriteScratch("calibration.yml", data, size);
  fuzz::ExpectParsedOrRefused(file, [&] { (void)ReadCameraCalibration(file); });
  fuzz::ExpectParsedOrRefused(file, [&] { (void)ReadStereoCalibration(file); });
  return 0;
}
