// libFuzzer: Middlebury calib.txt files (engine/geometry/calibration_io.cpp), through
// ReadAnyStereoCalibration as `saccade stereo --calib calib.txt` reads them.
#include "engine/geometry/calibration_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace saccade;
  const std::string file = fuzz::WriteScratch("calib.txt", data, size);
  fuzz::ExpectParsedOrRefused(file, [&] { (void)ReadMiddleburyCalibration(file); });
  fuzz::ExpectParsedOrRefused(file, [&] {
    if (IsMiddleburyCalibration(file)) (void)ReadAnyStereoCalibration(file);
  });
  return 0;
}
